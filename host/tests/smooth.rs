//! The default scheme of TSPH case files (`limiter = "default"`, which is `smooth`; issue 25): no
//! energy gained by a freely ringing body after a smooth load (conservation of energy: no face
//! does work after the load, so kinetic + elastic must not grow), smooth peaks kept (the exact
//! travelling wave of a Ricker load), fronts without overshoot and exact at Courant number 1
//! (d'Alembert's solution of the paper's bar). Bounds: the issue's acceptance figures (all of
//! those tested here are met; the measured values are in docs/shock-capturing.md, "What holds
//! now").

use crate::common;

use common::{case, case_text, col, csv, series, tmp};

/// The smooth load of docs/shock-capturing.md ("Known limits"): `1e5 sin^2(pi t / 4 ms)` Pa as a
/// 15-point table, then 0 from 4.04 ms.
fn sin2() -> String {
    let p = 4e-3;
    let ts: Vec<String> = (0..15).map(|k| format!("{:e}", p * k as f64 / 14.0)).collect();
    let vs: Vec<String> = (0..15).map(|k| format!("{:e}", (std::f64::consts::PI * k as f64 / 14.0).sin().powi(2))).collect();
    format!(r#"{{ shape = "table", t = [{}, {:e}], value = [{}, 0.0] }}"#, ts.join(", "), 1.01 * p, vs.join(", "))
}

/// Relative change of kinetic + elastic energy from the end of the load to `time.end`, and the
/// largest change on the way.
fn change(tag: &str, text: &str, set: &[&str]) -> (f64, f64) {
    let f = case_text(tag, text);
    let out = tmp(tag);
    let s = common::run(&f, &out, set);
    assert_eq!(s["complete"], true);
    let (names, rows) = csv(&out.join("energy.csv"));
    let (t, ke, el) = (col(&names, "t"), col(&names, "kinetic"), col(&names, "elastic"));
    let after: Vec<&Vec<f64>> = rows.iter().filter(|r| r[t] > 4.04e-3 + 1e-9).collect();
    let e0 = after[0][ke] + after[0][el];
    let top = after.iter().map(|r| (r[ke] + r[el] - e0) / e0).fold(f64::NEG_INFINITY, f64::max);
    let e1 = after.last().unwrap()[ke] + after.last().unwrap()[el];
    let _ = std::fs::remove_dir_all(&out);
    ((e1 - e0) / e0, top)
}

/// The 2D square 21 x 21 (0.4 m, E 8e7, nu 0.25, rho 2000), free faces, the load on `y+`, to 38,
/// 76 and 152 ms after the load. Measured: -1.21 / -2.48 / -2.82 %, never above the value at the
/// end of the load (`monotone` +7.6 / +17.1 / +48.5 %, `none` -1.55 / -3.09 / -5.76 %). Bounds: the
/// issue's -3 % to +0.1 %, at every end time.
#[test]
fn free_square_gains_no_energy() {
    let mut text = String::from("[case]\nkind = \"specimen2d\"\n[geometry]\nwidth = 0.4\nheight = 0.4\nnx = 21\nny = 21\n");
    text += "[material]\ndensity = 2000.0\nyoung = 8.0e7\npoisson = 0.25\nmodel = \"elastic\"\n";
    for f in ["x-", "x+", "y-"] {
        text += &format!("[[boundary]]\nface = \"{f}\"\ntype = \"free\"\n");
    }
    text += &format!("[[boundary]]\nface = \"y+\"\ntype = \"traction\"\nnormal = -1e5\ntime = {}\n", sin2());
    text += "[time]\ndt = 2e-5\nend = 0.08\n[output]\ninterval = 1.0\n";
    for end in ["0.042", "0.08", "0.156"] {
        let (d, top) = change("default_sq", &text, &["scheme.limiter=default", &format!("time.end={end}")]);
        println!("2D square, to {end} s: default {:+.3} % (largest {:+.3} %)", 100.0 * d, 100.0 * top);
        assert!(top <= 0.001, "default, to {end} s: gains {top}");
        assert!(d >= -0.03, "default, to {end} s: {d}");
    }
    // The compressive scheme this one replaces gains energy here: the test can tell them apart.
    let (monotone, _) = change("monotone_sq", &text, &["scheme.limiter=monotone"]);
    assert!(monotone > 0.05, "monotone: {monotone}");
}

/// The 3D cube 21^3 (0.4 m, the same material and load on `y+`, every other face free) to 38, 76
/// and 152 ms after the load: within the issue's -3 % to +0.1 % at 76 ms and never above the end
/// of the load's value. Measured: -2.14 / -1.10 / -2.45 %, largest +0.00 % (`monotone` +19.6 % at
/// 76 ms). About two minutes in a release build: `--ignored`.
#[test]
#[ignore]
fn free_cube_gains_no_energy() {
    let mut text = String::from("[case]\nkind = \"block3d\"\n[geometry]\nwidth = 0.4\nheight = 0.4\ndepth = 0.4\nnx = 21\nny = 21\nnz = 21\n");
    text += "[material]\ndensity = 2000.0\nyoung = 8.0e7\npoisson = 0.25\nmodel = \"elastic\"\n";
    for f in ["x-", "x+", "y-", "z-", "z+"] {
        text += &format!("[[boundary]]\nface = \"{f}\"\ntype = \"free\"\n");
    }
    text += &format!("[[boundary]]\nface = \"y+\"\ntype = \"traction\"\nnormal = -1e5\ntime = {}\n", sin2());
    text += "[time]\ndt = 2e-5\nend = 0.08\n[output]\ninterval = 1.0\n";
    let (d, top) = change("default_cube", &text, &["scheme.limiter=default"]);
    println!("3D cube to 80 ms: default {:+.3} % (largest {:+.3} %)", 100.0 * d, 100.0 * top);
    assert!(top <= 0.001, "gains {top}");
    assert!((-0.03..=0.001).contains(&d), "{d}");
}

/// The 1D bar (1 m, 100 particles), the load on `x-`, `x+` free, to 0.1 s, at Courant numbers 0.5
/// and 0.99. Measured: -0.07 % and -0.00 %, never above the end of the load's value (`monotone`
/// +0.97 % and +0.09 %). Bounds: the issue's -3 % to +0.1 %.
#[test]
fn free_bar_gains_no_energy() {
    let text = format!(
        "[case]\nkind = \"bar1d\"\n[geometry]\nlength = 1.0\nparticles = 100\n[material]\ndensity = 2000.0\nyoung = 8.0e7\nmodel = \"elastic\"\n[[boundary]]\nface = \"x-\"\ntype = \"traction\"\nnormal = -1e5\ntime = {}\n[[boundary]]\nface = \"x+\"\ntype = \"free\"\n[time]\ndt = 1e-5\nend = 0.1\n",
        sin2()
    );
    for courant in [0.5, 0.99] {
        let dt = format!("time.dt={:e}", courant / 99.0 / 200.0);
        let (d, top) = change(&format!("default_bar_{courant}"), &text, &["scheme.limiter=default", &dt]);
        println!("1D bar at C = {courant}: default {:+.3} % (largest {:+.3} %)", 100.0 * d, 100.0 * top);
        assert!((-0.03..=0.001).contains(&d) && top <= 0.001, "C = {courant}: {d} {top}");
    }
}

/// A Ricker traction (200 Hz, delay 7.5 ms) along a 4 m bar with an absorbing end, C = 0.5: the
/// stress at x = 2 m is the load delayed by 2 m / c (d'Alembert). At 40 and 80 particles per
/// wavelength (c / f = 1 m): L1 order >= 1.8 and the peak within 1 % at 40 (the issue's bounds;
/// measured: L1 0.0284 / 0.0059, order 2.25, peaks -0.92 % / +0.53 %; `monotone` -4.2 % / -1.0 %,
/// order 0.77; `none` -0.44 % / +0.05 %, order 2.02). From 20 to 40 per wavelength the order is
/// 1.18 (the issue's 1.8 is missed there: L1 0.064 at 20, peak -1.3 %).
#[test]
fn ricker_peak_is_kept() {
    let (f0, c, delay) = (200.0, 200.0, 1.5 / 200.0);
    let mut l1 = Vec::new();
    for ppw in [40usize, 80] {
        let dx = c / f0 / ppw as f64;
        let n = (4.0 / dx).round() as usize + 1;
        let text = format!(
            "[case]\nkind = \"bar1d\"\n[geometry]\nlength = 4.0\nparticles = {n}\n[material]\ndensity = 2000.0\nyoung = 8.0e7\nmodel = \"elastic\"\n[[boundary]]\nface = \"x-\"\ntype = \"traction\"\nnormal = -1e5\ntime = {{ shape = \"ricker\", frequency = {f0:?}, delay = {delay:e} }}\n[[boundary]]\nface = \"x+\"\ntype = \"absorbing\"\n[time]\ndt = {:e}\nend = {:e}\n[[probe]]\nname = \"s_mid\"\nfield = \"sigma\"\nx = 2.0\n",
            0.5 * dx / c,
            delay + 2.0 / c + 1.5 / f0
        );
        let tag = format!("smooth_ricker_{ppw}");
        let (_, names, rows) = common::run_history(&case_text(&tag, &text), &tag, &["scheme.limiter=default"]);
        let h = series(&names, &rows, "s_mid");
        let exact = |t: f64| {
            let a = (std::f64::consts::PI * f0 * (t - 2.0 / c - delay)).powi(2);
            -1e5 * (1.0 - 2.0 * a) * (-a).exp()
        };
        let (num, den) = h.iter().fold((0.0, 0.0), |(n, d), &(t, y)| (n + (y - exact(t)).abs(), d + exact(t).abs()));
        let peak = h.iter().map(|p| p.1).fold(f64::INFINITY, f64::min) / -1e5 - 1.0;
        println!("Ricker, {ppw} per wavelength: L1 {} peak {:+.3} %", num / den, 100.0 * peak);
        if ppw == 40 {
            assert!(peak.abs() < 0.01, "peak {peak}");
        }
        l1.push(num / den);
    }
    let order = (l1[0] / l1[1]).log2();
    assert!(order >= 1.8, "order {order} ({l1:?})");
}

/// The paper's bar (`bar_elastic.toml`, exact: d'Alembert with reflections): no overshoot above
/// 0.5 % at C = 0.15 ... 1.0, L1 <= 0.03 everywhere, <= 0.01 at 0.99 and exact at C = 1 (the
/// issue's bounds; measured: 0 % everywhere; L1 0.023 / 0.020 / 0.016 / 0.026 / 0.0081 / 0.0025 /
/// 0 at C = 0.15 / 0.3 / 0.5 / 0.7 / 0.9 / 0.99 / 1; `monotone` 0.034 / 0.031 / 0.027 / 0.035 /
/// 0.017 / 0.0060 / 0).
#[test]
fn bar_fronts_stay_monotone() {
    for courant in [0.15, 0.3, 0.5, 0.7, 0.9, 0.99, 1.0] {
        let dt = format!("time.dt={:?}", courant / 19800.0);
        let out = tmp(&format!("default_front_{courant}"));
        let s = common::run(&case("bar_elastic.toml"), &out, &["scheme.limiter=default", &dt]);
        let m = &s["metrics"]["sigma_L"];
        let (l1, over, under) = (m["l1"].as_f64().unwrap(), m["overshoot"].as_f64().unwrap(), m["undershoot"].as_f64().unwrap());
        println!("bar at C = {courant}: L1 {l1} overshoot {over} undershoot {under}");
        assert!(over <= 0.005 && under <= 0.005, "C = {courant}: {over} {under}");
        assert!(l1 <= 0.03, "C = {courant}: L1 {l1}");
        if courant == 0.99 {
            assert!(l1 <= 0.01, "C = 0.99: L1 {l1}");
        }
        if courant == 1.0 {
            assert!(l1 < 1e-12, "C = 1: {l1}");
        }
        let _ = std::fs::remove_dir_all(&out);
    }
}
