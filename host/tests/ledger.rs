//! The energy ledger (`energy.csv`, `summary.json`'s `energy_balance_error`) on loads whose
//! energy is known exactly, and the flag of a ledger that does not close.
//!
//! A traction `sigma(t)` on the end of a long elastic bar sends the wave `v = -sigma / (rho c)`
//! into it (d'Alembert), so the load does the work `int sigma^2 / (rho c) dt` per unit
//! cross-section, all of it kinetic + elastic energy in the bar while the wave travels. And a
//! traction patch on a half-plane, whose work is known from Lamb's surface compliance.

use crate::common;

use common::{case_text, csv, tmp};

/// A 2 m bar (`particles` particles, rho 2000, E 8e7: c = 200 m/s, Z = 4e5 Pa s/m), `time` on
/// `x-` with amplitude 1e5 Pa, `x+` fixed, steps of `dt`, run for 7.5 ms (the wave reaches `x+`
/// at 10 ms). Courant number `c dt / dx`: 1 at `dt = 5e-5` with 201 particles.
fn bar(time: &str, particles: usize, dt: f64) -> String {
    format!(
        r#"
[case]
kind = "bar1d"
[geometry]
length = 2.0
particles = {particles}
[material]
density = 2000.0
young = 8.0e7
model = "elastic"
[[boundary]]
face = "x-"
type = "traction"
normal = -1.0e5
time = {time}
[[boundary]]
face = "x+"
type = "fixed"
[time]
dt = {dt:e}
end = 7.5e-3
"#
    )
}

/// Work, kinetic + elastic energy and balance at the end, and the summary and stderr.
fn ledger(tag: &str, text: &str, limiter: &str) -> ([f64; 3], serde_json::Value, String) {
    let f = case_text(tag, text);
    let out = tmp(tag);
    let o = common::run_command(&f, &out, &[&format!("scheme.limiter={limiter}")]).output().unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let s = common::summary(&out);
    let (names, rows) = csv(&out.join("energy.csv"));
    let last = rows.last().unwrap();
    let (w, ke, el, b) = (common::col(&names, "work"), common::col(&names, "kinetic"), common::col(&names, "elastic"), common::col(&names, "balance"));
    let _ = std::fs::remove_dir_all(&out);
    ([last[w], last[ke] + last[el], last[b]], s, String::from_utf8_lossy(&o.stderr).into_owned())
}

/// A square traction pulse `sigma0` for `T` = 2.5 ms: the wave carries `v = sigma0 / (rho c)`,
/// so the load does the work `sigma0^2 / (rho c) T` = 62.5 J/m^2 (exact). The ledger counts the
/// force times the face particle's displacement with the step's mean traction, and the scheme
/// applies exactly that impulse, so the work is exact to round-off at every Courant number
/// (measured: 62.5 to 1e-14 at C = 1 and 0.5, every scheme; the trapezoid rule over the
/// end-of-step values, the ledger before, gave 61.25 and 61.875: it saw each jump of the load
/// as half a step). At C = 1 the scheme transports the pulse exactly, and the bar's energy is
/// the work less half a step's (the pulse's two jumps sit on particles, which carry half the
/// amplitude: a quarter of a particle's energy each, and a particle holds one step's work at
/// C = 1): 62.5 - 0.625 = 61.875 (measured to 1e-14).
#[test]
fn square_pulse_does_its_exact_work() {
    let exact = 1e10 / 4e5 * 2.5e-3;
    for limiter in ["none", "monotone", "smooth"] {
        for (particles, dt) in [(201, 5e-5), (201, 2.5e-5)] {
            let tag = format!("ledger_square_{limiter}_{particles}_{dt}");
            let ([work, energy, _], s, _) = ledger(&tag, &bar(r#"{ shape = "pulse", duration = 2.5e-3 }"#, particles, dt), limiter);
            println!("square pulse, {limiter}, dt {dt}: work {work} energy {energy} exact {exact} balance error {}", s["energy_balance_error"]);
            assert!((work - exact).abs() < 1e-3 * exact, "{limiter} dt {dt}: work {work}, exact {exact}");
            if dt == 5e-5 {
                let step = 1e10 / 4e5 * dt;
                assert!((energy - (exact - 0.5 * step)).abs() < 1e-6 * exact, "{limiter}: energy {energy}");
            }
        }
    }
}

/// A half-sine traction `1e5 sin(2 pi 200 t)` Pa for 2.5 ms: work `sigma0^2 / (rho c) T / 2`
/// = 31.25 J/m^2 (exact). 401 particles (`dx` 5 mm), at C = 1 (`dt` 2.5e-5, 100 steps in the
/// pulse) and C = 0.5: the ledger's work within 1e-3 (measured +3.2e-4 with a limiter, +4.1e-4
/// with `none` at C = 1; +4.5e-4 to +5.2e-4 at C = 0.5: the half-step velocity of a face
/// particle is the virtual particles' extrapolation to the face, second order in `dt`). At C = 1
/// the bar's energy is exact too (limited: to round-off; `none` +1.6e-4, its half step takes the
/// load's mean over the step), so the balance is the work's error.
#[test]
fn half_sine_load_does_its_exact_work() {
    let exact = 1e10 / 4e5 * 2.5e-3 / 2.0;
    for limiter in ["none", "monotone", "smooth"] {
        for dt in [2.5e-5, 1.25e-5] {
            let tag = format!("ledger_sine_{limiter}_{dt}");
            let ([work, energy, _], s, err) = ledger(&tag, &bar(r#"{ shape = "sine", frequency = 200.0, cycles = 0.5 }"#, 401, dt), limiter);
            println!("half sine, {limiter}, dt {dt}: work {work} energy {energy} exact {exact} balance error {}", s["energy_balance_error"]);
            assert!((work - exact).abs() < 1e-3 * exact, "{limiter} dt {dt}: work {work}, exact {exact}");
            if dt == 2.5e-5 {
                assert!((energy - exact).abs() < 1e-3 * exact, "{limiter}: energy {energy}, exact {exact}");
            }
            assert!(s.get("energy_balance_exceeded").is_none(), "{limiter}: {s}");
            assert!(!err.contains("energy balance"), "{limiter}: {err}");
        }
    }
}

/// A square traction pulse of 5 steps (0.25 ms) at C = 1: exact work `sigma0^2 / (rho c) * 0.25
/// ms` = 6.25 J/m^2, and the ledger counts it (to round-off). The lattice cannot hold so short a
/// pulse: its two jumps sit on particles at half the amplitude (half a step's work of energy
/// less, as above), and the face particle starts with the load's stress (0.3125 J/m^2 of
/// elastic energy at `t = 0`, in the initial energy): the balance is 0.9375 J/m^2, 15 % of the
/// work, above the 5 % limit, so the run must say so on stderr and flag it in `summary.json`.
/// (Measured: work 6.250, energy 5.625 J/m^2.)
#[test]
fn a_ledger_that_does_not_close_is_flagged() {
    let ([work, energy, balance], s, err) = ledger("ledger_square5", &bar(r#"{ shape = "pulse", duration = 2.5e-4 }"#, 201, 5e-5), "monotone");
    let exact = 1e10 / 4e5 * 2.5e-4;
    println!("square pulse of 5 steps: work {work} energy {energy} exact {exact} balance error {}", s["energy_balance_error"]);
    assert!((work - exact).abs() < 1e-3 * exact, "work {work}");
    assert!((energy - 0.9 * exact).abs() < 1e-3 * exact, "energy {energy}");
    assert!((balance + 0.15 * exact).abs() < 1e-3 * exact, "balance {balance}");
    assert!(s["energy_balance_error"].as_f64().unwrap() > 0.05, "{s}");
    assert_eq!(s["energy_balance_exceeded"], true, "{s}");
    assert!(err.contains("energy balance error"), "stderr: {err}");
}

/// An aluminium plate (E 70 GPa, nu 0.33, rho 2700), 0.2 x 0.1 m, `absorbing` on `x-`, `x+`,
/// `y-`, on `y+` a traction of -50 MPa x half-sine (10 us) on the 20 mm `[0.09, 0.11]`, C = 0.5,
/// to 12 us: until then no wave reaches another face, so this is a strip load on a half-plane.
fn plate(nx: usize, ny: usize, dt: f64) -> String {
    format!(
        r#"
[case]
kind = "specimen2d"
[geometry]
width = 0.2
height = 0.1
nx = {nx}
ny = {ny}
[material]
density = 2700.0
young = 7.0e10
poisson = 0.33
model = "elastic"
[[boundary]]
face = "x-"
type = "absorbing"
[[boundary]]
face = "x+"
type = "absorbing"
[[boundary]]
face = "y-"
type = "absorbing"
[[boundary]]
face = "y+"
type = "traction"
normal = -5.0e7
range = [0.09, 0.11]
time = {{ shape = "sine", frequency = 50000.0, cycles = 0.5 }}
[time]
dt = {dt:e}
end = 1.2e-5
"#
    )
}

/// The patch load of the plate above does its exact work, and the ledger closes. Exact work of
/// the strip load on a half-plane (plane strain): 10.8669 J/m, from Lamb's surface compliance
/// integrated over wavenumber and frequency (`tools/strip_work.py`: the body waves 6.7927, the
/// Rayleigh wave 4.0742 J/m); all of it done by 10 us. Measured: 81 x 41 (`dx` 2.5 mm, default
/// scheme) work 11.059 (+1.8 %), energy 10.900 (+0.3 %), `energy_balance_error` 0.0142; 161 x
/// 81: 10.917, 10.894, 0.0022. The ledger before this one (the face particles' velocity,
/// trapezoidal) counted 11.685 and 11.293 (balance errors 0.067 and 0.035).
#[test]
fn patch_load_on_a_half_plane_does_its_exact_work() {
    let exact = 10.8669;
    let mut errors = Vec::new();
    for (nx, ny, dt) in [(81, 41, 2e-7), (161, 81, 1e-7)] {
        let ([work, energy, _], s, err) = ledger(&format!("ledger_plate_{nx}"), &plate(nx, ny, dt), "monotone");
        let e = s["energy_balance_error"].as_f64().unwrap();
        println!("plate {nx} x {ny}: work {work} energy {energy} exact {exact} balance error {e}");
        assert!((work - exact).abs() < 0.02 * exact, "{nx}: work {work}");
        assert!((energy - exact).abs() < 0.01 * exact, "{nx}: energy {energy}");
        assert!(e < 0.02, "{nx}: {s}");
        assert!(!err.contains("energy balance"), "{err}");
        errors.push(e);
    }
    assert!(errors[1] < 0.5 * errors[0], "{errors:?}");
}

/// `tsph check` warns about a load narrower than the 8 spacings the ledger needs (measured in
/// docs/validation.md, "The energy ledger"): the plate's 20 mm patch is 8 spacings of 2.5 mm
/// (no warning), a 10 mm one 4 (a warning naming the entry and the width); `lamb_2d`'s load on
/// `[0, 0.075]` m of a face whose end is a symmetry plane is 3 spacings of 0.05 m with its
/// mirror image.
#[test]
fn check_warns_about_a_load_narrower_than_the_ledger_needs() {
    let check = |f: &std::path::Path| {
        let o = common::bin().arg("check").arg(f).output().unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        String::from_utf8_lossy(&o.stdout).into_owned()
    };
    let wide = check(&case_text("ledger_check_wide", &plate(81, 41, 2e-7)));
    assert!(!wide.contains("energy ledger"), "{wide}");
    let narrow = check(&case_text("ledger_check_narrow", &plate(81, 41, 2e-7).replace("[0.09, 0.11]", "[0.095, 0.105]")));
    assert!(narrow.contains("warning") && narrow.contains("(entry 4) is 4.000 spacings wide along x"), "{narrow}");
    let lamb = check(&common::case("lamb_2d.toml"));
    assert!(lamb.contains("is 3.000 spacings wide along x"), "{lamb}");
}

/// The work of a pressure on the body's surface: the shipped `thick_cylinder` (a quarter annulus
/// a = 10 mm, b = 20 mm, E 70 GPa, nu 0.33, plane strain, p = 1 MPa on the bore ramped over
/// 20 us, damped to rest by 50 us). Energy conservation: what the pressure did on the bore is
/// what the body holds plus what the damping took, so the balance closes (measured 0.21 %, default scheme; the
/// ledger that ignored surface loads reported an error of order one). And the state it settles
/// to holds Lamé's elastic energy, `U = p (pi a / 2) u_r(a) / 2` per unit thickness with
/// `u_r(a) = (1 + nu) p a^2 / (E (b^2 - a^2)) ((1 - 2 nu) a + b^2 / a)` (2.1588e-3 J/m; measured
/// +0.46 %): the load the surface particles carry is the pressure times the area.
#[test]
fn pressure_on_a_curved_surface_does_its_work() {
    let out = tmp("ledger-lame");
    let o = common::run_command(&common::case("thick_cylinder.toml"), &out, &[]).output().unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let s = common::summary(&out);
    let (names, rows) = csv(&out.join("energy.csv"));
    let last = rows.last().unwrap();
    let _ = std::fs::remove_dir_all(&out);
    let err = s["energy_balance_error"].as_f64().unwrap();
    assert!(err < 0.01, "balance error {err}");
    let (a, b, p, e, nu) = (0.01f64, 0.02f64, 1e6f64, 70e9f64, 0.33f64);
    let ua = (1.0 + nu) * p * a * a / (e * (b * b - a * a)) * ((1.0 - 2.0 * nu) * a + b * b / a);
    let lame = 0.5 * p * (std::f64::consts::PI * a / 2.0) * ua;
    let held = last[common::col(&names, "elastic")] + last[common::col(&names, "kinetic")];
    assert!((held / lame - 1.0).abs() < 0.01, "elastic + kinetic {held}, Lame {lame}");
    let work = last[common::col(&names, "work")];
    let dissipated = last[common::col(&names, "dissipated")];
    assert!(work > held && (work - held - dissipated).abs() < 0.01 * work, "work {work}, held {held}, dissipated {dissipated}");
}
