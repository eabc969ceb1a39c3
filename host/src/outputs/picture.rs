//! `body.svg`: a picture of the discretised body, drawn from the case alone before a run starts
//! (`tsph run` writes it into the output folder first; `tsph check --picture FILE` writes it
//! without running), so that a user sees the geometry before waiting for a result.
//!
//! What it shows: every real particle that exists, as a dot coloured by its material (the legend
//! names them, interface materials `a|b` included, with their counts); the virtual particles
//! (the cells of the body) as small grey dots; the particles on the body's surface (cells the
//! shape cuts, [`tsph::Lattice::on_surface`]) ringed in black; the shape's exact boundary as a
//! thin red line (a contour of its signed distance, four samples per spacing); the lattice's box
//! as a dashed frame; on request (`output.normals = true`, `tsph check --picture FILE
//! --normals`) the outward normal of every surface particle as an arrow 1.5 spacings long. A 3D
//! block is drawn as its section on the lattice plane nearest `output.plane_z` (the plane of
//! `plane.svg`, by default the mid-plane): the particles of that plane, the cells of the layer
//! above it, the normals' in-plane components. A bar has no picture.
//!
//! Size: the dots of a row that are of one material are one dashed line (zero-length dashes with
//! round caps, one per spacing), so the file grows with the rows and the surface, not with the
//! particles: 3 to 12 kB for the shipped 2D and 3D cases, 66 kB for `plate_hole` at 401 x 801.

use crate::case::setup::{Geometry, Setup};
use crate::outputs::svg::esc;
use std::fmt::Write;
use tsph::{Lattice, Set};

/// The picture's file name in a run's folder.
pub const FILE: &str = "body.svg";

/// The colours of the materials by index (matplotlib's `tab10`; an index past them wraps).
const PALETTE: [&str; 10] = ["#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b", "#e377c2", "#7f7f7f", "#bcbd22", "#17becf"];

/// Samples of the shape's distance per spacing for its outline (at most [`OUTLINE_SAMPLES`]
/// along an axis).
const OUTLINE_PER_SPACING: usize = 4;
/// The most samples of the outline along one axis.
const OUTLINE_SAMPLES: usize = 1600;

/// One lattice plane as the picture draws it.
struct Section {
    /// Real particles per axis of the plane.
    n: [usize; 2],
    /// Spacing per axis \[m\].
    h: [f64; 2],
    /// The lattice box's extent in the plane \[m\].
    size: [f64; 2],
    /// The material index of each real particle of the plane (x fastest), `None` where none
    /// exists.
    real: Vec<Option<u8>>,
    /// Whether each cell of the plane's layer exists (x fastest).
    cells: Vec<bool>,
    /// Real particles on the body's surface, with their outward normal's in-plane components.
    surface: Vec<(usize, [f64; 2])>,
    /// The shape's boundary in the plane, as segments \[m\].
    outline: Vec<[[f64; 2]; 2]>,
    /// For a 3D block: which plane this is (`z = ... m, lattice plane k of nz`).
    plane: Option<String>,
}

/// The picture of the case's discretised body, or `None` for a bar. `normals`: draw the
/// surface particles' outward normals.
pub fn body_svg(s: &Setup, normals: bool) -> Option<String> {
    let sec = match s.geometry {
        Geometry::Bar { .. } => return None,
        Geometry::Specimen { width, height, nx, ny } => {
            let mut lat = Lattice::<f64, 2>::new([nx, ny], [width, height]).ok()?;
            let shape = s.shape::<2>();
            if let Some(sh) = shape {
                lat = lat.with_body(sh).ok()?;
            }
            let surface = (0..lat.len(Set::Real)).filter(|&i| lat.on_surface(i)).map(|i| {
                let m = lat.surface_normal(i);
                (i, [m[0], m[1]])
            });
            Section {
                n: [nx, ny],
                h: [lat.spacing()[0], lat.spacing()[1]],
                size: [width, height],
                real: (0..lat.len(Set::Real)).map(|i| lat.present(Set::Real, i).then(|| material(s, Set::Real, i))).collect(),
                cells: (0..lat.len(Set::Virtual)).map(|i| lat.present(Set::Virtual, i)).collect(),
                surface: surface.collect(),
                outline: shape.map_or_else(Vec::new, |sh| contour(&|p: [f64; 2]| sh.distance(&p).unwrap_or(1.0), [nx, ny], [width, height])),
                plane: None,
            }
        }
        Geometry::Block { width, height, depth, nx, ny, nz } => {
            let mut lat = Lattice::<f64, 3>::new([nx, ny, nz], [width, height, depth]).ok()?;
            let shape = s.shape::<3>();
            if let Some(sh) = shape {
                lat = lat.with_body(sh).ok()?;
            }
            let k = crate::outputs::block::plane_index(s.plane_z, depth, nz);
            let z = k as f64 * lat.spacing()[2];
            let kc = k.min(nz - 2);
            let plane = nx * ny;
            let real = (0..plane).map(|q| {
                let i = q + plane * k;
                lat.present(Set::Real, i).then(|| material(s, Set::Real, i))
            });
            let cells = (0..(nx - 1) * (ny - 1)).map(|q| lat.present(Set::Virtual, q + (nx - 1) * (ny - 1) * kc));
            let surface = (0..plane).filter(|&q| lat.on_surface(q + plane * k)).map(|q| {
                let m = lat.surface_normal(q + plane * k);
                (q, [m[0], m[1]])
            });
            Section {
                n: [nx, ny],
                h: [lat.spacing()[0], lat.spacing()[1]],
                size: [width, height],
                real: real.collect(),
                cells: cells.collect(),
                surface: surface.collect(),
                outline: shape.map_or_else(Vec::new, |sh| contour(&|p: [f64; 2]| sh.distance(&[p[0], p[1], z]).unwrap_or(1.0), [nx, ny], [width, height])),
                plane: Some(format!("section z = {} m (lattice plane {k} of {nz}, the cells above it)", crate::case::file::short(z))),
            }
        }
    };
    Some(draw(s, &sec, normals))
}

/// The material index of particle `i` of `set` (0 for a body of one material).
fn material(s: &Setup, set: Set, i: usize) -> u8 {
    s.assignment.as_ref().map_or(0, |a| a.of(set, i))
}

/// The names of the case's materials by index (`material` for one `[material]`).
fn names(s: &Setup) -> Vec<String> {
    if s.materials.is_empty() {
        vec!["material".into()]
    } else {
        s.materials.iter().map(|m| m.name.clone()).collect()
    }
}

/// The boundary of a shape, `dist` its signed distance (negative inside), in the box `[0, size]`
/// sampled on `n - 1` cells per axis times [`OUTLINE_PER_SPACING`]: marching squares, a saddle
/// resolved by the value at the square's centre. Samples on the box's faces are taken a hair
/// inside it, so that a part of the shape's boundary lying on a face (which the frame draws)
/// gives no line.
fn contour(dist: &dyn Fn([f64; 2]) -> f64, n: [usize; 2], size: [f64; 2]) -> Vec<[[f64; 2]; 2]> {
    let cells = |k: usize| ((n[k] - 1) * OUTLINE_PER_SPACING).clamp(1, OUTLINE_SAMPLES);
    let m = [cells(0), cells(1)];
    let g = [size[0] / m[0] as f64, size[1] / m[1] as f64];
    let at = |a: usize, b: usize| -> [f64; 2] {
        let hair = [1e-9 * size[0], 1e-9 * size[1]];
        [(a as f64 * g[0]).clamp(hair[0], size[0] - hair[0]), (b as f64 * g[1]).clamp(hair[1], size[1] - hair[1])]
    };
    let mut v = vec![0.0; (m[0] + 1) * (m[1] + 1)];
    for b in 0..=m[1] {
        for a in 0..=m[0] {
            v[a + (m[0] + 1) * b] = dist(at(a, b));
        }
    }
    let val = |a: usize, b: usize| v[a + (m[0] + 1) * b];
    let mut out = Vec::new();
    for b in 0..m[1] {
        for a in 0..m[0] {
            // Corners counter-clockwise from (a, b); edges bottom, right, top, left.
            let c = [(a, b), (a + 1, b), (a + 1, b + 1), (a, b + 1)];
            let d: Vec<f64> = c.iter().map(|&(i, j)| val(i, j)).collect();
            if d.iter().all(|&x| x < 0.0) || d.iter().all(|&x| x >= 0.0) {
                continue;
            }
            let mut cross: Vec<(usize, [f64; 2])> = Vec::with_capacity(4);
            for e in 0..4 {
                let (p, q) = (e, (e + 1) % 4);
                if (d[p] < 0.0) != (d[q] < 0.0) {
                    let t = d[p] / (d[p] - d[q]);
                    let (xp, xq) = (at(c[p].0, c[p].1), at(c[q].0, c[q].1));
                    cross.push((e, [xp[0] + t * (xq[0] - xp[0]), xp[1] + t * (xq[1] - xp[1])]));
                }
            }
            match cross.len() {
                2 => out.push([cross[0].1, cross[1].1]),
                4 => {
                    let mid = [(a as f64 + 0.5) * g[0], (b as f64 + 0.5) * g[1]];
                    // The centre on corner 0's side: corners 1 and 3 are cut off; else 0 and 2.
                    if (dist(mid) < 0.0) == (d[0] < 0.0) {
                        out.push([cross[0].1, cross[1].1]);
                        out.push([cross[2].1, cross[3].1]);
                    } else {
                        out.push([cross[3].1, cross[0].1]);
                        out.push([cross[1].1, cross[2].1]);
                    }
                }
                _ => {}
            }
        }
    }
    out
}

/// The dots of a lattice row, one dashed line per run of equal keys: the `d` attribute of each
/// key's path, in `paths` (indexed by key). `x0`, `y`: the row's first position in pixels;
/// `step`: the spacing in pixels (as the dash pattern prints it).
fn runs(paths: &mut [String], keys: &[Option<usize>], x0: f64, y: f64, step: f64) {
    let mut i = 0;
    while i < keys.len() {
        let Some(k) = keys[i] else {
            i += 1;
            continue;
        };
        let mut j = i + 1;
        while j < keys.len() && keys[j] == Some(k) {
            j += 1;
        }
        // Zero-length dashes every `step` along a line through the run's dots (a hair longer,
        // so that the last dash falls inside it).
        let len = (j - i - 1) as f64 * step + 0.01 * step;
        if let Some(p) = paths.get_mut(k) {
            let _ = write!(p, "M{:.2} {y:.2}h{len:.3}", x0 + i as f64 * step);
        }
        i = j;
    }
}

fn draw(s: &Setup, sec: &Section, normals: bool) -> String {
    let [nx, ny] = sec.n;
    let [w, h] = sec.size;
    let sc = (560.0 / w).min(600.0 / h);
    let (ml, mt, mr, mb) = (50.0, 70.0, 230.0, 50.0);
    let (pw, ph) = ((ml + mr + w * sc).max(600.0), (mt + mb + h * sc).max(360.0));
    let px = |x: f64| ml + x * sc;
    let py = |y: f64| mt + (h - y) * sc;
    let pitch = sec.h[0].min(sec.h[1]) * sc;
    let names = names(s);
    let k_max = sec.real.iter().flatten().map(|&k| usize::from(k) + 1).max().unwrap_or(1).max(names.len());
    let colour = |k: usize| PALETTE[k % PALETTE.len()];
    let mut o = String::new();
    let _ = writeln!(o, r#"<svg xmlns="http://www.w3.org/2000/svg" width="{pw:.0}" height="{ph:.0}" font-family="sans-serif" font-size="12">"#);
    let _ = writeln!(o, r#"<rect width="100%" height="100%" fill="white"/>"#);
    let real_n = sec.real.iter().flatten().count();
    let cells_n = sec.cells.iter().filter(|&&c| c).count();
    let _ = writeln!(o, r#"<text x="{:.1}" y="22" text-anchor="middle" font-size="14">{}: the discretised body</text>"#, pw / 2.0, esc(&s.name));
    let what = match &sec.plane {
        None => format!("{real_n} real + {cells_n} virtual particles of the lattice's {} + {}, {} on the surface", nx * ny, (nx - 1) * (ny - 1), sec.surface.len()),
        Some(_) => format!("{real_n} real + {cells_n} virtual particles in the section, {} on the surface", sec.surface.len()),
    };
    let _ = writeln!(o, r#"<text x="{:.1}" y="40" text-anchor="middle">{}</text>"#, pw / 2.0, esc(&what));
    let spacing = format!("dx = {} m, dy = {} m", crate::case::file::short(sec.h[0]), crate::case::file::short(sec.h[1]));
    let line3 = match &sec.plane {
        None => spacing,
        Some(p) => format!("{p}; {spacing}"),
    };
    let _ = writeln!(o, r#"<text x="{:.1}" y="56" text-anchor="middle">{}</text>"#, pw / 2.0, esc(&line3));
    // The lattice's box.
    let _ = writeln!(o, r##"<rect x="{:.2}" y="{:.2}" width="{:.2}" height="{:.2}" fill="none" stroke="#888" stroke-dasharray="4 3"/>"##, px(0.0), py(h), w * sc, h * sc);
    // Virtual particles: small grey dots, a dashed line per run of cells.
    let step = sec.h[0] * sc;
    let step = format!("{step:.4}").parse::<f64>().unwrap_or(step);
    let mut grey = vec![String::new()];
    for j in 0..ny - 1 {
        let row: Vec<Option<usize>> = (0..nx - 1).map(|i| sec.cells[i + (nx - 1) * j].then_some(0)).collect();
        runs(&mut grey, &row, px(0.5 * sec.h[0]), py((j as f64 + 0.5) * sec.h[1]), step);
    }
    let dots = |o: &mut String, d: &str, stroke: &str, width: f64| {
        if !d.is_empty() {
            let _ = writeln!(o, r#"<path d="{d}" fill="none" stroke="{stroke}" stroke-width="{width:.2}" stroke-linecap="round" stroke-dasharray="0 {step}"/>"#);
        }
    };
    dots(&mut o, &grey[0], "#aaa", 0.22 * pitch);
    // Surface particles: a black disc under the material's dot (a ring).
    if !sec.surface.is_empty() {
        let mut d = String::new();
        for &(q, _) in &sec.surface {
            let _ = write!(d, "M{:.2} {:.2}h0", px((q % nx) as f64 * sec.h[0]), py((q / nx) as f64 * sec.h[1]));
        }
        let _ = writeln!(o, r#"<path d="{d}" fill="none" stroke="black" stroke-width="{:.2}" stroke-linecap="round"/>"#, 0.85 * pitch);
    }
    // Real particles: one path per material.
    let mut paths = vec![String::new(); k_max];
    for j in 0..ny {
        let row: Vec<Option<usize>> = (0..nx).map(|i| sec.real[i + nx * j].map(usize::from)).collect();
        runs(&mut paths, &row, px(0.0), py(j as f64 * sec.h[1]), step);
    }
    for (k, d) in paths.iter().enumerate() {
        dots(&mut o, d, colour(k), 0.5 * pitch);
    }
    // The shape's exact boundary.
    if !sec.outline.is_empty() {
        let mut d = String::new();
        for [a, b] in &sec.outline {
            let _ = write!(d, "M{:.2} {:.2}L{:.2} {:.2}", px(a[0]), py(a[1]), px(b[0]), py(b[1]));
        }
        let _ = writeln!(o, r##"<path d="{d}" fill="none" stroke="#d00" stroke-width="0.8"/>"##);
    }
    if normals && !sec.surface.is_empty() {
        let len = (1.5 * pitch).max(8.0);
        let mut d = String::new();
        for &(q, m) in &sec.surface {
            let norm = m[0].hypot(m[1]);
            if norm.is_nan() || norm <= 1e-12 {
                continue;
            }
            // Pixels: y down.
            let (ux, uy) = (m[0] / norm, -m[1] / norm);
            let (x, y) = (px((q % nx) as f64 * sec.h[0]), py((q / nx) as f64 * sec.h[1]));
            let (tx, ty) = (x + len * ux, y + len * uy);
            let (c, sn, head) = (0.906_f64, 0.423_f64, 0.3 * len); // cos, sin of 25 degrees
            let (lx, ly) = (tx - head * (c * ux - sn * uy), ty - head * (sn * ux + c * uy));
            let (rx, ry) = (tx - head * (c * ux + sn * uy), ty - head * (-sn * ux + c * uy));
            let _ = write!(d, "M{x:.2} {y:.2}L{tx:.2} {ty:.2}M{lx:.2} {ly:.2}L{tx:.2} {ty:.2}L{rx:.2} {ry:.2}");
        }
        let _ = writeln!(o, r##"<path d="{d}" fill="none" stroke="#222" stroke-width="0.8"/>"##);
    }
    // Axes.
    let _ = writeln!(o, r#"<text x="{:.1}" y="{:.1}" text-anchor="middle">x [m] (0 to {})</text>"#, px(w / 2.0), py(0.0) + 30.0, crate::case::file::short(w));
    let _ = writeln!(o, r#"<text x="20" y="{0:.1}" text-anchor="middle" transform="rotate(-90 20 {0:.1})">y [m] (0 to {1})</text>"#, py(h / 2.0), crate::case::file::short(h));
    // Legend: the materials with their counts, then the marks.
    let (lx, mut ly) = (pw - mr + 20.0, mt + 10.0);
    let mut count = vec![0usize; k_max];
    for k in sec.real.iter().flatten() {
        count[usize::from(*k)] += 1;
    }
    let _ = writeln!(o, r#"<text x="{lx:.1}" y="{ly:.1}">real particles by material</text>"#);
    for (k, c) in count.iter().enumerate() {
        ly += 18.0;
        let name = names.get(k).map_or("?", |n| n.as_str());
        let _ = writeln!(o, r#"<circle cx="{:.1}" cy="{:.1}" r="5" fill="{}"/>"#, lx + 6.0, ly - 4.0, colour(k));
        let _ = writeln!(o, r#"<text x="{:.1}" y="{ly:.1}">{} ({c})</text>"#, lx + 18.0, esc(name));
    }
    ly += 26.0;
    let _ = writeln!(o, r#"<circle cx="{:.1}" cy="{:.1}" r="6" fill="black"/><circle cx="{0:.1}" cy="{1:.1}" r="3.5" fill="{2}"/>"#, lx + 6.0, ly - 4.0, colour(0));
    let _ = writeln!(o, r#"<text x="{:.1}" y="{ly:.1}">on the surface ({})</text>"#, lx + 18.0, sec.surface.len());
    ly += 18.0;
    let _ = writeln!(o, r##"<circle cx="{:.1}" cy="{:.1}" r="2" fill="#aaa"/>"##, lx + 6.0, ly - 4.0);
    let _ = writeln!(o, r#"<text x="{:.1}" y="{ly:.1}">virtual particle ({cells_n})</text>"#, lx + 18.0);
    if !sec.outline.is_empty() {
        ly += 18.0;
        let _ = writeln!(o, r##"<path d="M{:.1} {:.1}h12" stroke="#d00" stroke-width="0.8"/>"##, lx, ly - 4.0);
        let _ = writeln!(o, r#"<text x="{:.1}" y="{ly:.1}">the shape's boundary</text>"#, lx + 18.0);
    }
    if normals && !sec.surface.is_empty() {
        ly += 18.0;
        let _ = writeln!(o, r##"<path d="M{:.1} {:.1}h12m-4 -3l4 3l-4 3" fill="none" stroke="#222" stroke-width="0.8"/>"##, lx, ly - 4.0);
        let _ = writeln!(o, r#"<text x="{:.1}" y="{ly:.1}">outward normal</text>"#, lx + 18.0);
    }
    ly += 18.0;
    let _ = writeln!(o, r##"<path d="M{:.1} {:.1}h12" stroke="#888" stroke-dasharray="4 3"/>"##, lx, ly - 4.0);
    let _ = writeln!(o, r#"<text x="{:.1}" y="{ly:.1}">the lattice's box</text>"#, lx + 18.0);
    o.push_str("</svg>\n");
    o
}
