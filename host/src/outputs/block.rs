//! Outputs of a 3D block (`block3d`) besides its VTU snapshots ([`crate::outputs::vtu`]): `fields.csv` with
//! every component, and `plane.svg`, a map of one field on the lattice plane `z = output.plane_z`.

use crate::outputs::write::write_atomic;
use crate::error::{io, RunError};
use crate::outputs::snapshot::Snapshot;
use crate::case::setup::{Geometry, Setup};
use crate::outputs::svg::esc;
use crate::outputs::vtu::STRESS;
use std::fmt::Write;
use std::path::Path;

/// Lattice dimensions of a 3D snapshot.
fn dims(s: &Snapshot) -> [usize; 3] {
    [s.dims[0], s.dims[1], s.nz.max(1)]
}

/// The value of field `name` (`output.plane_field`) of one particle.
fn field_value(name: &str, f: &tsph::Fields<f64>) -> f64 {
    match name {
        "vx" => f.v[0],
        "vy" => f.v[1],
        "vz" => f.v[2],
        "evp" => f.evp,
        other => STRESS.iter().position(|s| *s == other).map_or(0.0, |c| f.s[c]),
    }
}

/// The index of the lattice plane nearest to `z` [m] on `nz` particles over `depth`.
pub fn plane_index(z: f64, depth: f64, nz: usize) -> usize {
    let h = depth / (nz.max(2) - 1) as f64;
    ((z / h).round().max(0.0) as usize).min(nz.saturating_sub(1))
}

/// `plane.svg`: the field `s.plane_field` on the lattice plane nearest `z = s.plane_z`, one pixel
/// per particle, a diverging colour scale symmetric about zero (blue negative, red positive).
pub fn plane_svg(s: &Setup, last: &Snapshot) -> String {
    let Geometry::Block { width, height, depth, .. } = s.geometry else {
        return String::new();
    };
    let [nx, ny, nz] = dims(last);
    let k = plane_index(s.plane_z, depth, nz);
    let z = k as f64 * depth / (nz - 1) as f64;
    let vals: Vec<f64> = (0..nx * ny).map(|q| last.fields.get(q + nx * ny * k).map_or(0.0, |f| field_value(&s.plane_field, f))).collect();
    let vmax = vals.iter().fold(0.0_f64, |a, v| a.max(v.abs())).max(f64::MIN_POSITIVE);
    let colour = |v: f64| -> [u8; 3] {
        let t = (v / vmax).clamp(-1.0, 1.0);
        let w = |a: f64| (255.0 * (1.0 - a)).round() as u8;
        if t >= 0.0 { [255, w(t), w(t)] } else { [w(-t), w(-t), 255] }
    };
    let mut cv = crate::outputs::raster::Canvas::new(nx, ny);
    for (q, &v) in vals.iter().enumerate() {
        cv.set((q % nx) as i64, (ny - 1 - q / nx) as i64, colour(v));
    }
    let sc = (560.0 / height).min(480.0 / width);
    let (ml, mt, mr, mb) = (60.0, 60.0, 150.0, 50.0);
    let (pw, ph) = (ml + mr + width * sc, (mt + mb + height * sc).max(380.0));
    let mut o = String::new();
    let _ = writeln!(o, r#"<svg xmlns="http://www.w3.org/2000/svg" width="{pw:.1}" height="{ph:.1}" font-family="sans-serif" font-size="12">"#);
    let _ = writeln!(o, r#"<rect width="100%" height="100%" fill="white"/>"#);
    let title = format!("{}: {} on the plane z = {} m (lattice plane {k} of {nz})", s.name, s.plane_field, crate::case::file::short(z));
    let _ = writeln!(o, r#"<text x="{:.1}" y="24" text-anchor="middle" font-size="14">{}</text>"#, pw / 2.0, esc(&title));
    let _ = writeln!(o, r#"<text x="{:.1}" y="42" text-anchor="middle">t = {:.3} ms</text>"#, pw / 2.0, last.t * 1e3);
    let _ = writeln!(o, "{}", cv.svg_image(ml, mt, width * sc, height * sc));
    let _ = writeln!(o, r#"<rect x="{ml}" y="{mt}" width="{:.2}" height="{:.2}" fill="none" stroke="black"/>"#, width * sc, height * sc);
    let _ = writeln!(o, r#"<text x="{:.1}" y="{:.1}" text-anchor="middle">x [m] (0 to {width})</text>"#, ml + width * sc / 2.0, mt + height * sc + 30.0);
    let _ = writeln!(o, r#"<text x="20" y="{0:.1}" text-anchor="middle" transform="rotate(-90 20 {0:.1})">y [m] (0 to {height})</text>"#, mt + height * sc / 2.0);
    let (bx, by, bh) = (pw - mr + 50.0, mt + 10.0, 300.0);
    for q in 0..50 {
        let t0 = 1.0 - 2.0 * (q as f64 + 0.5) / 50.0;
        let [r, g, b] = colour(t0 * vmax);
        let _ = writeln!(o, r##"<rect x="{bx}" y="{:.2}" width="18" height="{:.2}" fill="#{r:02x}{g:02x}{b:02x}"/>"##, by + bh * q as f64 / 50.0, bh / 50.0 + 0.5);
    }
    let _ = writeln!(o, r#"<text x="{}" y="{}">{:.3e}</text>"#, bx + 22.0, by + 4.0, vmax);
    let _ = writeln!(o, r#"<text x="{}" y="{}">0</text>"#, bx + 22.0, by + bh / 2.0 + 4.0);
    let _ = writeln!(o, r#"<text x="{}" y="{}">{:.3e}</text>"#, bx + 22.0, by + bh + 4.0, -vmax);
    let _ = writeln!(o, r#"<text x="{}" y="{}">{}</text>"#, bx, by - 6.0, esc(&s.plane_field));
    o.push_str("</svg>\n");
    o
}

/// Writes the end-of-run outputs of a block: `fields.csv` (reference and current positions,
/// the six stresses, the velocity and evp of every real particle of the body, x fastest), the `.pvd`
/// collection and `plane.svg`.
pub fn finish(s: &Setup, out: &Path, last: &Snapshot, vtu: &[(f64, String)]) -> Result<(), RunError> {
    let mut csv = format!("X,Y,Z,x,y,z,sxx,syy,szz,sxy,syz,szx,vx,vy,vz,evp{}\n", crate::outputs::strain::csv_header(last, 3));
    // The particles that exist (all of them for the whole box; no row outside the body).
    for (i, f) in last.fields.iter().enumerate().filter(|(i, _)| last.exists(*i)) {
        let (p, u) = (last.reference[i], last.disp[i]);
        let (pz, uz) = (last.z_reference.get(i).copied().unwrap_or(0.0), last.z_disp.get(i).copied().unwrap_or(0.0));
        let _ = write!(csv, "{:e},{:e},{:e},{:e},{:e},{:e}", p[0], p[1], pz, p[0] + u[0], p[1] + u[1], pz + uz);
        for c in 0..6 {
            let _ = write!(csv, ",{:e}", f.s[c]);
        }
        let _ = writeln!(csv, ",{:e},{:e},{:e},{:e}{}", f.v[0], f.v[1], f.v[2], f.evp, crate::outputs::strain::csv_values(last, 3, i));
    }
    let path = out.join("fields.csv");
    write_atomic(&path, csv.as_bytes()).map_err(io(&path))?;
    crate::outputs::vtu::write_pvd(s, out, vtu)?;
    let path = out.join("plane.svg");
    write_atomic(&path, plane_svg(s, last).as_bytes()).map_err(io(&path))
}
