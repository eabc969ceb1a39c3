//! `[[region]]` and `[body]` in case files: `tsph check` reports the body (particles, volumes
//! against the shape's exact measure), `tsph run` runs it, the shipped holed specimen yields at
//! its hole's rim first, and bad regions are refused with the entry, key, file and line.

use crate::common;
use common::*;

fn plate(region_lines: &str) -> String {
    format!(
        r#"[case]
kind = "specimen2d"
method = "tsph"
[geometry]
width = 0.08
height = 0.08
nx = 161
ny = 161
[material]
density = 2700.0
young = 7.0e10
poisson = 0.33
model = "elastic"
[[region]]
name = "plate"
kind = "box"
min = [0.0, 0.0]
max = [0.08, 0.08]
[[region]]
name = "hole"
kind = "ball"
center = [0.0, 0.0]
radius = 0.01
{region_lines}
[[boundary]]
face = "y+"
type = "traction"
normal = 1.0e6
[time]
dt = 1.0e-8
end = 1.0e-7
"#
    )
}

/// The numbers of `tsph check`'s "body volume" line: real, virtual, shape.
fn volumes(out: &str) -> [f64; 3] {
    let line = out.lines().find(|l| l.trim_start().starts_with("body volume")).unwrap_or_else(|| panic!("{out}"));
    let nums: Vec<f64> = line.split_whitespace().filter_map(|w| w.trim_end_matches(',').parse().ok()).collect();
    [nums[0], nums[1], nums[2]]
}

/// Expected: a quarter plate with a hole of radius a = 10 mm (20 spacings per radius) has the
/// area `W^2 - pi a^2 / 4` (the exact measure), from both particle sets and from the shape, to
/// 1e-12; `tsph run` runs it, and the particles in the hole (no material) stay exactly at rest.
#[test]
fn check_reports_the_holed_plate_and_run_runs_it() {
    let f = case_text("holed-plate", &plate("[[region]]\nname = \"body\"\nkind = \"difference\"\nof = [\"plate\", \"hole\"]\n[body]\nregion = \"body\""));
    let o = tsph(&["check", f.to_str().unwrap()]);
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let exact = 0.08 * 0.08 - std::f64::consts::PI * 1e-4 / 4.0;
    for v in volumes(&out) {
        assert!(((v - exact) / exact).abs() < 1e-9, "{v} vs {exact}: {out}"); // 10 digits printed
    }
    assert!(out.contains("closed forms"), "{out}");
    let dir = fresh("holed-plate-run");
    let o = tsph(&["run", f.to_str().unwrap(), "--out", dir.to_str().unwrap(), "--quiet"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let (names, rows) = csv(&dir.join("fields.csv"));
    let (x, y, vy) = (col(&names, "X"), col(&names, "Y"), col(&names, "vy"));
    let mut inside = 0;
    for r in &rows {
        // Nodes more than one spacing (0.5 mm) inside the hole hold no material.
        if r[x].hypot(r[y]) < 0.01 - 0.6e-3 {
            inside += 1;
            assert_eq!(r[vy], 0.0, "{r:?}");
        }
    }
    assert!(inside > 100, "{inside}");
    assert!(rows.iter().any(|r| r[vy] != 0.0));
}

/// Expected (the stress concentration of a hole, independent of the code): in the shipped
/// `plate_hole` (the paper's specimen with a central hole of radius 0.1 m), the incident
/// compressive wave of `rho c v` = 464 kPa stays below the yield stress in the bulk (the box
/// specimen first yields after the reflection from the fixed bottom, past 4.3 ms) but is
/// concentrated about threefold at the hole's rim where the wave passes it (Kirsch: the hoop
/// stress at `theta = 90` degrees is 3 times the remote uniaxial stress), so the body yields
/// first there: between the wave's arrival at the hole (0.4 m / 232 m/s = 1.7 ms) and 3 ms,
/// with the largest plastic strain at 2.6 ms within two spacings of the rim. The energy ledger
/// closes to 2 % (the box specimen on the same lattice: 0.8 %).
#[test]
fn the_holed_specimen_yields_first_at_the_rim() {
    let dir = fresh("plate-hole");
    let s = run(&case("plate_hole.toml"), &dir, &["time.end=2.6e-3"]);
    let t = s["band"]["first_yield_time"].as_f64().unwrap();
    assert!(t > 1.7e-3 && t < 3e-3, "{t}");
    let (names, rows) = csv(&dir.join("fields.csv"));
    let (x, y, evp) = (col(&names, "X"), col(&names, "Y"), col(&names, "evp"));
    let top = rows.iter().max_by(|a, b| a[evp].total_cmp(&b[evp])).unwrap();
    let r = top[x].hypot(top[y] - 0.5);
    assert!(top[evp] > 0.0 && (r - 0.1).abs() < 2.0 * 0.0125, "max evp {} at r = {r}", top[evp]);
    let e = s["energy_balance_error"].as_f64().unwrap();
    assert!(e.abs() < 0.02, "{e}");
}

/// Expected: each bad region is refused before anything runs, naming the entry's key and its
/// line: a name that `of` does not know, a region that contains itself, an open polygon, a body
/// region that does not exist, a region no body uses.
#[test]
fn bad_regions_name_the_key_and_the_line() {
    let cases = [
        ("unknown", "[[region]]\nname = \"body\"\nkind = \"difference\"\nof = [\"plate\", \"hol\"]\n[body]\nregion = \"body\"", "`region.of`", "`hol` is not the name"),
        ("itself", "[[region]]\nname = \"body\"\nkind = \"union\"\nof = [\"plate\", \"body\"]\n[body]\nregion = \"body\"", "`region.of`", "contains itself"),
        ("open", "[[region]]\nname = \"tri\"\nkind = \"polygon\"\nvertices = [[0.0, 0.0], [0.05, 0.0], [0.0, 0.05]]\n[body]\nregion = \"tri\"", "`region.vertices`", "not closed"),
        ("nobody", "[body]\nregion = \"plat\"", "`body.region`", "`plat` is not the name"),
        ("unused", "", "`region.name`", "no `[body] region = ...` uses it"),
    ];
    for (tag, lines, key, what) in cases {
        let f = case_text(&format!("region-{tag}"), &plate(lines));
        let o = tsph(&["check", f.to_str().unwrap()]);
        assert_eq!(o.status.code(), Some(2), "{tag}");
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(err.contains(key) && err.contains(what), "{tag}: {err}");
        assert!(err.contains(".toml:"), "{tag}: no line: {err}");
    }
}

/// Expected (the stress concentration of a notch, independent of the code): in the shipped
/// `notched_specimen` (the paper's specimen with a U-notch cut into its free side, its round root
/// of radius 0.03 m centred at (0.35, 0.5) m), the incident wave (464 kPa, below the yield stress
/// in the bulk) is concentrated at the notch's root, so the body yields there first: after the
/// wave reaches the notch (0.47 m / 232 m/s = 2.0 ms) and long before the box specimen yields
/// (past 4.3 ms), with the largest plastic strain at 3 ms within two spacings (25 mm) of the
/// root's apex (0.32, 0.5) m; and the run stays stable to 10 ms.
#[test]
fn the_notched_specimen_yields_first_at_the_root() {
    let dir = fresh("notched");
    let s = run(&case("notched_specimen.toml"), &dir, &["time.end=3e-3"]);
    let t = s["band"]["first_yield_time"].as_f64().unwrap();
    assert!(t > 2.0e-3 && t < 4.3e-3, "{t}");
    let (names, rows) = csv(&dir.join("fields.csv"));
    let (x, y, evp) = (col(&names, "X"), col(&names, "Y"), col(&names, "evp"));
    let top = rows.iter().max_by(|a, b| a[evp].total_cmp(&b[evp])).unwrap();
    let d = (top[x] - 0.32).hypot(top[y] - 0.5);
    assert!(top[evp] > 0.0 && d < 2.0 * 0.0125, "max evp {} at ({}, {})", top[evp], top[x], top[y]);
    let long = fresh("notched-long");
    run(&case("notched_specimen.toml"), &long, &["time.end=10e-3", "output.interval=10e-3"]);
}

/// Expected: the shipped 3D block with a cylindrical hole runs, its particle volumes add up to the
/// box's volume minus the cylinder's (closed forms, `tsph check`), the nodes inside the hole stay
/// at rest, and its energy ledger closes to 3 % while the half-sine load acts (work done equals
/// the energy in the body; the box block under the same load: 2.8 %, the ledger's own error).
#[test]
fn the_block_with_a_hole_runs() {
    let o = tsph(&["check", case("block_hole_3d.toml").to_str().unwrap()]);
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{out}");
    let exact = 0.25 * 0.5 * 0.125 - std::f64::consts::PI * 0.05 * 0.05 * 0.125;
    for v in volumes(&out) {
        assert!(((v - exact) / exact).abs() < 1e-9, "{v} vs {exact}: {out}");
    }
    let dir = fresh("block-hole");
    let s = run(&case("block_hole_3d.toml"), &dir, &["time.end=1e-3"]);
    let e = s["energy_balance_error"].as_f64().unwrap();
    assert!(e.abs() < 0.03, "{e}");
    let (names, rows) = csv(&dir.join("fields.csv"));
    let (x, y, vy) = (col(&names, "X"), col(&names, "Y"), col(&names, "vy"));
    let inside: Vec<&Vec<f64>> = rows.iter().filter(|r| (r[x] - 0.125).hypot(r[y] - 0.25) < 0.05 - 0.0125).collect();
    assert!(!inside.is_empty() && inside.iter().all(|r| r[vy] == 0.0));
}

/// Expected: `tsph check --json` prints one JSON object whose body volumes are the exact measure
/// of the quarter plate with a hole, `W^2 - pi a^2 / 4`, to 1e-12 (full precision, where the text
/// prints 10 digits), from both particle sets and from the shape, with the particle counts the
/// text prints.
#[test]
fn check_json_gives_the_body_volumes_in_full() {
    let f = case_text("holed-plate-json", &plate("[[region]]\nname = \"body\"\nkind = \"difference\"\nof = [\"plate\", \"hole\"]\n[body]\nregion = \"body\""));
    let o = tsph(&["check", "--json", f.to_str().unwrap()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let j: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let exact = 0.08 * 0.08 - std::f64::consts::PI * 1e-4 / 4.0;
    let b = &j["body"];
    for k in ["volume_particles", "volume_particles_virtual", "volume_shape"] {
        let v = b[k].as_f64().unwrap();
        assert!(((v - exact) / exact).abs() < 1e-12, "{k}: {v} vs {exact}");
    }
    assert_eq!(b["exact"], true);
    assert!(j["report"]["body"].as_str().unwrap().starts_with(&format!("{} real + {} virtual", b["real"], b["virtual_particles"])), "{j}");
    assert_eq!(j["n_real"], 161 * 161);
}
