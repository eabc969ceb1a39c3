//! The 2D plane-strain specimen of section 4.2 through the `tsph` command: the shear band
//! (Fig. 13), mesh independence, stability, first yield, the output files. Thresholds are the
//! acceptance figures of the specimen issue unless a comment gives another source.

use crate::common;

use common::{case, csv, run_command, tmp};
use std::path::PathBuf;

/// Runs the shipped specimen with `set` into a fresh folder; returns the summary and the folder.
fn run(name: &str, set: &[&str]) -> (serde_json::Value, PathBuf) {
    let out = tmp(name);
    (common::run(&case("specimen_2d.toml"), &out, set), out)
}

fn f(v: &serde_json::Value, k: &str) -> f64 {
    v[k].as_f64().unwrap_or_else(|| panic!("{k} missing in {v}"))
}

/// The band of Fig. 13: its strongest point at corner A, its direction 45 +/- 5 degrees, and it
/// stands out from every direction 20 degrees or more away by 1.5x.
fn check_band(s: &serde_json::Value) {
    let b = &s["band"];
    assert!(f(b, "evp_max_from_a_spacings") <= 2.0, "{b}");
    let angle = f(b, "angle_deg");
    assert!((40.0..=50.0).contains(&angle), "band angle {angle}: {b}");
    assert!(f(b, "contrast") >= 1.5, "{b}");
    assert!(f(b, "width_at_quarter_height") > 0.0, "{b}");
}

#[test]
fn shipped_specimen_forms_the_band() {
    let (s, out) = run("shipped", &[]);
    check_band(&s);
    assert_eq!(s["n_real"], 861);
    assert_eq!(s["n_virtual"], 800);
    assert_eq!(s["steps"], 250);
    assert_eq!(s["complete"], true);
    // Plastic run to 10 ms stays finite and bounded.
    assert!(f(&s, "max_speed") <= 2.0, "{s}");
    // fields.csv: one row per real particle with the documented columns, all finite.
    let (names, rows) = csv(&out.join("fields.csv"));
    // (the total strain's columns last: docs/outputs.md)
    assert_eq!(names.join(","), "X,Y,x,y,sxx,syy,sxy,szz,vx,vy,evp,exx,eyy,ezz,exy");
    assert_eq!(rows.len(), 861);
    assert!(rows.iter().all(|r| r.len() == 15 && r.iter().all(|v| v.is_finite())));
    // The top face moved down by v * tf = 8 mm (the pulse), to the step.
    let top: Vec<&Vec<f64>> = rows.iter().filter(|r| r[1] == 1.0).collect();
    assert_eq!(top.len(), 21);
    for r in top {
        assert!((r[3] - (1.0 - 8e-3)).abs() < 1e-9, "top y {}", r[3]);
    }
    // ParaView collection and snapshots, and the two maps.
    let pvd = std::fs::read_to_string(out.join("specimen_2d.pvd")).unwrap();
    let files: Vec<&str> = pvd.lines().filter_map(|l| l.split("file=\"").nth(1)).map(|r| r.trim_end_matches("\"/>")).collect();
    assert_eq!(files.len(), 11, "snapshots at 0, 1, ..., 10 ms: {pvd}");
    for fl in files {
        let v = String::from_utf8_lossy(&std::fs::read(out.join(fl)).unwrap()).into_owned();
        assert!(v.contains(r#"NumberOfPoints="861" NumberOfCells="800""#));
        assert!(v.trim_end().ends_with("</VTKFile>"));
    }
    for svg in ["evp.svg", "deformed.svg"] {
        let t = std::fs::read_to_string(out.join(svg)).unwrap();
        assert!(t.starts_with("<svg") && t.trim_end().ends_with("</svg>"));
    }
}

/// The paper's claim of mesh independence: at 41 x 81 particles (dt halved) the band angle,
/// measured the same way, changes by at most 3 degrees.
#[test]
fn band_angle_is_mesh_independent() {
    let (a, _) = run("coarse", &[]);
    let (b, _) = run("fine", &["geometry.nx=41", "geometry.ny=81", "time.dt=2e-5"]);
    check_band(&b);
    let (ta, tb) = (f(&a["band"], "angle_deg"), f(&b["band"], "angle_deg"));
    assert!((ta - tb).abs() <= 3.0, "21 x 41: {ta}, 41 x 81: {tb}");
}

/// Unseen resolution and a stronger fluidity, checked the same way.
#[test]
fn other_resolution_and_fluidity_form_the_band() {
    let (s, _) = run("31x61", &["geometry.nx=31", "geometry.ny=61", "time.dt=2.667e-5"]);
    check_band(&s);
    let (s, _) = run("gamma50", &["material.fluidity=50"]);
    check_band(&s);
}

/// Stability of the elastic specimen to 40 ms. The energy criterion is in the core's tests
/// (tests/specimen.rs). Here: the speed stays bounded by twice the loading velocity (a free
/// surface doubles the particle velocity of a wave reflected there, so the exact solution may
/// reach 2 m/s; see docs/validation.md for why the speed is not bounded by 1.5 m/s), and no checkerboard
/// grows: its share of the velocity field stays below 5 % at 20 and at 40 ms.
#[test]
fn elastic_specimen_is_stable_to_40_ms() {
    let (s20, o20) = run("el20", &["material.model=elastic", "time.end=20e-3"]);
    let (s40, o40) = run("el40", &["material.model=elastic", "time.end=40e-3"]);
    assert!(f(&s40, "max_speed") <= 2.0, "{s40}");
    // An elastic run has no band block (nothing yields); the checkerboard share of the velocity
    // is computed here from fields.csv by its definition (docs/guide.md, "summary.json").
    assert!(s20["band"].is_null() && s40["band"].is_null(), "{s40}");
    let (c20, c40) = (checkerboard(&o20), checkerboard(&o40));
    assert!(c20 < 0.05 && c40 < 0.05, "checkerboard {c20} at 20 ms, {c40} at 40 ms");
    assert!(s40["first_yield_time"].is_null());
}

/// The checkerboard share of the end velocity field of a 21 x 41 run in `out`: per lattice cell
/// `q = (v_00 - v_10 - v_01 + v_11) / 4` (the odd-even mode's amplitude, per component), and
/// `sqrt(sum q^2 / sum |v|^2)` over the cells and the particles.
fn checkerboard(out: &std::path::Path) -> f64 {
    let (names, mut rows) = csv(&out.join("fields.csv"));
    let (cx, cy) = (common::col(&names, "X"), common::col(&names, "Y"));
    let (vx, vy) = (common::col(&names, "vx"), common::col(&names, "vy"));
    rows.sort_by(|a, b| a[cy].total_cmp(&b[cy]).then(a[cx].total_cmp(&b[cx])));
    let (nx, ny) = (21, 41);
    assert_eq!(rows.len(), nx * ny);
    let v = |i: usize, j: usize, c: usize| rows[i + nx * j][if c == 0 { vx } else { vy }];
    let mut cb = 0.0;
    for j in 0..ny - 1 {
        for i in 0..nx - 1 {
            for c in 0..2 {
                let q = (v(i, j, c) - v(i + 1, j, c) - v(i, j + 1, c) + v(i + 1, j + 1, c)) / 4.0;
                cb += q * q;
            }
        }
    }
    let tot: f64 = rows.iter().map(|r| r[vx] * r[vx] + r[vy] * r[vy]).sum();
    (cb / tot).sqrt()
}

/// Before the P wave reaches the bottom (1 m / c_p = 4.31 ms, c_p = sqrt((lambda + 2G)/rho) =
/// 232 m/s), nothing yields in the lower half of the specimen, where the band forms. (Near the
/// top of the symmetry axis the converged elastic solution itself reaches the yield stress at
/// about 4.0 ms and exceeds it by at most 6 % by 4.28 ms (5.30e5 Pa at 41 x 81 and 81 x 161, see
/// docs/validation.md), so the flow there is bounded by gamma phi dt = 25 * 0.06 * 0.3e-3 = 4.5e-4.)
#[test]
fn nothing_yields_low_before_the_reflection() {
    let (_, out) = run("early", &["time.end=4.28e-3"]);
    let text = std::fs::read_to_string(out.join("fields.csv")).unwrap();
    for l in text.lines().skip(1) {
        let r: Vec<f64> = l.split(',').map(|v| v.parse().unwrap()).collect();
        if r[1] < 0.5 {
            assert_eq!(r[10], 0.0, "yield at {:?} before the reflection", &r[..2]);
        }
        assert!(r[10] < 4.5e-4, "evp {} at {:?}", r[10], &r[..2]);
    }
}

#[test]
fn bad_specimen_inputs_exit_2() {
    for (set, expect) in [
        ("geometry.nx=2", "geometry.nx"),
        ("material.poisson=0.5", "material.poisson"),
        ("geometry.length=1.0", "geometry.length"),
        ("time.dt=2e-4", "stability limit"),
        ("output.interval=-1", "output.interval"),
    ] {
        let o = run_command(&case("specimen_2d.toml"), &tmp("bad"), &[set]).output().unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{set}: {err}");
        assert!(err.starts_with("error:") && err.contains(expect), "{set}: {err}");
    }
}
