//! Conditions on named parts of a body's surface (`[[boundary]] surface = "REGION"`) and initial
//! states per region (`[[initial]]`): what they prescribe, the keys reachable by `--set`, and the
//! errors that name the key.

use crate::common;
use common::*;

const A: f64 = 0.01; // the hole's radius [m]
const H: f64 = 0.001; // the lattice spacing [m]

/// A quarter plate of 40 mm with a hole of radius 10 mm at the origin (10 spacings per radius),
/// symmetric at x = 0 and y = 0, and `entries` as its further `[[boundary]]` entries (and any
/// other tables).
fn holed(entries: &str) -> String {
    format!(
        r#"[case]
kind = "specimen2d"
[geometry]
width = 0.04
height = 0.04
nx = 41
ny = 41
[material]
density = 2700.0
young = 7.0e10
poisson = 0.33
model = "elastic"
[[region]]
name = "plate"
kind = "box"
min = [0.0, 0.0]
max = [0.04, 0.04]
[[region]]
name = "hole"
kind = "ball"
center = [0.0, 0.0]
radius = 0.01
[[region]]
name = "quarter"
kind = "difference"
of = ["plate", "hole"]
[body]
region = "quarter"
[[boundary]]
face = "x-"
type = "symmetry"
[[boundary]]
face = "y-"
type = "symmetry"
{entries}
[time]
dt = 8.0e-8
end = 8.0e-7
"#
    )
}

/// Runs case text `text` with `set`; returns the rows of `fields.csv` as (x, y, sxx, syy, sxy,
/// vx, vy).
fn fields(tag: &str, text: &str, set: &[&str]) -> Vec<[f64; 7]> {
    let f = case_text(tag, text);
    let dir = fresh(tag);
    run(&f, &dir, set);
    let (names, rows) = csv(&dir.join("fields.csv"));
    let k: Vec<usize> = ["X", "Y", "sxx", "syy", "sxy", "vx", "vy"].iter().map(|n| col(&names, n)).collect();
    rows.iter().map(|r| core::array::from_fn(|j| r[k[j]])).collect()
}

/// The rim particles: the nodes within half a spacing of the hole's circle (their Voronoi cell
/// is cut by it, so they are surface particles whose nearest surface is the hole's), with the
/// hole's outward normal of the body there, `-(x, y) / r`.
fn rim(rows: &[[f64; 7]]) -> Vec<([f64; 7], [f64; 2])> {
    rows.iter()
        .filter(|r| (r[0].hypot(r[1]) - A).abs() < 0.49 * H)
        .map(|r| {
            let rr = r[0].hypot(r[1]);
            (*r, [-r[0] / rr, -r[1] / rr])
        })
        .collect()
}

/// Expected (the definitions of docs/case-files.md, "Conditions on surfaces"): a traction entry
/// on the hole's surface leaves `sigma . n = -p n` on every rim particle in its local frame
/// (`-p` the normal traction, a pressure `p`; the tangential traction zero), `shear` adds `t_s s`
/// along `s = (-n_y, n_x)`; `--set boundary[2].normal` changes the pressure; a `fixed` rim stays
/// at rest and a `velocity` rim moves with `v . n` prescribed.
#[test]
fn conditions_on_the_hole_act_in_its_local_frame() {
    let load = "[[boundary]]\nsurface = \"hole\"\ntype = \"traction\"\nnormal = -1.0e6\n";
    for (tag, set, p) in [("pressure", vec![], 1.0e6), ("pressure-set", vec!["boundary[2].normal=-2.5e6"], 2.5e6)] {
        let rows = fields(tag, &holed(load), &set);
        let rim = rim(&rows);
        assert!(rim.len() > 12, "{}", rim.len());
        for (r, n) in &rim {
            let t = [r[2] * n[0] + r[4] * n[1], r[4] * n[0] + r[3] * n[1]];
            // To 1e-6 of p: a node on a face of the box takes the normal a hair (1e-6 spacings)
            // inside the box (docs/case-files.md, "Bodies").
            assert!((t[0] + p * n[0]).abs() < 1e-6 * p && (t[1] + p * n[1]).abs() < 1e-6 * p, "{tag}: {r:?}: traction {t:?}");
        }
        // The body moved: the pressure pushes the rim outwards (v . n < 0 on the rim).
        assert!(rim.iter().map(|(r, n)| r[5] * n[0] + r[6] * n[1]).sum::<f64>() < 0.0);
    }
    let shear = fields("shear", &holed(&format!("{load}shear = 3.0e5\n")), &[]);
    for (r, n) in rim(&shear) {
        let (t, s) = ([r[2] * n[0] + r[4] * n[1], r[4] * n[0] + r[3] * n[1]], [-n[1], n[0]]);
        assert!((t[0] * n[0] + t[1] * n[1] + 1.0e6).abs() < 1.0 && (t[0] * s[0] + t[1] * s[1] - 3.0e5).abs() < 1.0, "{r:?}: {t:?}");
    }
    // Squeezed by the top face: a fixed rim stays at rest, a velocity rim moves at v . n = -0.2.
    let top = "[[boundary]]\nface = \"y+\"\ntype = \"traction\"\nnormal = -1.0e6\n";
    let fixed = fields("fixed", &holed(&format!("{top}[[boundary]]\nsurface = \"hole\"\ntype = \"fixed\"\n")), &["time.end=4e-6"]);
    for (r, _) in rim(&fixed) {
        assert!(r[5] == 0.0 && r[6] == 0.0, "{r:?}");
    }
    let moved = fields("velocity", &holed(&format!("{top}[[boundary]]\nsurface = \"hole\"\ntype = \"velocity\"\nnormal = -0.2\n")), &[]);
    for (r, n) in rim(&moved) {
        assert!((r[5] * n[0] + r[6] * n[1] + 0.2).abs() < 1e-6, "{r:?}");
        // No tangential traction.
        let t = [r[2] * n[0] + r[4] * n[1], r[4] * n[0] + r[3] * n[1]];
        assert!((t[0] * -n[1] + t[1] * n[0]).abs() < 1.0, "{r:?}: {t:?}");
    }
    // A free entry is the default; an absorbing rim runs.
    for (tag, kind) in [("free", "free"), ("absorbing", "absorbing")] {
        let rows = fields(tag, &holed(&format!("{top}[[boundary]]\nsurface = \"hole\"\ntype = \"{kind}\"\n")), &[]);
        assert!(rows.iter().all(|r| r.iter().all(|x| x.is_finite())));
    }
}

/// Expected: each bad `surface` entry is refused before anything runs (exit 2), naming the
/// entry's key and its line: a region that does not exist (a load on a surface that does not
/// exist), a region the body is not built from, a region of the body whose boundary holds no
/// surface particle (a surface name that matches no particle), `face` and `surface` together,
/// neither, `symmetry` or `range` on a surface, a surface without a `[body]`, two entries on the
/// same surface, an unknown `body.traction`.
#[test]
fn bad_surface_entries_name_the_key() {
    let far = "[[region]]\nname = \"far\"\nkind = \"ball\"\ncenter = [1.0, 1.0]\nradius = 0.01\n";
    let cases: Vec<(&str, String, &str, &str)> = vec![
        ("unknown", holed("[[boundary]]\nsurface = \"hol\"\ntype = \"traction\"\nnormal = -1e6"), "`boundary.surface` (entry 3", "`hol` is not the name of a [[region]]"),
        (
            "not-body",
            holed(&format!("{far}[[boundary]]\nsurface = \"far\"\ntype = \"free\"")),
            "`boundary.surface` (entry 3",
            "region `far` is not part of the body",
        ),
        (
            "no-particle",
            holed(&format!("{far}[[region]]\nname = \"q2\"\nkind = \"difference\"\nof = [\"quarter\", \"far\"]\n[[boundary]]\nsurface = \"far\"\ntype = \"traction\"\nnormal = -1e6")).replace("region = \"quarter\"", "region = \"q2\""),
            "`boundary.surface` (entry 3",
            "holds no particle of the body's surface",
        ),
        ("both", holed("[[boundary]]\nface = \"x+\"\nsurface = \"hole\"\ntype = \"free\""), "`boundary.surface` (entry 3", "not both"),
        ("neither", holed("[[boundary]]\ntype = \"free\""), "`boundary.face` (entry 3", "`surface = \"REGION\"`"),
        ("symmetry", holed("[[boundary]]\nsurface = \"hole\"\ntype = \"symmetry\""), "`boundary.type` (entry 3", "`symmetry` is for the faces"),
        ("range", holed("[[boundary]]\nsurface = \"hole\"\ntype = \"traction\"\nnormal = -1e6\nrange = [0.0, 0.005]"), "`boundary.range` (entry 3", "is for the faces of the box"),
        (
            "twice",
            holed("[[boundary]]\nsurface = \"hole\"\ntype = \"traction\"\nnormal = -1e6\n[[boundary]]\nsurface = \"hole\"\ntype = \"free\""),
            "`boundary.surface` (entry 4",
            "names the surface of region `hole` as entry 3",
        ),
        (
            "no-body",
            holed("[[boundary]]\nsurface = \"hole\"\ntype = \"free\"").replace("[body]\nregion = \"quarter\"\n", "").replace("name = \"quarter\"\nkind = \"difference\"\nof = [\"plate\", \"hole\"]\n", "name = \"quarter\"\nkind = \"box\"\nmin = [0.0, 0.0]\nmax = [0.04, 0.04]\n[[material]]\nname = \"m\"\nmodel = \"elastic\"\ndensity = 2700.0\nyoung = 7.0e10\npoisson = 0.33\nregion = \"quarter\"\n").replace("[material]\ndensity = 2700.0\nyoung = 7.0e10\npoisson = 0.33\nmodel = \"elastic\"\n", ""),
            "`boundary.surface` (entry 3",
            "has no `[body]`",
        ),
        ("traction-key", holed("").replace("region = \"quarter\"\n", "region = \"quarter\"\ntraction = \"smooth\"\n"), "`body.traction`", "valid: `nodes`"),
    ];
    for (tag, text, key, what) in cases {
        let f = case_text(&format!("surface-{tag}"), &text);
        let o = tsph(&["check", f.to_str().unwrap()]);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{tag}: {err}");
        assert!(err.contains(key) && err.contains(what), "{tag}: {err}");
        assert!(err.contains(".toml:"), "{tag}: no line: {err}");
    }
    // The same through --set: the error names the --set.
    let f = case_text("surface-set", &holed("[[boundary]]\nsurface = \"hole\"\ntype = \"free\""));
    let o = tsph(&["check", f.to_str().unwrap(), "--set", "boundary[2].surface=hol"]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("--set boundary[2].surface") && err.contains("`hol` is not the name"), "{err}");
}

/// A bar of the paper's material (c = 200 m/s, rho c = 4e5 Pa s/m), 1 m on 101 particles, both
/// ends free, with `initial` as its initial state.
fn bar(initial: &str) -> String {
    format!(
        r#"[case]
kind = "bar1d"
[geometry]
length = 1.0
particles = 101
[material]
density = 2000.0
young = 8.0e7
model = "elastic"
{initial}
[[boundary]]
face = "x-"
type = "free"
[[boundary]]
face = "x+"
type = "free"
[time]
dt = 2.5e-5
end = 4.75e-3
[[probe]]
name = "s_interface"
field = "sigma"
x = 0.5
[[probe]]
name = "v_interface"
field = "v"
x = 0.5
"#
    )
}

/// The mean and the largest deviation from `exact` of probe `name` over `t0 < t < t1`.
fn plateau(names: &[String], rows: &[Vec<f64>], name: &str, t0: f64, t1: f64, exact: f64) -> (f64, f64) {
    let s: Vec<f64> = series(names, rows, name).into_iter().filter(|&(t, _)| t > t0 && t < t1).map(|(_, v)| v).collect();
    let mean = s.iter().sum::<f64>() / s.len() as f64;
    (mean, s.iter().fold(0.0_f64, |m, v| m.max((v - exact).abs())))
}

/// Expected (the Riemann problem of two layers of equal impedance `Z = rho c`, one moving at `v`
/// into the other at rest: the interface takes the velocity `v / 2` and the stress `-Z v / 2` at
/// once, and keeps them until the waves come back from the free ends, `2 (L / 2) / c` = 5 ms
/// later): in a bar whose left half starts at 1 m/s (`[[initial]] x = [0, 0.5]`) the interface
/// particle (its Voronoi cell halved by x = 0.5) starts at, and keeps, 0.5 m/s to round-off, and
/// its stress, zero at the start, reaches -2e5 Pa within 20 steps (the deviation falls fourfold
/// per step) and then holds it to 1e-9 of `Z v` (measured 2e-13) from 0.5 ms to 4 ms with the
/// default scheme; the paper's scheme (`limiter = "none"`) rings about it, within 3e-4 of `Z v`
/// from 1 ms (measured 2.4e-4) and 1e-5 from 1.5 ms (6e-6). `--set initial[0].velocity=[2.0]`
/// doubles both.
#[test]
fn a_moving_layer_hits_a_resting_one() {
    let init = "[[initial]]\nx = [0.0, 0.5]\nvelocity = [1.0]\n";
    let z = 2000.0 * 200.0;
    for (tag, set, v, windows) in [
        ("layer", vec![], 1.0, vec![(0.5e-3, 1e-9)]),
        ("layer-none", vec!["scheme.limiter=none"], 1.0, vec![(1e-3, 3e-4), (1.5e-3, 1e-5)]),
        ("layer-set", vec!["initial[0].velocity=[2.0]"], 2.0, vec![(0.5e-3, 1e-9)]),
    ] {
        let (_, names, rows) = run_history(&case_text(tag, &bar(init)), tag, &set);
        let (_, dv) = plateau(&names, &rows, "v_interface", -1.0, 4.0e-3, 0.5 * v);
        assert!(dv < 1e-12 * v, "{tag}: velocity {dv}");
        for (t0, bound) in windows {
            let (ms, ds) = plateau(&names, &rows, "s_interface", t0, 4.0e-3, -0.5 * z * v);
            eprintln!("{tag}: interface stress from {t0} s: mean {ms:.9e} (exact {:.9e}), largest deviation {:.2e} of Z v", -0.5 * z * v, ds / (z * v));
            assert!(ds < bound * z * v, "{tag} from {t0} s: {ds}");
        }
    }
}

/// A 2D column 0.5 m x 1 m of the paper's material (plane strain, nu = 0.3) on 21 x 41 particles,
/// its x faces symmetry planes (a plane wave), its y faces free, the region `top` (y >= 0.5 m)
/// moving down at 1 m/s into the resting bottom half.
fn layers(extra: &str) -> String {
    format!(
        r#"[case]
kind = "specimen2d"
[geometry]
width = 0.5
height = 1.0
nx = 21
ny = 41
[material]
density = 2000.0
young = 8.0e7
poisson = 0.3
model = "elastic"
[[region]]
name = "top"
kind = "box"
min = [0.0, 0.5]
max = [0.5, 1.0]
[[initial]]
region = "top"
velocity = [0.0, -1.0]
{extra}
[[boundary]]
face = "x-"
type = "symmetry"
[[boundary]]
face = "x+"
type = "symmetry"
[time]
dt = 5.0e-5
end = 2.0e-3
[[probe]]
name = "s_interface"
field = "syy"
x = 0.25
y = 0.5
"#
    )
}

/// Expected (the same Riemann problem in 2D at normal incidence, with the P-wave impedance
/// `rho c_p`, `c_p^2 = E (1 - nu) / ((1 + nu) (1 - 2 nu) rho)`): a moving layer of a layered
/// column (`[[initial]] region = "top"`) hits the resting one; the interface stress reaches
/// `-rho c_p v / 2` within 1.3 ms and then holds it to 1e-9 (measured 6e-15) until the waves
/// return from the free ends (0.5 m / 232 m/s = 2.15 ms later than the start); `--set
/// initial[0].velocity=[0.0,-2.0]` doubles it.
#[test]
fn a_moving_layer_of_a_layered_column() {
    let z = (2000.0 * p_modulus(8e7, 0.3)).sqrt();
    for (tag, set, v) in [("column", vec![], 1.0), ("column-set", vec!["initial[0].velocity=[0.0,-2.0]"], 2.0)] {
        let (_, names, rows) = run_history(&case_text(tag, &layers("")), tag, &set);
        let (ms, ds) = plateau(&names, &rows, "s_interface", 1.3e-3, 2.0e-3, -0.5 * z * v);
        eprintln!("{tag}: interface stress {ms:.9e} (exact {:.9e}, largest deviation {:.2e} of Z v)", -0.5 * z * v, ds / (z * v));
        assert!(ds < 1e-9 * z * v, "{tag}: {ds}");
    }
}

/// Expected: bad `[[initial]]` entries are refused naming the entry's key and line: regions that
/// overlap, a region that does not exist, one that holds no particle of the body, `x` in 2D,
/// `region` in a bar, two entries without a region, `region` in a single `[initial]` table.
#[test]
fn bad_initial_entries_name_the_key() {
    let overlap = "[[region]]\nname = \"mid\"\nkind = \"box\"\nmin = [0.0, 0.4]\nmax = [0.5, 0.6]\n[[initial]]\nregion = \"mid\"\nvelocity = [0.0, 1.0]";
    let outside = "[[region]]\nname = \"away\"\nkind = \"ball\"\ncenter = [5.0, 5.0]\nradius = 0.1\n[[initial]]\nregion = \"away\"\nvelocity = [0.0, 1.0]";
    let cases: Vec<(&str, String, &str, &str)> = vec![
        ("overlap", layers(overlap), "`initial.region` (entry 2", "overlaps entry 1's"),
        ("unknown", layers("[[initial]]\nregion = \"bottom\"\nvelocity = [0.0, 1.0]"), "`initial.region` (entry 2", "`bottom` is not the name"),
        ("empty", layers(outside), "`initial.region` (entry 2", "holds no particle of the body"),
        ("x-in-2d", layers("[[initial]]\nx = [0.0, 0.1]"), "`initial.x` (entry 2", "is for a bar"),
        ("region-in-bar", bar("[[initial]]\nregion = \"top\"\nvelocity = [1.0]"), "`initial.region` (entry 1", "is for 2D and 3D"),
        ("two-rests", layers("[[initial]]\nvelocity = [0.0, 1.0]\n[[initial]]\nstress = { xx = 1.0 }"), "`initial.region` (entry 3", "only one [[initial]] entry gives the state of the rest"),
        ("table", bar("[initial]\nx = [0.0, 0.5]\nvelocity = [1.0]"), "`initial.x`", "is for [[initial]] entries"),
    ];
    for (tag, text, key, what) in cases {
        let f = case_text(&format!("initial-{tag}"), &text);
        let o = tsph(&["check", f.to_str().unwrap()]);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{tag}: {err}");
        assert!(err.contains(key) && err.contains(what), "{tag}: {err}");
        assert!(err.contains(".toml:"), "{tag}: no line: {err}");
    }
}
