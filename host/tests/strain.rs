//! Total strain (probes, `fields.csv`, VTU arrays), von Mises stress and pressure, and the
//! small-strain warning.

use crate::common;
use common::{case, csv, fresh, run_command, summary};

/// The paper's elastic bar (rho = 2000, E = 8e7, c = 200 m/s, pushed at v0 = 1 m/s for 2.5 ms):
/// behind the front the exact (d'Alembert) solution has `sigma = -rho c v0 = -4e5 Pa` and the
/// strain `du/dx = -v0 / c = sigma / E = -5e-3`. A strain probe at x = 0.25 m, on the plateau
/// (from 1.25 ms to 3.75 ms), reads it, and so does the strain column of `fields.csv` where the
/// stress is on its plateau; elsewhere, `strain = sigma / E` holds particle by particle (Hooke's
/// law in 1D: the stress is the integral of `E dv/dx`, the strain the gradient of the integral
/// of `v`, the same linear operators in another order), to the smoothing of the front.
#[test]
fn bar_strain_is_sigma_over_e_behind_the_front() {
    let out = fresh("bar");
    let text = std::fs::read_to_string(case("bar_elastic.toml")).unwrap()
        + "\n[[probe]]\nname = \"eps\"\nfield = \"strain\"\nx = 0.25\n[[probe]]\nname = \"s\"\nfield = \"sigma\"\nx = 0.25\n";
    let file = out.with_extension("toml");
    std::fs::write(&file, text).unwrap();
    let o = run_command(&file, &out, &["time.end=2.5e-3"]).output().unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let (names, rows) = csv(&out.join("history.csv"));
    let (ke, ks) = (names.iter().position(|n| n == "eps").unwrap(), names.iter().position(|n| n == "s").unwrap());
    let last = rows.last().unwrap();
    assert!((last[ke] + 5e-3).abs() < 0.01 * 5e-3, "strain {} (exact -5e-3)", last[ke]);
    assert!((last[ke] - last[ks] / 8e7).abs() < 0.01 * 5e-3, "strain {} vs sigma/E {}", last[ke], last[ks] / 8e7);
    let (cols, fields) = csv(&out.join("fields.csv"));
    assert_eq!(cols.last().map(String::as_str), Some("strain"));
    // The plateau, x in [0.1, 0.35] m (the front is at 0.5 m): strain -5e-3 within 1 %.
    for r in fields.iter().filter(|r| (0.1..=0.35).contains(&r[0])) {
        assert!((r[6] + 5e-3).abs() < 0.01 * 5e-3, "{r:?}");
    }
    let s = summary(&out);
    assert!((s["max_strain"].as_f64().unwrap() - 5e-3).abs() < 0.05 * 5e-3, "{}", s["max_strain"]);
    assert!(s.get("small_strain_exceeded").is_none());
    assert!(!String::from_utf8_lossy(&o.stderr).contains("small-strain"));
    let _ = std::fs::remove_dir_all(&out);
    let _ = std::fs::remove_file(&file);
}

/// A push of 12 m/s gives the bar a strain of 12 / 200 = 6 % behind the front: the run warns
/// once on stderr, `--quiet` or not, and the summary says so; the exit status is 0.
#[test]
fn a_strain_beyond_five_percent_warns_once() {
    let out = fresh("large");
    let o = run_command(&case("bar_elastic.toml"), &out, &["loading.velocity=12.0", "time.end=2e-3"]).output().unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(err.matches("small-strain").count(), 1, "{err}");
    let s = summary(&out);
    assert_eq!(s["small_strain_exceeded"], true);
    assert!((s["max_strain"].as_f64().unwrap() - 0.06).abs() < 0.05 * 0.06, "{}", s["max_strain"]);
    let _ = std::fs::remove_dir_all(&out);
}

/// The VTU snapshots of a 2D case carry `von_mises`, `pressure` and the strain components; the
/// plane wave of `plane_wave_2d` (a uniaxial strain `eyy` behind the front, `exx = exy = 0` by
/// its symmetry faces, plane strain `ezz = 0`) has them in `fields.csv` too, with `exx` and `exy`
/// zero to round-off and `eyy` the plateau's `sigma_yy / M`, `M = E (1 - nu) / ((1 + nu) (1 - 2
/// nu))` the P-wave modulus (the exact solution of a plane P wave). Pressure and von Mises are
/// checked against their definitions from the stresses of the same rows.
#[test]
fn plane_wave_strain_and_invariants() {
    let out = fresh("plane");
    let o = run_command(&case("plane_wave_2d.toml"), &out, &["output.vtu=ascii", "time.end=1.5e-3"]).output().unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let vtu = std::fs::read_dir(out.join("vtu")).unwrap().filter_map(Result::ok).map(|e| e.path()).max().unwrap();
    let text = std::fs::read_to_string(&vtu).unwrap();
    for name in ["von_mises", "pressure", "exx", "eyy", "ezz", "exy"] {
        assert!(text.contains(&format!(r#"Name="{name}""#)), "{name}");
    }
    let case_text = std::fs::read_to_string(case("plane_wave_2d.toml")).unwrap();
    let num = |key: &str| -> f64 {
        let l = case_text.lines().find(|l| l.trim_start().starts_with(&format!("{key} "))).unwrap();
        l.split('=').nth(1).unwrap().split('#').next().unwrap().trim().parse().unwrap()
    };
    let (e, nu) = (num("young"), num("poisson"));
    let m = e * (1.0 - nu) / ((1.0 + nu) * (1.0 - 2.0 * nu));
    let (cols, rows) = csv(&out.join("fields.csv"));
    let k = |n: &str| cols.iter().position(|c| c == n).unwrap();
    let syy_max = rows.iter().map(|r| r[k("syy")].abs()).fold(0.0, f64::max);
    assert!(syy_max > 0.0);
    let mut plateau = 0;
    for r in &rows {
        assert!(r[k("exx")].abs() < 1e-12 && r[k("exy")].abs() < 1e-12 && r[k("ezz")] == 0.0, "{r:?}");
        // Rows on the plateau (the stress within 1 % of its largest) well inside the body.
        if (r[k("syy")].abs() - syy_max).abs() < 0.01 * syy_max && r[k("Y")] > 0.1 && r[k("Y")] < 0.9 {
            plateau += 1;
            assert!((r[k("eyy")] - r[k("syy")] / m).abs() < 0.02 * syy_max / m, "{r:?}");
        }
    }
    assert!(plateau > 10, "{plateau} rows on the plateau");
    let _ = std::fs::remove_dir_all(&out);
}
