//! The 3D block (`block3d`), against answers from the physics: the 2D specimen as a 3D slab with
//! symmetric z faces (plane strain is the slab's exact state), the 1D P-wave bar (a block with
//! symmetric sides is in uniaxial strain), and energy conservation once the load is off.

use crate::common;

use common::{bin, case, case_text, col, csv, p_modulus, run_command, series, summary, tmp};
use std::path::{Path, PathBuf};
use tsph_host::outputs::analytic::ElasticBar;
use tsph_host::outputs::metrics::compare;

/// Runs `file` with `--set` overrides into a fresh folder, which it returns (with the summary).
fn run(file: &Path, tag: &str, set: &[&str]) -> (PathBuf, serde_json::Value) {
    let out = tmp(tag);
    let s = common::run(file, &out, set);
    (out, s)
}

/// The paper's specimen (host/cases/specimen_2d.toml: Perzyna, softening, the top pushed down
/// for 8 ms) written as a block3d slab of `nz = 3` with both z faces `symmetry`; the four other
/// faces are the specimen's paper conditions as `[[boundary]]` entries.
fn slab(nx: usize, ny: usize, end: f64) -> String {
    let dz = 0.5 / (nx - 1) as f64;
    format!(
        r#"
[case]
kind = "block3d"
[geometry]
width = 0.5
height = 1.0
depth = {depth}
nx = {nx}
ny = {ny}
nz = 3
[material]
density = 2000.0
young = 8.0e7
poisson = 0.3
model = "perzyna"
yield_stress = 5.0e5
hardening = -8.0e6
fluidity = 25.0
exponent = 1.0
residual_yield = 1.0e5
[[boundary]]
face = "x-"
type = "symmetry"
[[boundary]]
face = "x+"
type = "free"
[[boundary]]
face = "y-"
type = "fixed"
[[boundary]]
face = "y+"
type = "velocity"
normal = -1.0
time = {{ shape = "pulse", duration = 8.0e-3 }}
[[boundary]]
face = "z-"
type = "symmetry"
[[boundary]]
face = "z+"
type = "symmetry"
[time]
dt = 4.0e-5
end = {end}
[scheme]
limiter = "none"
[kernel]
h_over_dx = 0.6
[output]
interval = 1.0e-3
"#,
        depth = 2.0 * dz
    )
}

/// Compares the slab's `fields.csv` (every z plane) with the 2D specimen's: returns the largest
/// out-of-plane component relative to the 2D run's largest stress, speed and displacement
/// (`vz`, `syz`, `szx`, `z - Z`: zero in plane strain), and per in-plane field the relative L2
/// difference over the particles of the worst z plane.
fn slab_difference(d2: &Path, d3: &Path) -> (f64, Vec<(&'static str, f64)>) {
    let (n2, r2) = csv(&d2.join("fields.csv"));
    let (n3, r3) = csv(&d3.join("fields.csv"));
    let per_plane = r2.len();
    assert_eq!(r3.len(), 3 * per_plane, "the slab has three planes of the 2D lattice");
    let mut l2 = Vec::new();
    for f in ["sxx", "syy", "szz", "sxy", "vx", "vy", "evp"] {
        let (k2, k3) = (col(&n2, f), col(&n3, f));
        let norm: f64 = r2.iter().map(|r| r[k2] * r[k2]).sum::<f64>().sqrt();
        let mut worst = 0.0_f64;
        for plane in 0..3 {
            let mut e = 0.0;
            for (i, a) in r2.iter().enumerate() {
                let b = &r3[plane * per_plane + i];
                // Same particle: the reference positions agree.
                assert_eq!((a[col(&n2, "X")], a[col(&n2, "Y")]), (b[col(&n3, "X")], b[col(&n3, "Y")]));
                e += (a[k2] - b[k3]).powi(2);
            }
            // (evp is zero everywhere before the first yield: then the difference itself.)
            worst = worst.max(if norm > 0.0 { e.sqrt() / norm } else { e.sqrt() });
        }
        l2.push((f, worst));
    }
    let mut out_of_plane = 0.0_f64;
    let big = |names: &[String], rows: &[Vec<f64>], fs: &[&str]| fs.iter().map(|f| rows.iter().map(|r| r[col(names, f)].abs()).fold(0.0, f64::max)).fold(0.0, f64::max);
    let (smax, vmax) = (big(&n2, &r2, &["sxx", "syy", "sxy"]), big(&n2, &r2, &["vx", "vy"]));
    for (f, scale) in [("vz", vmax), ("syz", smax), ("szx", smax)] {
        let k = col(&n3, f);
        for r in &r3 {
            out_of_plane = out_of_plane.max(r[k].abs() / scale);
        }
    }
    let umax = r2.iter().map(|r| (r[col(&n2, "y")] - r[col(&n2, "Y")]).abs()).fold(0.0, f64::max);
    let (z, zk) = (col(&n3, "z"), col(&n3, "Z"));
    for r in &r3 {
        out_of_plane = out_of_plane.max((r[z] - r[zk]).abs() / umax);
    }
    (out_of_plane, l2)
}

/// (a) The 2D specimen is the plane-strain state of a slab whose z faces are symmetry planes:
/// `vz = 0` and `syz = szx = 0` hold everywhere, so the 3D equations reduce to the 2D ones
/// exactly. The slab (21 x 41 x 3) keeps plane strain to round-off (checked to 1e-9 of the
/// largest stress, speed and displacement).
///
/// Its in-plane fields are the 2D specimen's to round-off when the lattice's weights reduce
/// exactly to the 2D ones, which takes two things (docs/method.md, "Kernel shape"):
/// - mirrored supports on the symmetry faces (`kernel.symmetry = "mirror"`): with the paper's
///   grown supports (`"grow"`) a real particle on an edge of the slab (a z face meeting an x or y
///   face) has all its virtual neighbours on one side along two axes and grows its support where
///   the 2D particle it stands for uses its nearest neighbours: relative L2 differences of 1 to
///   6 % at 2 ms (measured);
/// - a separable kernel (`kernel.shape = "product"`): the free and loaded faces' particles need
///   grown, one-sided supports in 2D and in 3D alike; with the radial kernel the z offset
///   `dz / 2` of their 3D neighbours changes the neighbours' relative weights (`w(sqrt(r^2 +
///   z^2))` is not proportional to `w(r)`): measured 1.3e-4 to 9.1e-4 at 2 ms. With the product
///   kernel the z direction contributes one common factor that the corrections divide out.
///
/// The expected value of the product-kernel rows is therefore the 2D run itself, to round-off (1e-9
/// relative, the issue's bound) over the whole 10 ms run, through the yielding and the band.
///
/// The last row is a lattice and support the shipped case does not use (31 x 61, `h0 = 0.7 dx`,
/// another time step): the reduction holds for other lattices as long as a virtual particle's
/// support holds just its cell's corners (`h0 < 0.75 dx`) and the z spacing is the in-plane one
/// (docs/method.md, "Kernel shape").
#[test]
fn specimen_as_a_3d_slab_keeps_plane_strain() {
    let runs = [
        (21, 41, "mirror", "product", 10e-3, 1e-9, vec![]),
        (21, 41, "mirror", "radial", 2e-3, 3e-3, vec![]),
        (21, 41, "grow", "radial", 2e-3, 0.1, vec![]),
        (31, 61, "mirror", "product", 6e-3, 1e-9, vec!["geometry.nx=31", "geometry.ny=61", "kernel.h_over_dx=0.7", "time.dt=2.5e-5"]),
    ];
    for (nx, ny, sym, shape, end, bound, extra) in runs {
        let tag = format!("{nx}-{sym}-{shape}");
        let f = case_text(&format!("slab-{tag}"), &slab(nx, ny, end));
        let mut set = vec![format!("time.end={end}"), format!("kernel.symmetry={sym}"), format!("kernel.shape={shape}")];
        set.extend(extra.iter().map(|s| s.to_string()));
        let set: Vec<&str> = set.iter().map(|s| s.as_str()).collect();
        let (d2, s2) = run(&case("specimen_2d.toml"), &format!("spec2d-{tag}"), &set);
        // The slab's text has its lattice already; the other overrides apply to both runs.
        let set3: Vec<&str> = set[1..].iter().copied().filter(|s| !s.starts_with("geometry.")).collect();
        let (d3, s3) = run(&f, &format!("slab-{tag}"), &set3);
        assert_eq!(s2["complete"], true);
        assert_eq!(s3["complete"], true);
        let (out_of_plane, l2) = slab_difference(&d2, &d3);
        println!("specimen as a 3D slab ({nx} x {ny} x 3, {end} s, kernel.symmetry = {sym}, kernel.shape = {shape}, {extra:?}): out-of-plane components {out_of_plane:.3e} of the in-plane scales; relative L2 from the 2D fields {l2:?}");
        assert!(out_of_plane < 1e-9, "{tag}: {out_of_plane}");
        for (f, e) in &l2 {
            assert!(*e < bound, "{tag}, {f}: {e}");
        }
        let _ = std::fs::remove_dir_all(&d2);
        let _ = std::fs::remove_dir_all(&d3);
    }
}

/// (b) `block3d_pulse.toml`: symmetric sides keep the block in uniaxial strain, the 1D P-wave
/// problem: the bottom stress is the exact d'Alembert wall stress of a bar with the P-wave
/// modulus, pushed at the top (the bar's x = 0) for 2 ms and fixed at the bottom (x = L).
#[test]
fn block_with_symmetric_sides_is_the_p_wave_bar() {
    let (d, s) = run(&case("block3d_pulse.toml"), "pulse", &[]);
    assert_eq!(s["complete"], true);
    let bar = ElasticBar { length: 1.0, density: 2000.0, young: p_modulus(8e7, 0.3), v0: 1.0, duration: 2e-3 };
    let (names, rows) = csv(&d.join("history.csv"));
    let series = |name: &str| -> Vec<(f64, f64)> {
        let k = col(&names, name);
        rows.iter().map(|r| (r[0], r[k])).collect()
    };
    let zp = (2000.0 * bar.young).sqrt();
    for (name, limiter) in [("syy_bottom", "monotone"), ("bottom_traction", "monotone")] {
        let m = compare(&series(name), 10e-3, |t| bar.stress(1.0, t)).unwrap();
        println!("block3d_pulse ({limiter}): L1 of {name} against the P-wave bar {:.4}, plateau {:.4}, overshoot {:.4}, peak {:.4e} Pa", m.l1, m.plateau, m.overshoot, m.peak);
        // Reflected at the fixed bottom: twice the incident amplitude rho c_p v0.
        assert!((m.peak - 2.0 * zp).abs() < 1e-3 * zp, "{name} peak {}", m.peak);
        assert!(m.l1 < 0.15, "{name} L1 {}", m.l1);
    }
    // Arrival within 3 steps of H / c_p.
    let first = series("syy_bottom").into_iter().find(|p| p.1 < -0.5 * zp).unwrap().0;
    assert!((first - 1.0 / bar.c()).abs() <= 3.0 * 4e-5, "arrival {first} vs {}", 1.0 / bar.c());
    // Uniaxial strain: the exact motion is vertical, and so is the lattice's with the default
    // scheme (its symmetry faces mirror their supports): no lateral speed beyond round-off. The
    // solution keeps the block's mirror symmetries (x -> W - x, z -> D - z, x <-> z), which an
    // indexing error along one axis would break.
    let (n, f) = csv(&d.join("fields.csv"));
    let (vx, vz, vy) = (col(&n, "vx"), col(&n, "vz"), col(&n, "vy"));
    let vmax = f.iter().map(|r| r[vy].abs()).fold(0.0, f64::max);
    let lateral = f.iter().map(|r| r[vx].abs().max(r[vz].abs())).fold(0.0, f64::max);
    println!("block3d_pulse: largest lateral speed {:.3e} of the largest vertical one", lateral / vmax);
    assert!(lateral <= 1e-12 * vmax, "lateral motion {lateral} of {vmax}");
    let at = |i: usize, j: usize, k: usize| &f[i + 11 * (j + 41 * k)];
    for k in 0..11 {
        for j in 0..41 {
            for i in 0..11 {
                let (a, b, c) = (at(i, j, k), at(10 - i, j, k), at(i, j, 10 - k));
                assert!((a[vx] + b[vx]).abs() <= 1e-12 * vmax && (a[vy] - b[vy]).abs() <= 1e-12 * vmax, "x mirror at {i} {j} {k}");
                assert!((a[vz] + c[vz]).abs() <= 1e-12 * vmax && (a[vy] - c[vy]).abs() <= 1e-12 * vmax, "z mirror at {i} {j} {k}");
                // The diagonal mirror x <-> z of the square cross-section.
                let e = at(k, j, i);
                assert!((a[vx] - e[vz]).abs() <= 1e-12 * vmax, "diagonal mirror at {i} {j} {k}");
            }
        }
    }
    // The 2D plane wave (`plane_wave_2d.toml`: the same lattice along y, the same load) is the
    // same uniaxial-strain problem: the block's probes equal its probes to round-off.
    let (d2d, _) = run(&case("plane_wave_2d.toml"), "pulse-2d", &[]);
    let (n2, r2) = csv(&d2d.join("history.csv"));
    for name in ["syy_bottom", "vy_mid", "bottom_traction"] {
        let (a, b) = (col(&n2, name), col(&names, name));
        let scale = r2.iter().map(|r| r[a].abs()).fold(0.0, f64::max);
        let diff = r2.iter().zip(rows.iter()).map(|(x, y)| (x[a] - y[b]).abs()).fold(0.0, f64::max);
        println!("block3d_pulse against plane_wave_2d: {name} differs by {:.3e} of its peak", diff / scale);
        assert!(diff <= 1e-12 * scale, "{name}: {diff}");
    }
    let _ = std::fs::remove_dir_all(&d2d);
    // The scheme as printed (no limiter), too (its supports grow on the symmetry faces, so the
    // vertical edges see a slightly x- and z-dependent field: lateral speed 0.25 % measured).
    let (d2, _) = run(&case("block3d_pulse.toml"), "pulse-none", &["scheme.limiter=none"]);
    let (names, rows) = csv(&d2.join("history.csv"));
    let k = col(&names, "syy_bottom");
    let m = compare(&rows.iter().map(|r| (r[0], r[k])).collect::<Vec<_>>(), 10e-3, |t| bar.stress(1.0, t)).unwrap();
    println!("block3d_pulse (scheme.limiter = none): L1 of syy_bottom {:.4}, overshoot {:.4}", m.l1, m.overshoot);
    assert!(m.l1 < 0.40, "L1 {}", m.l1);
    let _ = std::fs::remove_dir_all(&d);
    let _ = std::fs::remove_dir_all(&d2);
}

/// A closed box: every face fixed, the top pushed down by a smooth velocity pulse
/// `sin^2(pi t / 4 ms)` (a table of 16 points) and fixed from 4 ms on; or (`free`) every face
/// free, the top pressed by a traction pulse of the same shape (1e5 Pa) and free from 4 ms on.
fn closed_box(n: usize, free: bool) -> String {
    let period = 4e-3;
    let ts: Vec<f64> = (0..15).map(|k| period * k as f64 / 14.0).collect();
    let vs: Vec<f64> = ts.iter().map(|t| (std::f64::consts::PI * t / period).sin().powi(2)).collect();
    let list = |v: &[f64]| v.iter().map(|x| format!("{x:e}")).collect::<Vec<_>>().join(", ");
    let mut faces = String::new();
    let (kind, top, amplitude) = if free { ("free", "traction", -1e5) } else { ("fixed", "velocity", -1.0) };
    for f in ["x-", "x+", "y-", "z-", "z+"] {
        faces += &format!("[[boundary]]\nface = \"{f}\"\ntype = \"{kind}\"\n");
    }
    format!(
        r#"
[case]
kind = "block3d"
[geometry]
width = 0.4
height = 0.4
depth = 0.4
nx = {n}
ny = {n}
nz = {n}
[material]
density = 2000.0
young = 8.0e7
poisson = 0.25
model = "elastic"
{faces}
[[boundary]]
face = "y+"
type = "{top}"
normal = {amplitude:e}
time = {{ shape = "table", t = [{t}, {tend:e}], value = [{v}, 0.0] }}
[time]
dt = {dt:e}
end = 20.0e-3
[[probe]]
name = "vy_top"
"#,
        t = list(&ts),
        tend = 1.01 * period,
        v = list(&vs),
        dt = 4e-4 / (n - 1) as f64,
    )
}

/// The largest relative change of kinetic + elastic energy after the load, and the work.
fn drift_after_load(tag: &str, n: usize, limiter: &str, free: bool) -> f64 {
    let f = case_text(tag, &closed_box(n, free));
    let (d, s) = run(&f, tag, &[&format!("scheme.limiter={limiter}")]);
    assert_eq!(s["complete"], true);
    let (names, rows) = csv(&d.join("energy.csv"));
    let (t, ke, el, w) = (col(&names, "t"), col(&names, "kinetic"), col(&names, "elastic"), col(&names, "work"));
    let after: Vec<&Vec<f64>> = rows.iter().filter(|r| r[t] > 4.04e-3 + 1e-9).collect();
    assert!(after.len() > 100);
    let (e0, w0) = (after[0][ke] + after[0][el], after[0][w]);
    let mut drift = 0.0_f64;
    for r in &after {
        // No work crosses a fixed or free face: the work column stays where the pulse left it.
        assert_eq!(r[w], w0, "{tag}: work after the load at t = {}", r[t]);
        drift = drift.max(((r[ke] + r[el]) - e0).abs() / e0);
    }
    println!(
        "block3d energy ({n}^3, {}, limiter {limiter}): after the load kinetic + elastic stays within {drift:.3e} of {e0:.4e} J for 16 ms; energy_balance_error {}",
        if free { "free faces" } else { "fixed faces" },
        s["energy_balance_error"],
    );
    let _ = std::fs::remove_dir_all(&d);
    drift
}

/// (c) Energy: once the pulse is over every face of the box is fixed (or every face free), so no
/// work crosses the boundary and kinetic + stored elastic energy is constant (conservation of
/// energy; a free body also keeps the momentum the pulse gave it, whose kinetic energy is part
/// of the sum). The scheme is dissipative at the lattice scale (the two-step Taylor scheme damps
/// short waves), so the lattice keeps it to a tolerance that falls with refinement (measured with
/// the scheme as printed, over 16 ms: fixed 1.8 % on 11^3, 0.7 % on 21^3; free 13.9 % on 11^3,
/// 1.9 % on 21^3, where the free edges and corners carry the short waves).
///
/// With a limiter the result depends on it: MC (and minmod, van Leer) dissipate too; superbee,
/// which `monotone` applies to the longitudinal waves, is compressive and *gains* energy in a
/// free body (`monotone` on 21^3: +2.4 % in 16 ms; on the 2D square +17 % in 76 ms, superbee
/// alone +20 %): it squares smooth waves up
/// to their extrema (docs/shock-capturing.md, "Energy"). The limited rows here check MC.
#[test]
fn energy_is_conserved_after_the_load() {
    let coarse = drift_after_load("e11", 11, "none", false);
    let fine = drift_after_load("e21", 21, "none", false);
    assert!(coarse < 3e-2 && fine < 1.5e-2, "{coarse} {fine}");
    assert!(fine < 0.6 * coarse, "the drift does not fall with refinement: {coarse} -> {fine}");
    let limited = drift_after_load("e11m", 11, "monotone", false);
    assert!(limited < 2e-2, "{limited}");
    let coarse = drift_after_load("f11", 11, "none", true);
    let fine = drift_after_load("f21", 21, "none", true);
    assert!(fine < 3e-2, "free faces: {fine}");
    assert!(fine < 0.25 * coarse, "free faces: the drift does not fall with refinement: {coarse} -> {fine}");
    let limited = drift_after_load("f21mc", 21, "mc", true);
    assert!(limited < 3e-2, "free faces, MC: {limited}");
}

/// Bad 3D input: each a clear error at the key, exit 2.
#[test]
fn bad_3d_input_is_refused() {
    let base = std::fs::read_to_string(case("block3d_pulse.toml")).unwrap();
    let cases: &[(&str, &str, &[&str])] = &[
        ("shear = [0.0, 0.0]", "shear = 0.0", &["boundary.shear", "[t1, t2]"]),
        ("shear = [0.0, 0.0]", "shear = [0.0, 0.0]\nrange = [0.0, 0.1]", &["boundary.range", "[[lo, hi], [lo, hi]]"]),
        ("shear = [0.0, 0.0]", "shear = [0.0, 0.0]\nrange = [[0.0, 0.1], [0.0, 0.3]]", &["boundary.range", "outside"]),
        ("nz = 11 ", "nz = 2 ", &["geometry.nz", "between 3"]),
        ("method = \"tsph\"", "method = \"tg\"", &["case.method", "tsph"]),
        ("plane_z = 0.125", "plane_z = 0.5", &["output.plane_z", "depth"]),
        ("plane_field = \"syy\"", "plane_field = \"p\"", &["output.plane_field", "valid"]),
        ("z = 0.125\n[[probe]]\nname = \"vy_mid\"", "[[probe]]\nname = \"vy_mid\"", &["probe", "z", "required"]),
    ];
    for (k, (from, to, want)) in cases.iter().enumerate() {
        assert!(base.contains(from), "{from}");
        let text = base.replacen(from, to, 1);
        let f = case_text(&format!("bad{k}"), &text);
        let o = bin().arg("check").arg(&f).output().unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{to}: {err}");
        for w in *want {
            assert!(err.contains(w), "{to}: `{w}` not in {err}");
        }
    }
    // Two velocity entries meeting at an edge with different values: an error naming both.
    let text = base.replacen(
        "[[boundary]]\nface = \"x-\"\ntype = \"symmetry\"",
        "[[boundary]]\nface = \"x-\"\ntype = \"velocity\"\nnormal = 0.0\nshear = [0.5, 0.0]",
        1,
    );
    let f = case_text("edge", &text);
    let o = bin().arg("check").arg(&f).output().unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("both prescribe v") && err.contains("entry 1") && err.contains("x-") && err.contains("y+"), "{err}");
    // Two velocity entries that prescribe the same values in different forms (vx = 0 as a pulse
    // of 0 on x-, as a constant on y-, which is `fixed` written as a velocity) do not conflict
    // where they meet (the x- / y- edge).
    let text = base
        .replacen("[[boundary]]\nface = \"x-\"\ntype = \"symmetry\"", "[[boundary]]\nface = \"x-\"\ntype = \"velocity\"\nnormal = 0.0\ntime = { shape = \"pulse\", duration = 1e-3 }", 1)
        .replacen("[[boundary]]\nface = \"y-\"\ntype = \"fixed\"", "[[boundary]]\nface = \"y-\"\ntype = \"velocity\"\nnormal = 0.0\nshear = [0.0, 0.0]", 1);
    assert!(text.contains("duration = 1e-3") && text.contains("face = \"y-\"\ntype = \"velocity\""));
    let f = case_text("same-values", &text);
    let o = bin().arg("check").arg(&f).output().unwrap();
    assert!(o.status.success(), "zero in two forms is no conflict: {}", String::from_utf8_lossy(&o.stderr));
}

/// A 3D run killed after a checkpoint (`kill -9` simulated by the test hook) and resumed gives
/// the uninterrupted run's outputs byte for byte (runs are deterministic; the checkpoint holds
/// the whole 3D state: six stresses, three velocities, three displacements per particle).
#[test]
fn a_killed_3d_run_resumes_to_the_same_bytes() {
    let (full, s_full) = run(&case("block3d_pulse.toml"), "ck-full", &[]);
    let out = tmp("ck-killed");
    let o = bin()
        .arg("run")
        .arg(case("block3d_pulse.toml"))
        .args(["--out", out.to_str().unwrap(), "--quiet", "--checkpoint-every", "50"])
        .env("TSPH_TEST_ABORT_AFTER_STEP", "130")
        .output()
        .unwrap();
    assert!(!o.status.success(), "the hook aborts the run");
    let o = bin().arg("resume").arg(&out).arg("--quiet").output().unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let s = summary(&out);
    assert_eq!(s["complete"], true);
    assert_eq!(s["checksum"], s_full["checksum"]);
    for f in ["history.csv", "fields.csv", "energy.csv", "plane.svg", "vtu/block3d_pulse_000250.vtu"] {
        assert_eq!(std::fs::read(out.join(f)).unwrap(), std::fs::read(full.join(f)).unwrap(), "{f}");
    }
    let _ = std::fs::remove_dir_all(&out);
    let _ = std::fs::remove_dir_all(&full);
}

/// A 3D run that fails numerically keeps its last good state, as a 2D run does: the snapshot of
/// that step is computed again (runs are deterministic) and listed in the PVD. The failure: the
/// specimen slab with a residual yield stress of 0 (its softening drives the yield stress to 0,
/// which the core refuses: "yield stress softened to zero"). Expected bytes: the snapshot an
/// identical run writes at that step in the ordinary way (its snapshot interval divides it).
#[test]
fn a_failed_3d_run_writes_the_last_good_state() {
    let f = case_text("fail3d", &slab(21, 41, 10e-3));
    let go = |tag: &str, interval: &str| {
        let out = tmp(tag);
        let o = run_command(&f, &out, &["material.residual_yield=0", interval]).output().unwrap();
        (out, o)
    };
    let (a, o) = go("fail3d-a", "output.interval=1.2e-3");
    assert_eq!(o.status.code(), Some(1), "{}", String::from_utf8_lossy(&o.stderr));
    let msg = String::from_utf8_lossy(&o.stderr).to_string();
    let steps: u64 = msg.split("the last good step is ").nth(1).and_then(|t| t.split(|c: char| !c.is_ascii_digit()).next()).and_then(|n| n.parse().ok()).unwrap_or_else(|| panic!("no last good step in {msg}"));
    assert!(msg.contains("at (x, y, z) = ("), "the message names the particle: {msg}");
    let name = format!("vtu/fail3d_{steps:06}.vtu");
    let pvd = std::fs::read_to_string(a.join("fail3d.pvd")).unwrap();
    assert!(pvd.contains(&name), "{name} not in the PVD: {pvd}");
    // A snapshot interval of `steps` steps (dt = 4e-5 s) writes that step in the ordinary way.
    let (b, o) = go("fail3d-b", &format!("output.interval={:e}", steps as f64 * 4e-5));
    assert_eq!(o.status.code(), Some(1));
    // The reference wrote that step in the ordinary way, not by a replay of its own.
    assert!(!String::from_utf8_lossy(&o.stderr).contains("replaying"), "the reference replayed: {}", String::from_utf8_lossy(&o.stderr));
    assert!(std::fs::read(a.join(&name)).unwrap() == std::fs::read(b.join(&name)).unwrap(), "the last good state differs from the ordinary snapshot");
    assert_eq!(summary(&a)["complete"], false);
    let _ = std::fs::remove_dir_all(&a);
    let _ = std::fs::remove_dir_all(&b);
}

/// The 3D block in `f32` (`case.precision = "f32"`): the same scheme in single precision, so its
/// bottom stress is the `f64` run's up to rounding (`f32`'s unit roundoff 6e-8 per step, over the
/// run's 250 steps: bound 2e-5 of the peak), and its error against the exact P-wave bar (the
/// d'Alembert solution, as in test (b)) is the `f64` run's to 1e-4. (Before the pulse's jump
/// tolerance was made relative to `f32`'s precision, the limited scheme ended the 2 ms pulse half
/// a step late in `f32`: 6.6 % of the peak.)
#[test]
fn the_3d_block_in_f32_is_the_f64_run_to_rounding() {
    let (d64, _) = run(&case("block3d_pulse.toml"), "p64", &[]);
    let (d32, s32) = run(&case("block3d_pulse.toml"), "p32", &["case.precision=f32"]);
    assert_eq!(s32["complete"], true);
    assert_eq!(s32["precision"], "f32");
    let bottom = |d: &Path| {
        let (names, rows) = csv(&d.join("history.csv"));
        series(&names, &rows, "syy_bottom")
    };
    let (a, b) = (bottom(&d64), bottom(&d32));
    assert_eq!(a.len(), b.len());
    let peak = a.iter().map(|p| p.1.abs()).fold(0.0, f64::max);
    let worst = a.iter().zip(&b).map(|(x, y)| (x.1 - y.1).abs()).fold(0.0, f64::max) / peak;
    let bar = ElasticBar { length: 1.0, density: 2000.0, young: p_modulus(8e7, 0.3), v0: 1.0, duration: 2e-3 };
    let (m64, m32) = (compare(&a, 10e-3, |t| bar.stress(1.0, t)).unwrap(), compare(&b, 10e-3, |t| bar.stress(1.0, t)).unwrap());
    println!("block3d_pulse in f32: largest difference from f64 {worst:.3e} of the peak; L1 against the P-wave bar {:.5} (f64 {:.5})", m32.l1, m64.l1);
    assert!(worst < 2e-5, "{worst}");
    assert!((m32.l1 - m64.l1).abs() < 1e-4, "{} {}", m32.l1, m64.l1);
    let _ = std::fs::remove_dir_all(&d64);
    let _ = std::fs::remove_dir_all(&d32);
}
