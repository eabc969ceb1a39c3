//! `energy.csv` and `summary.json`'s `energy_balance_error`, against the energy of the exact
//! solution and the balance (a conservation law: kinetic + elastic + dissipated = initial + work).

use crate::common;

use common::{case, csv, tmp};

/// Runs the shipped case `name`; returns the summary and the rows of `energy.csv`.
fn run(name: &str, tag: &str) -> (serde_json::Value, Vec<Vec<f64>>) {
    let out = tmp(tag);
    let s = common::run(&case(name), &out, &[]);
    let (names, rows) = csv(&out.join("energy.csv"));
    assert_eq!(names.join(","), "t,kinetic,elastic,dissipated,work,balance");
    let _ = std::fs::remove_dir_all(&out);
    (s, rows)
}

/// The paper's elastic bar: the push does the work `Z v0^2 tf` (traction `Z v0` times velocity
/// `v0` over the pulse), 1000 J/m^2; no dissipation; the energy stays in the bar.
#[test]
fn elastic_bar_energy_is_the_work_of_the_push() {
    let (s, rows) = run("bar_elastic.toml", "elastic");
    let last = rows.last().unwrap();
    let exact = 4e5 * 1.0 * 2.5e-3;
    println!("bar_elastic: work {:.1}, energy {:.1}, exact {exact}, balance error {}", last[4], last[1] + last[2], s["energy_balance_error"]);
    assert!((last[4] - exact).abs() < 0.03 * exact, "work {}", last[4]);
    assert!((last[1] + last[2] - exact).abs() < 0.03 * exact, "energy {}", last[1] + last[2]);
    assert_eq!(last[3], 0.0);
    assert!(s["energy_balance_error"].as_f64().unwrap() < 0.01, "{}", s["energy_balance_error"]);
}

/// The Perzyna bar dissipates (evp grows under stress): dissipation positive, balance within 1 %.
#[test]
fn perzyna_bar_dissipates_and_balances() {
    let (s, rows) = run("bar_perzyna_n0.toml", "n0");
    let last = rows.last().unwrap();
    println!("bar_perzyna_n0: dissipated {:.1} of work {:.1}, balance error {}", last[3], last[4], s["energy_balance_error"]);
    assert!(last[3] > 0.1 * last[4], "{last:?}");
    assert!(s["energy_balance_error"].as_f64().unwrap() < 0.01, "{}", s["energy_balance_error"]);
}

/// An impact: no work (the wall does not move, the other end is free), the initial kinetic
/// energy `rho L v0^2 / 2` = 1000 J/m^2 stays in the bar.
#[test]
fn impact_keeps_its_initial_energy() {
    let (s, rows) = run("bar_impact.toml", "impact");
    let first = &rows[0];
    assert!((first[1] - 1000.0).abs() < 0.02 * 1000.0, "{first:?}");
    for r in &rows {
        assert!(r[4].abs() < 1e-9 * 1000.0, "work {r:?}");
    }
    assert!(s["energy_balance_error"].as_f64().unwrap() < 0.01, "{}", s["energy_balance_error"]);
}

/// 1D outputs: `fields.csv` with one row per particle (the pushed end has moved `v0 tf` = 2.5 mm,
/// the fixed end not at all: the boundary data integrated exactly), and VTU snapshots with line
/// cells every output interval (default: end / 10).
#[test]
fn bar_writes_fields_and_line_vtu() {
    let out = tmp("fields");
    common::run(&case("bar_elastic.toml"), &out, &[]);
    let (names, rows) = csv(&out.join("fields.csv"));
    assert_eq!(names.join(","), "X,x,sigma,v,evp,u,strain");
    assert_eq!(rows.len(), 100);
    assert!(rows.iter().all(|r| r.len() == 7 && r.iter().all(|v| v.is_finite())));
    assert!((rows[0][5] - 2.5e-3).abs() < 1e-12, "{:?}", rows[0]);
    assert_eq!(rows[99][5], 0.0);
    let vtu: Vec<_> = std::fs::read_dir(out.join("vtu")).unwrap().collect();
    assert_eq!(vtu.len(), 11);
    // Binary VTU by default: the XML header is text, the appended data not.
    let last = String::from_utf8_lossy(&std::fs::read(out.join("vtu/bar_elastic_000240.vtu")).unwrap()).into_owned();
    assert!(last.contains(r#"NumberOfPoints="100" NumberOfCells="99""#));
    assert!(std::fs::read_to_string(out.join("bar_elastic.pvd")).unwrap().contains("bar_elastic_000240.vtu"));
    let _ = std::fs::remove_dir_all(&out);
}
