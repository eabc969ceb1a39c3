//! The energy ledger (`energy.csv`, `summary.json`'s `energy_balance_error`) on loads whose
//! energy is known exactly, and the flag of a ledger that does not close.
//!
//! A traction `sigma(t)` on the end of a long elastic bar sends the wave `v = -sigma / (rho c)`
//! into it (d'Alembert), so the load does the work `int sigma^2 / (rho c) dt` per unit
//! cross-section, all of it kinetic + elastic energy in the bar while the wave travels.

use crate::common;

use common::{case_text, csv, tmp};

/// A 2 m bar (201 particles, rho 2000, E 8e7: c = 200 m/s, Z = 4e5 Pa s/m), `time` on `x-` with
/// amplitude 1e5 Pa, `x+` fixed, run for 7.5 ms (the wave reaches `x+` at 10 ms).
fn bar(time: &str) -> String {
    format!(
        r#"
[case]
kind = "bar1d"
[geometry]
length = 2.0
particles = 201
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
dt = 5.0e-5
end = 7.5e-3
"#
    )
}

/// Work and kinetic + elastic energy at the end, and the summary.
fn ledger(tag: &str, text: &str, limiter: &str) -> (f64, f64, serde_json::Value, String) {
    let f = case_text(tag, text);
    let out = tmp(tag);
    let o = common::run_command(&f, &out, &[&format!("scheme.limiter={limiter}")]).output().unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let s = common::summary(&out);
    let (names, rows) = csv(&out.join("energy.csv"));
    let last = rows.last().unwrap();
    let (w, ke, el) = (common::col(&names, "work"), common::col(&names, "kinetic"), common::col(&names, "elastic"));
    let _ = std::fs::remove_dir_all(&out);
    (last[w], last[ke] + last[el], s, String::from_utf8_lossy(&o.stderr).into_owned())
}

/// A half-sine traction `1e5 sin(2 pi 200 t)` Pa for 2.5 ms: work `sigma0^2 / (rho c) T / 2`
/// = 31.25 J/m^2 (exact). At Courant number 1 (`dt = dx / c`) the scheme transports the wave
/// exactly, so the ledger's work and the bar's energy must both be that to 1e-3 (measured: 0 to
/// round-off with a limiter, 6.6e-4 with the paper's scheme, whose half step takes the mean of
/// the load over the step instead of the limiter's inner mean).
#[test]
fn half_sine_load_does_its_exact_work() {
    let exact = 1e10 / 4e5 * 2.5e-3 / 2.0;
    for limiter in ["none", "monotone", "smooth"] {
        let (work, energy, s, err) = ledger(&format!("ledger_sine_{limiter}"), &bar(r#"{ shape = "sine", frequency = 200.0, cycles = 0.5 }"#), limiter);
        println!("half sine, {limiter}: work {work} energy {energy} exact {exact} balance error {}", s["energy_balance_error"]);
        assert!((work - exact).abs() < 1e-3 * exact, "{limiter}: work {work}, exact {exact}");
        assert!((energy - exact).abs() < 1e-3 * exact, "{limiter}: energy {energy}, exact {exact}");
        assert!(s.get("energy_balance_exceeded").is_none(), "{limiter}: {s}");
        assert!(!err.contains("energy balance"), "{limiter}: {err}");
    }
}

/// A square traction pulse of 5 steps (0.25 ms): exact work `sigma0^2 / (rho c) * 0.25 ms`
/// = 6.25 J/m^2. The scheme puts in 4.5 steps of it (the first step's face velocity starts from
/// rest), the ledger's trapezoid rule over the end-of-step values counts 4 (it sees the load's
/// jumps at `t = 0` and at its end as half a step each), and the face particle starts with the
/// load's stress (0.3125 J/m^2 of elastic energy at `t = 0`): the balance is 0.3125 J/m^2, 5.6 %
/// of the energy, above the 5 % limit, so the run must say so on stderr and flag it in
/// `summary.json`. (Measured: work 5.000, energy 5.625 J/m^2.)
#[test]
fn a_ledger_that_does_not_close_is_flagged() {
    let (work, energy, s, err) = ledger("ledger_square", &bar(r#"{ shape = "pulse", duration = 2.5e-4 }"#), "monotone");
    let exact = 1e10 / 4e5 * 2.5e-4;
    println!("square pulse of 5 steps: work {work} energy {energy} exact {exact} balance error {}", s["energy_balance_error"]);
    assert!((work - 0.8 * exact).abs() < 1e-3 * exact, "work {work}");
    assert!((energy - 0.9 * exact).abs() < 1e-3 * exact, "energy {energy}");
    assert!(s["energy_balance_error"].as_f64().unwrap() > 0.05, "{s}");
    assert_eq!(s["energy_balance_exceeded"], true, "{s}");
    assert!(err.contains("energy balance error"), "stderr: {err}");
}
