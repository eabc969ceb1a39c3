//! Bodies of several materials (`[[material]]`): a step crossing a welded interface in a bar
//! against the exact transmission and reflection of an elastic wave at normal incidence,
//! `sigma_T / sigma_I = 2 Z2 / (Z1 + Z2)`, `sigma_R / sigma_I = (Z2 - Z1) / (Z1 + Z2)`, with
//! `Z = rho c`, `c = sqrt(E / rho)` (velocity and traction continuous: e.g. Graff, *Wave Motion
//! in Elastic Solids*, section 1.1.6; Kolsky, *Stress Waves in Solids*, chapter 1), and the
//! refusals of bad input.

use crate::common;

use common::{case, case_text, col, csv, fresh, run, tsph};

/// `(rho, E)`.
type Mat = (f64, f64);

fn impedance(m: Mat) -> f64 {
    m.0 * (m.1 / m.0).sqrt()
}

fn speed(m: Mat) -> f64 {
    (m.1 / m.0).sqrt()
}

/// A bar of `n` particles on [0, 1] m, `m1` on x <= 0.5, `m2` beyond, pushed at x = 0 with
/// 1 m/s from t = 0, absorbing at x = 1, at Courant number `courant` of the faster material, to
/// the time both fronts have gone 0.8 of their way from the interface to the bar's ends.
fn bar(m1: Mat, m2: Mat, n: usize, courant: f64, limiter: &str) -> (String, f64) {
    let dx = 1.0 / (n - 1) as f64;
    let dt = courant * dx / speed(m1).max(speed(m2));
    let end = 0.5 / speed(m1) + 0.8 * (0.5 / speed(m1)).min(0.5 / speed(m2));
    let text = format!(
        r#"[case]
kind = "bar1d"
method = "tsph"
[geometry]
length = 1.0
particles = {n}
[[material]]
name = "one"
model = "elastic"
density = {:?}
young = {:?}
x = [0.0, 0.5]
[[material]]
name = "two"
model = "elastic"
density = {:?}
young = {:?}
x = [0.5, 1.0]
priority = 1
[[boundary]]
face = "x-"
type = "velocity"
normal = -1.0
time = {{ shape = "constant" }}
[[boundary]]
face = "x+"
type = "absorbing"
[time]
dt = {dt:?}
end = {end:?}
[scheme]
limiter = "{limiter}"
"#,
        m1.0, m1.1, m2.0, m2.1
    );
    (text, end)
}

/// Runs a bar case; returns the transmitted and reflected plateaus over the incident stress
/// `-Z1 v0` (means over the middle 60 % of each plateau at the end), the largest
/// `|sigma - sigma_plateau|` over the incident stress in each plateau, and the end time.
fn plateaus(file: &std::path::Path, tag: &str, m1: Mat, m2: Mat) -> ([f64; 2], [f64; 2]) {
    let out = fresh(tag);
    let s = run(file, &out, &[]);
    assert_eq!(s["complete"], true);
    let (names, rows) = csv(&out.join("fields.csv"));
    let _ = std::fs::remove_dir_all(&out);
    let (kx, ks, ku) = (col(&names, "X"), col(&names, "sigma"), col(&names, "u"));
    // The displacement at x = 0 is v0 t: the time reached.
    let t = rows[0][ku];
    let (c1, c2) = (speed(m1), speed(m2));
    let incident = -impedance(m1);
    let (back, ahead) = (c1 * (t - 0.5 / c1), c2 * (t - 0.5 / c1));
    let window = |lo: f64, hi: f64| -> Vec<f64> { rows.iter().filter(|r| r[kx] >= lo && r[kx] <= hi).map(|r| r[ks] / incident).collect() };
    let tr = window(0.5 + 0.2 * ahead, 0.5 + 0.8 * ahead);
    let re = window(0.5 - 0.8 * back, 0.5 - 0.2 * back);
    let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
    let spread = |v: &[f64], m: f64| v.iter().map(|x| (x - m).abs()).fold(0.0, f64::max);
    let (mt, mr) = (mean(&tr), mean(&re));
    ([mt, mr - 1.0], [spread(&tr, mt), spread(&re, mr)])
}

/// The exact ratios `(2 Z2 / (Z1 + Z2), (Z2 - Z1) / (Z1 + Z2))`.
fn exact(m1: Mat, m2: Mat) -> (f64, f64) {
    let (z1, z2) = (impedance(m1), impedance(m2));
    (2.0 * z2 / (z1 + z2), (z2 - z1) / (z1 + z2))
}

/// The shipped `two_material_bar.toml` (steel -> aluminium at C = 0.99, monotone): both plateaus
/// within 0.5 % of the exact 0.5152 / -0.4848 (measured: 1e-6).
#[test]
fn steel_to_aluminium_as_shipped() {
    let (steel, alu) = ((7850.0, 200e9), (2700.0, 70e9));
    let (te, re) = exact(steel, alu);
    assert!((te - 0.5152).abs() < 1e-4 && (re + 0.4848).abs() < 1e-4, "{te} {re}");
    let ([t, r], _) = plateaus(&case("two_material_bar.toml"), "steel-al", steel, alu);
    println!("steel -> aluminium: transmitted {t:.6} (exact {te:.6}), reflected {r:.6} (exact {re:.6})");
    assert!((t - te).abs() < 0.005 * te, "transmitted {t} against {te}");
    assert!((r - re).abs() < 0.005 * re.abs(), "reflected {r} against {re}");
}

/// `Z2 = 4 Z1` at equal wave speeds, at C = 0.99 with the default limiter: 1.6 and 0.6 within
/// 0.5 %. Without the interface material of a cut cell this case blows up above C = 0.95.
#[test]
fn four_times_the_impedance_at_courant_099() {
    let (m1, m2) = ((2000.0, 8e7), (8000.0, 3.2e8));
    let (te, re) = exact(m1, m2);
    assert!((te - 1.6).abs() < 1e-12 && (re - 0.6).abs() < 1e-12);
    let (text, _) = bar(m1, m2, 201, 0.99, "monotone");
    let ([t, r], [st, sr]) = plateaus(&case_text("z4", &text), "z4", m1, m2);
    println!("Z2 = 4 Z1: transmitted {t:.6} (spread {st:.2e}), reflected {r:.6} (spread {sr:.2e})");
    assert!((t - te).abs() < 0.005 * te, "transmitted {t} against {te}");
    assert!((r - re).abs() < 0.005 * re, "reflected {r} against {re}");
    // The limited scheme makes no new extrema: flat plateaus (measured spread 1e-9).
    assert!(st < 0.005 && sr < 0.005, "{st} {sr}");
}

/// Equal impedances, the wave speed doubled, C = 0.5 of the faster material: all transmitted
/// (1) and nothing reflected (0): the stress behind the interface stays the incident one to
/// 0.5 % of it everywhere on the reflected side.
#[test]
fn equal_impedance_reflects_nothing() {
    let (m1, m2) = ((2000.0, 8e7), (1000.0, 1.6e8));
    assert!((impedance(m1) - impedance(m2)).abs() < 1e-9 * impedance(m1));
    let (text, _) = bar(m1, m2, 201, 0.5, "monotone");
    let ([t, r], [_, sr]) = plateaus(&case_text("zeq", &text), "zeq", m1, m2);
    println!("Z2 = Z1, c2 = 2 c1: transmitted {t:.6}, reflected {r:.2e}, largest reflection {sr:.2e}");
    assert!((t - 1.0).abs() < 0.005, "transmitted {t}");
    assert!(r.abs() < 0.005 && sr < 0.005, "reflected {r}, largest {sr}");
}

/// `tsph check` lists the materials with their particle counts and time step bounds.
#[test]
fn check_lists_the_materials() {
    let o = tsph(&["check", case("two_material_bar.toml").to_str().unwrap()]);
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    // 401 particles: 200 steel (x < 0.5), 200 aluminium (x > 0.5), the one at the interface of
    // both; 400 cells, 200 on each side.
    assert!(text.contains("steel: 200 real + 200 virtual"), "{text}");
    assert!(text.contains("aluminium: 200 real + 200 virtual"), "{text}");
    assert!(text.contains("aluminium|steel: 1 real + 0 virtual"), "{text}");
    // sqrt(70e9 / 2700) = 5091.75 m/s: dt <= 2.5e-3 / 5091.75 = 4.909903e-7 s.
    assert!(text.contains("dt <= 4.909903e-7 s"), "{text}");
}

/// Bad `[[material]]` input is refused, naming the key.
#[test]
fn bad_materials_are_refused() {
    let (good, _) = bar((2000.0, 8e7), (8000.0, 3.2e8), 21, 0.5, "none");
    let refusal = |tag: &str, text: &str| -> String {
        let f = case_text(tag, text);
        let o = tsph(&["check", f.to_str().unwrap()]);
        assert!(!o.status.success(), "{tag}: accepted");
        String::from_utf8_lossy(&o.stderr).into_owned()
    };
    let e = refusal("overlap", &good.replace("priority = 1\n", ""));
    assert!(e.contains("`material.priority` (entry 2 of [[material]])") && e.contains("overlaps `one`"), "{e}");
    let e = refusal("gap", &good.replace("x = [0.5, 1.0]", "x = [0.6, 1.0]"));
    assert!(e.contains("`material.region`") && e.contains("every particle needs a material"), "{e}");
    let e = refusal("name", &good.replace("name = \"two\"", "name = \"one\""));
    assert!(e.contains("`material.name` (entry 2 of [[material]])") && e.contains("already the name of entry 1"), "{e}");
    let e = refusal("unused", &good.replace("x = [0.5, 1.0]\npriority = 1", "x = [0.5, 1.0]\npriority = 1\n[[material]]\nname = \"three\"\nmodel = \"elastic\"\ndensity = 1.0\nyoung = 1.0\nx = [2.0, 3.0]"));
    assert!(e.contains("`material.x` (entry 3 of [[material]])") && e.contains("no particle"), "{e}");
    let e = refusal("region1d", &good.replace("x = [0.5, 1.0]", "region = \"r\""));
    assert!(e.contains("`material.region` (entry 2 of [[material]])") && e.contains("x = [a, b]"), "{e}");
    let e = refusal("single", "[case]\nkind = \"bar1d\"\nmethod = \"tsph\"\n[geometry]\nlength = 1.0\nparticles = 11\n[material]\nmodel = \"elastic\"\ndensity = 1.0\nyoung = 1.0\nx = [0.0, 1.0]\n[loading]\nvelocity = 1.0\nduration = 1.0\n[time]\ndt = 0.01\nend = 0.1\n");
    assert!(e.contains("`material.x`") && e.contains("`[[material]]` entries"), "{e}");
}
