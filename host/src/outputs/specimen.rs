//! Specimen and bar outputs besides the VTU snapshots ([`crate::outputs::vtu`]): `fields.csv`, SVG maps of the
//! viscoplastic strain and of the deformed particles, and the shear band figures.

use crate::outputs::write::write_atomic;
use crate::error::{io, RunError};
use crate::outputs::snapshot::Snapshot;
use crate::case::setup::{Geometry, Setup};
use crate::outputs::svg::esc;
use serde::Serialize;
use std::fmt::Write;
use std::path::Path;

/// Shear band figures of a specimen run (section 4.2, Fig. 13).
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct BandReport {
    /// Largest equivalent viscoplastic strain.
    pub evp_max: f64,
    /// Where it is (reference position) [m].
    pub evp_max_at: [f64; 2],
    /// Its distance from corner A `(width, 0)`, in particle spacings (`dx`).
    pub evp_max_from_a_spacings: f64,
    /// Direction from A, degrees from the horizontal, along which the mean evp is largest
    /// (scanned from 10 to 80 degrees every 0.5 degree, over rays of one length from A, see
    /// [`scan_length`]).
    pub angle_deg: f64,
    /// Mean evp along that direction.
    pub angle_mean_evp: f64,
    /// That mean over the best mean at least 20 degrees away.
    pub contrast: f64,
    /// Width of the band at `y = 0.25 height`: particles of that row above half the row's
    /// maximum, times the spacing [m].
    pub width_at_quarter_height: f64,
    /// Row used for the width: its `y` [m].
    pub width_row_y: f64,
    /// Fraction of the real particles (of the body: those that exist) with `evp > 0`.
    pub yielded_fraction: f64,
    /// Largest evp on the free side `x = width` in the upper half `y > height / 2`: yielding
    /// away from the band.
    pub free_side_upper_evp_max: f64,
    /// Time of the first viscoplastic flow anywhere [s], if any.
    pub first_yield_time: Option<f64>,
    /// Checkerboard content of the velocity field at the end:
    /// `sqrt(sum c^2 / sum |v|^2)` with `c = (v00 - v10 - v01 + v11) / 4` over the lattice cells (of the body)
    /// (the pattern a 4-corner average cannot see).
    pub checkerboard: f64,
    /// Magnification of the deformed-configuration plot.
    pub magnify: f64,
}

/// Writes the end-of-run outputs of a bar: `fields.csv` (reference position `X`, current
/// position `x`, `sigma`, `v`, `evp`, displacement `u`) and the `.pvd` collection of its VTU
/// snapshots.
pub fn finish_bar(s: &Setup, out: &Path, last: &Snapshot, vtu: &[(f64, String)]) -> Result<(), RunError> {
    let mut csv = format!("X,x,sigma,v,evp,u{}\n", crate::outputs::strain::csv_header(last, 1));
    for (i, f) in last.fields.iter().enumerate() {
        let (p, u) = (last.reference[i][0], last.disp[i][0]);
        let _ = writeln!(csv, "{:e},{:e},{:e},{:e},{:e},{:e}{}", p, p + u, f.s[0], f.v[0], f.evp, u, crate::outputs::strain::csv_values(last, 1, i));
    }
    let path = out.join("fields.csv");
    write_atomic(&path, csv.as_bytes()).map_err(io(&path))?;
    crate::outputs::vtu::write_pvd(s, out, vtu)
}

/// Length of the rays of the direction scan: the largest that stays inside the body for every
/// angle from 10 to 80 degrees, `min(width / cos 10, height / sin 80)` (0.508 m for the paper's
/// specimen).
pub fn scan_length(width: f64, height: f64) -> f64 {
    (width / 10f64.to_radians().cos()).min(height / 80f64.to_radians().sin())
}

/// Bilinear interpolation of a lattice field at a reference point (clamped to the body).
fn bilinear(f: &[f64], dims: [usize; 2], h: [f64; 2], p: [f64; 2]) -> f64 {
    let [nx, ny] = dims;
    let gx = (p[0] / h[0]).clamp(0.0, (nx - 1) as f64);
    let gy = (p[1] / h[1]).clamp(0.0, (ny - 1) as f64);
    let i = (gx.floor() as usize).min(nx - 2);
    let j = (gy.floor() as usize).min(ny - 2);
    let (a, b) = (gx - i as f64, gy - j as f64);
    let at = |i: usize, j: usize| f[i + nx * j];
    (1.0 - a) * (1.0 - b) * at(i, j) + a * (1.0 - b) * at(i + 1, j) + (1.0 - a) * b * at(i, j + 1) + a * b * at(i + 1, j + 1)
}

/// The shear band figures of a final state (see [`BandReport`]).
pub fn band(s: &Snapshot, width: f64, height: f64, first_yield: Option<f64>, magnify: f64) -> BandReport {
    let dims = s.dims;
    let [nx, ny] = dims;
    let h = [width / (nx - 1) as f64, height / (ny - 1) as f64];
    let evp: Vec<f64> = s.fields.iter().map(|f| f.evp).collect();
    let (imax, &emax) = evp
        .iter()
        .enumerate()
        .fold((0, &f64::MIN), |a, b| if *b.1 > *a.1 { b } else { a });
    let at = s.reference[imax];
    let from_a = ((at[0] - width).powi(2) + at[1].powi(2)).sqrt() / h[0];
    // Direction scan from A = (width, 0) towards the upper left.
    let mut scan = Vec::new();
    let mut k = 20;
    while k <= 160 {
        let th = k as f64 * 0.5_f64;
        let (c, sn) = (th.to_radians().cos(), th.to_radians().sin());
        // Every ray has the same length, the largest that stays inside the body for every
        // scanned angle: rays of different lengths would weigh the strong corner region by
        // 1 / length and favour the shorter, flatter rays.
        let len = scan_length(width, height);
        let _ = c.max(sn);
        let step = 0.25 * h[0].min(h[1]);
        let m = (len / step).floor() as usize;
        let mut sum = 0.0;
        for q in 0..=m {
            let d = q as f64 * step;
            sum += bilinear(&evp, dims, h, [width - d * c, d * sn]);
        }
        scan.push((th, sum / (m + 1) as f64));
        k += 1;
    }
    let (angle, best) = scan.iter().fold((0.0, f64::MIN), |a, &(t, v)| if v > a.1 { (t, v) } else { a });
    let rival = scan
        .iter()
        .filter(|(t, _)| (t - angle).abs() >= 20.0)
        .map(|x| x.1)
        .fold(0.0_f64, f64::max);
    let contrast = if rival > 0.0 { best / rival } else { f64::INFINITY };
    let row = ((0.25 * height / h[1]).round() as usize).min(ny - 1);
    let row_vals: Vec<f64> = (0..nx).map(|i| evp[i + nx * row]).collect();
    let rmax = row_vals.iter().cloned().fold(0.0_f64, f64::max);
    let wcount = if rmax > 0.0 {
        row_vals.iter().filter(|&&v| v > 0.5 * rmax).count()
    } else {
        0
    };
    let present = (0..evp.len()).filter(|&i| s.exists(i)).count().max(1);
    let yielded = evp.iter().filter(|&&v| v > 0.0).count() as f64 / present as f64;
    let free_upper = (0..ny)
        .filter(|&j| j as f64 * h[1] > 0.5 * height)
        .map(|j| evp[nx - 1 + nx * j])
        .fold(0.0_f64, f64::max);
    // Checkerboard content of the velocity.
    let (mut cb, mut tot) = (0.0, 0.0);
    for j in 0..ny - 1 {
        for i in 0..nx - 1 {
            if !s.cell_exists(i + (nx - 1) * j) {
                continue;
            }
            let v = |i: usize, j: usize| s.fields[i + nx * j].v;
            for c in 0..2 {
                let q = (v(i, j)[c] - v(i + 1, j)[c] - v(i, j + 1)[c] + v(i + 1, j + 1)[c]) / 4.0;
                cb += q * q;
            }
        }
    }
    for f in &s.fields {
        tot += f.v[0] * f.v[0] + f.v[1] * f.v[1];
    }
    BandReport {
        evp_max: emax,
        evp_max_at: at,
        evp_max_from_a_spacings: from_a,
        angle_deg: angle,
        angle_mean_evp: best,
        contrast,
        width_at_quarter_height: wcount as f64 * h[0],
        width_row_y: row as f64 * h[1],
        yielded_fraction: yielded,
        free_side_upper_evp_max: free_upper,
        first_yield_time: first_yield,
        checkerboard: if tot > 0.0 { (cb / tot).sqrt() } else { 0.0 },
        magnify,
    }
}

/// `true` if the band figures of a run mean something: a viscoplastic material (`plastic`), the
/// paper's loading (`[loading]`: the top face pressed down, so that the band starts at corner A
/// `(width, 0)`; under `[[boundary]]` entries corner A is no particular place) and some
/// viscoplastic strain at the end (`evp_max > 0`; otherwise every figure is that of a zero
/// field).
pub fn band_means_something(s: &Setup, plastic: bool, r: &BandReport) -> bool {
    plastic && s.boundary.is_none() && r.evp_max > 0.0
}

/// Writes the end-of-run outputs of a specimen (`fields.csv`, the `.pvd` series,
/// `deformed.svg`; `evp.svg` if `plastic`) and returns its band figures when they mean
/// something ([`band_means_something`]). With no viscoplastic material `deformed.svg` is
/// coloured by the von Mises stress (the evp field is zero).
pub fn finish(
    s: &Setup,
    out: &Path,
    last: &Snapshot,
    vtu: &[(f64, String)],
    first_yield: Option<f64>,
    plastic: bool,
) -> Result<Option<BandReport>, RunError> {
    let Geometry::Specimen { width, height, .. } = s.geometry else {
        return Err(RunError::Io("not a specimen".into()));
    };
    let mut csv = format!("X,Y,x,y,sxx,syy,sxy,szz,vx,vy,evp{}\n", crate::outputs::strain::csv_header(last, 2));
    // The particles that exist (all of them for the whole box; no row outside the body).
    for (i, f) in last.fields.iter().enumerate().filter(|(i, _)| last.exists(*i)) {
        let (p, u) = (last.reference[i], last.disp[i]);
        let _ = writeln!(
            csv,
            "{:e},{:e},{:e},{:e},{:e},{:e},{:e},{:e},{:e},{:e},{:e}{}",
            p[0],
            p[1],
            p[0] + u[0],
            p[1] + u[1],
            f.s[0],
            f.s[1],
            f.s[3],
            f.s[2],
            f.v[0],
            f.v[1],
            f.evp,
            crate::outputs::strain::csv_values(last, 2, i)
        );
    }
    let path = out.join("fields.csv");
    write_atomic(&path, csv.as_bytes()).map_err(io(&path))?;
    crate::outputs::vtu::write_pvd(s, out, vtu)?;
    let report = band(last, width, height, first_yield, s.magnify);
    let report = band_means_something(s, plastic, &report).then_some(report);
    let mut maps = Vec::new();
    if plastic {
        maps.push(("evp.svg", map(s, last, width, height, false, Shade::Evp, report.as_ref())));
        maps.push(("deformed.svg", map(s, last, width, height, true, Shade::Evp, report.as_ref())));
    } else {
        maps.push(("deformed.svg", map(s, last, width, height, true, Shade::VonMises, None)));
    }
    for (name, svg) in maps {
        let p = out.join(name);
        write_atomic(&p, svg.as_bytes()).map_err(io(&p))?;
    }
    Ok(report)
}

/// The field a map colours its particles by.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Shade {
    /// The equivalent viscoplastic strain.
    Evp,
    /// The von Mises stress (an elastic body's maps).
    VonMises,
}

impl Shade {
    fn of(self, f: &tsph::Fields<f64>) -> f64 {
        match self {
            Shade::Evp => f.evp,
            Shade::VonMises => crate::outputs::strain::von_mises(&f.s),
        }
    }
}

/// Viridis-like colour map on [0, 1], as `#rrggbb`.
fn colour(t: f64) -> String {
    let c = rgb(t);
    format!("#{:02x}{:02x}{:02x}", c[0], c[1], c[2])
}

/// Maps of lattices with more real particles than this are drawn from a raster (an embedded
/// PNG, one pixel per particle for the evp map) instead of one SVG element per particle, so that
/// a 401 x 801 map stays a few MB.
pub const RASTER_ABOVE: usize = 20_000;

/// Viridis-like colour map on [0, 1].
fn rgb(t: f64) -> [u8; 3] {
    const STOPS: [[f64; 3]; 6] = [
        [68.0, 1.0, 84.0],
        [65.0, 68.0, 135.0],
        [42.0, 120.0, 142.0],
        [34.0, 168.0, 132.0],
        [122.0, 209.0, 81.0],
        [253.0, 231.0, 37.0],
    ];
    let t = if t.is_finite() { t.clamp(0.0, 1.0) } else { 0.0 };
    let x = t * 5.0;
    let k = (x.floor() as usize).min(4);
    let a = x - k as f64;
    core::array::from_fn(|q| (STOPS[k][q] * (1.0 - a) + STOPS[k + 1][q] * a).round() as u8)
}

/// Map of evp (`shade`) on the reference particles (Fig. 13), or the deformed particles (Fig.
/// 14); the band figures in the subtitle when they mean something (`r`).
fn map(s: &Setup, last: &Snapshot, width: f64, height: f64, deformed: bool, shade: Shade, r: Option<&BandReport>) -> String {
    let [nx, ny] = last.dims;
    let h = [width / (nx - 1) as f64, height / (ny - 1) as f64];
    let (ml, mt, mr, mb) = (60.0, 60.0, 170.0, 60.0);
    let sc = (640.0 / height).min(400.0 / width);
    let pw = ml + mr + width * sc;
    let ph = (mt + mb + height * sc).max(420.0);
    let px = |x: f64| ml + x * sc;
    let py = |y: f64| mt + (height - y) * sc;
    // The corner value dwarfs the band: the colour scale saturates at the 98th percentile.
    let mut sorted: Vec<f64> = last.fields.iter().enumerate().filter(|(i, _)| last.exists(*i)).map(|(_, f)| shade.of(f)).collect();
    let largest = r.map_or_else(|| sorted.iter().copied().fold(0.0_f64, f64::max), |r| r.evp_max);
    sorted.sort_by(|a, b| a.total_cmp(b));
    let emax = sorted
        .get(((sorted.len() as f64 * 0.98) as usize).min(sorted.len().saturating_sub(1)))
        .copied()
        .unwrap_or(0.0)
        .max(f64::MIN_POSITIVE);
    let mut o = String::new();
    let _ = writeln!(o, r#"<svg xmlns="http://www.w3.org/2000/svg" width="{pw}" height="{ph}" font-family="sans-serif" font-size="12">"#);
    let _ = writeln!(o, r#"<rect width="100%" height="100%" fill="white"/>"#);
    let title = if deformed && shade == Shade::VonMises {
        format!("{}: deformed real particles (displacement x{}), von Mises stress", s.name, s.magnify)
    } else if deformed {
        format!("{}: deformed real particles (displacement x{})", s.name, s.magnify)
    } else {
        format!("{}: viscoplastic strain evp", s.name)
    };
    let _ = writeln!(o, r#"<text x="{}" y="24" text-anchor="middle" font-size="14">{}</text>"#, pw / 2.0, esc(&title));
    if let Some(r) = r {
        let _ = writeln!(
            o,
            r#"<text x="{}" y="42" text-anchor="middle">t = {:.2} ms; band {:.1} deg from A, width {:.3} m at y = {:.2} m</text>"#,
            pw / 2.0,
            last.t * 1e3,
            r.angle_deg,
            r.width_at_quarter_height,
            r.width_row_y
        );
    } else {
        let _ = writeln!(o, r#"<text x="{}" y="42" text-anchor="middle">t = {:.2} ms</text>"#, pw / 2.0, last.t * 1e3);
    }
    let raster = last.fields.len() > RASTER_ABOVE;
    if raster && !deformed {
        let mut cv = crate::outputs::raster::Canvas::new(nx, ny);
        for (i, f) in last.fields.iter().enumerate().filter(|(i, _)| last.exists(*i)) {
            cv.set((i % nx) as i64, (ny - 1 - i / nx) as i64, rgb(shade.of(f) / emax));
        }
        let _ = writeln!(o, "{}", cv.svg_image(px(0.0), py(height), width * sc, height * sc));
    } else if raster {
        const K: f64 = 2.0; // pixels per SVG unit
        let mut cv = crate::outputs::raster::Canvas::new((pw * K).ceil() as usize, (ph * K).ceil() as usize);
        let rad = 0.3 * h[0] * sc * K;
        for (i, f) in last.fields.iter().enumerate().filter(|(i, _)| last.exists(*i)) {
            let (p, u) = (last.reference[i], last.disp[i]);
            let (x, y) = (p[0] + s.magnify * u[0], p[1] + s.magnify * u[1]);
            cv.disc(px(x) * K, py(y) * K, rad, rgb(shade.of(f) / emax));
        }
        let _ = writeln!(o, "{}", cv.svg_image(0.0, 0.0, cv.w as f64 / K, cv.h as f64 / K));
    }
    for (i, f) in last.fields.iter().enumerate() {
        if raster {
            break;
        }
        if !last.exists(i) {
            // No particle there (outside the body): nothing drawn.
            continue;
        }
        let p = last.reference[i];
        let c = colour(shade.of(f) / emax);
        if deformed {
            let u = last.disp[i];
            let (x, y) = (p[0] + s.magnify * u[0], p[1] + s.magnify * u[1]);
            if !(px(x).is_finite() && py(y).is_finite()) {
                // A magnified displacement beyond the f64 range: no coordinate to draw.
                continue;
            }
            let rad = 0.3 * h[0] * sc;
            let _ = writeln!(o, r#"<circle cx="{:.2}" cy="{:.2}" r="{rad:.2}" fill="{c}"/>"#, px(x), py(y));
        } else {
            let x0 = (p[0] - 0.5 * h[0]).max(0.0);
            let x1 = (p[0] + 0.5 * h[0]).min(width);
            let y0 = (p[1] - 0.5 * h[1]).max(0.0);
            let y1 = (p[1] + 0.5 * h[1]).min(height);
            let _ = writeln!(
                o,
                r#"<rect x="{:.2}" y="{:.2}" width="{:.2}" height="{:.2}" fill="{c}"/>"#,
                px(x0),
                py(y1),
                (x1 - x0) * sc + 0.3,
                (y1 - y0) * sc + 0.3
            );
        }
    }
    // Outline of the undeformed body, axes labels, corner A.
    let _ = writeln!(o, r#"<rect x="{}" y="{}" width="{:.2}" height="{:.2}" fill="none" stroke="black" stroke-dasharray="{}"/>"#, px(0.0), py(height), width * sc, height * sc, if deformed { "4 3" } else { "none" });
    let _ = writeln!(o, r#"<text x="{:.1}" y="{:.1}" text-anchor="start">A</text>"#, px(width) + 4.0, py(0.0) + 14.0);
    let _ = writeln!(o, r#"<text x="{:.1}" y="{:.1}" text-anchor="middle">x [m] (0 to {width})</text>"#, px(width / 2.0), py(0.0) + 30.0);
    let _ = writeln!(o, r#"<text x="20" y="{:.1}" text-anchor="middle" transform="rotate(-90 20 {:.1})">y [m] (0 to {height})</text>"#, py(height / 2.0), py(height / 2.0));
    // Colour bar.
    let (bx, by, bh) = (pw - mr + 60.0, mt + 10.0, 300.0);
    for q in 0..50 {
        let t0 = q as f64 / 50.0;
        let _ = writeln!(o, r#"<rect x="{bx}" y="{:.2}" width="18" height="{:.2}" fill="{}"/>"#, by + bh * (1.0 - t0 - 0.02), bh / 50.0 + 0.5, colour(t0 + 0.01));
    }
    let _ = writeln!(o, r#"<text x="{}" y="{}">{:.2e}</text>"#, bx + 22.0, by + 4.0, emax);
    let _ = writeln!(o, r#"<text x="{}" y="{}">and above</text>"#, bx + 22.0, by + 18.0);
    let _ = writeln!(o, r#"<text x="{}" y="{}">(max {:.2e})</text>"#, bx + 22.0, by + 32.0, largest);
    let _ = writeln!(o, r#"<text x="{}" y="{}">0</text>"#, bx + 22.0, by + bh);
    let label = match shade {
        Shade::Evp => "evp",
        Shade::VonMises => "von Mises [Pa]",
    };
    let _ = writeln!(o, r#"<text x="{}" y="{}">{label}</text>"#, bx, by - 6.0);
    o.push_str("</svg>\n");
    o
}

/// The structured T3 mesh of Fig. 15: `nx x ny` nodes, each cell split along its "/" diagonal.
pub fn mesh_svg(nx: usize, ny: usize, width: f64, height: f64) -> String {
    let sc = (640.0 / height).min(400.0 / width);
    let (ml, mt) = (50.0, 50.0);
    let (pw, ph) = (2.0 * ml + width * sc, 2.0 * mt + height * sc + 20.0);
    let px = |x: f64| ml + x * sc;
    let py = |y: f64| mt + (height - y) * sc;
    let (hx, hy) = (width / (nx - 1) as f64, height / (ny - 1) as f64);
    let mut o = String::new();
    let _ = writeln!(o, r#"<svg xmlns="http://www.w3.org/2000/svg" width="{pw:.0}" height="{ph:.0}" font-family="sans-serif" font-size="13">"#);
    let _ = writeln!(o, r#"<rect width="100%" height="100%" fill="white"/>"#);
    let _ = writeln!(
        o,
        r#"<text x="{:.1}" y="28" text-anchor="middle">T3 mesh: {nx} x {ny} nodes, {} triangles, diagonals "/"</text>"#,
        pw / 2.0,
        2 * (nx - 1) * (ny - 1)
    );
    for j in 0..ny - 1 {
        for i in 0..nx - 1 {
            let (x0, y0) = (i as f64 * hx, j as f64 * hy);
            let (x1, y1) = (x0 + hx, y0 + hy);
            let _ = writeln!(
                o,
                r##"<path d="M{:.1},{:.1} L{:.1},{:.1} L{:.1},{:.1} Z M{:.1},{:.1} L{:.1},{:.1}" fill="none" stroke="#555" stroke-width="0.6"/>"##,
                px(x0), py(y0), px(x1), py(y0), px(x1), py(y1), px(x1), py(y1), px(x0), py(y1)
            );
        }
    }
    let _ = writeln!(o, r#"<rect x="{:.1}" y="{:.1}" width="{:.1}" height="{:.1}" fill="none" stroke="black"/>"#, px(0.0), py(height), width * sc, height * sc);
    let _ = writeln!(o, r#"<text x="{:.1}" y="{:.1}">A</text>"#, px(width) + 4.0, py(0.0) + 14.0);
    o.push_str("</svg>\n");
    o
}
