//! User-defined problems: `[[boundary]]`, `[initial]` and the shipped examples, each against an
//! exact answer computed here from the physics (d'Alembert with reflections).

use std::path::{Path, PathBuf};
use std::process::Command;
use tsph_host::analytic::ElasticBar;
use tsph_host::metrics::compare;

fn case(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("cases").join(name)
}

/// Runs `file` (with `--set` overrides) and returns the summary and the history columns by name.
fn run(file: &Path, tag: &str, set: &[&str]) -> (serde_json::Value, Vec<String>, Vec<Vec<f64>>) {
    let out = std::env::temp_dir().join(format!("tsph-bnd-{}-{tag}", std::process::id()));
    let _ = std::fs::remove_dir_all(&out);
    let mut c = Command::new(env!("CARGO_BIN_EXE_tsph"));
    c.arg("run").arg(file).arg("--out").arg(&out);
    for s in set {
        c.arg("--set").arg(s);
    }
    let o = c.output().unwrap();
    assert!(o.status.success(), "{tag}: {}", String::from_utf8_lossy(&o.stderr));
    let s = serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    let text = std::fs::read_to_string(out.join("history.csv")).unwrap();
    let mut lines = text.lines();
    let names = lines.next().unwrap().split(',').map(String::from).collect();
    let rows = lines.map(|l| l.split(',').map(|v| v.parse().unwrap()).collect()).collect();
    let _ = std::fs::remove_dir_all(&out);
    (s, names, rows)
}

/// Runs a case given as text; returns the exit code and stderr.
fn run_text(tag: &str, text: &str) -> (i32, String) {
    let dir = std::env::temp_dir().join(format!("tsph-bnd-{}-{tag}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join(format!("{tag}.toml"));
    std::fs::write(&file, text).unwrap();
    let o = Command::new(env!("CARGO_BIN_EXE_tsph"))
        .arg("run")
        .arg(&file)
        .arg("--out")
        .arg(dir.join("out"))
        .output()
        .unwrap();
    let _ = std::fs::remove_dir_all(&dir);
    (o.status.code().unwrap_or(-1), String::from_utf8_lossy(&o.stderr).into_owned())
}

fn column(names: &[String], rows: &[Vec<f64>], name: &str) -> Vec<(f64, f64)> {
    let k = names.iter().position(|n| n == name).unwrap_or_else(|| panic!("no column {name}"));
    rows.iter().map(|r| (r[0], r[k])).collect()
}

/// P-wave (uniaxial strain) modulus `E (1 - nu) / ((1 + nu)(1 - 2 nu))`.
fn p_modulus(e: f64, nu: f64) -> f64 {
    e * (1.0 - nu) / ((1.0 + nu) * (1.0 - 2.0 * nu))
}

/// `plane_wave_2d.toml`: with both x faces symmetric the 2D problem is the 1D bar with the P-wave
/// modulus (uniaxial strain), pushed at the top (the bar's x = 0) and fixed at the bottom (x = L):
/// the bottom stress is the bar's exact wall stress. Also exact: the motion stays vertical
/// (vx = 0 everywhere: the symmetry of the data), which the probes' `vx` column shows.
#[test]
fn plane_wave_2d_is_the_p_wave_bar() {
    let (s, names, rows) = run(&case("plane_wave_2d.toml"), "pw", &[]);
    assert_eq!(s["complete"], true);
    let bar = ElasticBar {
        length: 1.0,
        density: 2000.0,
        young: p_modulus(8e7, 0.3),
        v0: 1.0,
        duration: 2e-3,
    };
    let samples = column(&names, &rows, "syy_bottom");
    let m = compare(&samples, 10e-3, |t| bar.stress(1.0, t)).unwrap();
    println!(
        "plane_wave_2d: L1 of syy at the bottom against the P-wave bar = {:.4}, plateau {:.4}, overshoot {:.4}, peak {:.4e} Pa (Courant {:.3})",
        m.l1, m.plateau, m.overshoot, m.peak, s["courant"]
    );
    // Reflected at the fixed bottom: twice the incident amplitude rho c_p v0.
    let zp = (2000.0 * bar.young).sqrt();
    assert!((m.peak - 2.0 * zp).abs() < 1e-6 * zp, "peak {}", m.peak);
    // The scheme as printed (no limiter) at C = 0.37: L1 measured 0.33; a failing bound here
    // means the wave no longer arrives or has the wrong size.
    assert!(m.l1 < 0.40, "L1 {}", m.l1);
    // Arrival: the stress first passes half the incident amplitude within 3 steps of H / c_p.
    let c = bar.c();
    let first = samples.iter().find(|p| p.1 < -0.5 * zp).unwrap().0;
    assert!((first - 1.0 / c).abs() <= 3.0 * 4e-5, "arrival {first} vs {}", 1.0 / c);
}

/// The 2D plane wave and the 1D bar with `E = M` are one continuous problem: the two
/// discretisations of it stay within 1 % of the peak of each other (measured 0.19 %; they are not
/// the same discrete problem at the lattice's edges).
#[test]
fn plane_wave_2d_equals_the_1d_bar_with_the_p_wave_modulus() {
    let (_, n2, r2) = run(&case("plane_wave_2d.toml"), "pw2", &[]);
    let m = p_modulus(8e7, 0.3);
    let young = format!("material.young={m:e}");
    let (_, n1, r1) = run(
        &case("bar_elastic.toml"),
        "pw1",
        &["geometry.particles=41", &young, "loading.duration=2e-3", "time.dt=4e-5", "time.end=10e-3"],
    );
    let a = column(&n2, &r2, "syy_bottom");
    let b = column(&n1, &r1, "sigma_L");
    assert_eq!(a.len(), b.len());
    let peak = b.iter().map(|p| p.1.abs()).fold(0.0, f64::max);
    let worst = a.iter().zip(b.iter()).map(|(x, y)| (x.1 - y.1).abs()).fold(0.0, f64::max);
    println!("plane wave 2D vs bar 1D (E = M): largest difference {worst:e} Pa of peak {peak:e}");
    assert!(worst <= 1e-2 * peak, "{worst} of {peak}");
}

const BAR: &str = r#"
[case]
kind = "bar1d"
[geometry]
length = 1.0
particles = 101
[material]
density = 2000.0
young = 8.0e7
model = "elastic"
[time]
dt = 5.0e-5
end = 4.0e-3
"#;

const BLOCK: &str = r#"
[case]
kind = "specimen2d"
[geometry]
width = 0.5
height = 1.0
nx = 11
ny = 21
[material]
density = 2000.0
young = 8.0e7
poisson = 0.3
model = "elastic"
[time]
dt = 4.0e-5
end = 1.0e-3
"#;

/// Bad `[[boundary]]` and `[initial]` input: exit 2, the file's line, the key and what is valid.
#[test]
fn bad_boundaries_are_clear_errors() {
    let cases: &[(&str, &str, &[&str])] = &[
        (BAR, "[[boundary]]\nface = \"y+\"\ntype = \"fixed\"\n", &["boundary.face", "`y+`", "x-", "x+", ":15"]),
        (BAR, "[[boundary]]\nface = \"x-\"\ntype = \"glue\"\n", &["boundary.type", "`glue`", "absorbing", ":16"]),
        (BAR, "[[boundary]]\nface = \"x-\"\ntype = \"velocity\"\n", &["boundary.normal", "required"]),
        (BAR, "[[boundary]]\nface = \"x-\"\ntype = \"fixed\"\nnormal = 1.0\n", &["boundary.normal", "not used by type `fixed`", ":17"]),
        (BAR, "[[boundary]]\nface = \"x-\"\ntype = \"velocity\"\nnormal = 1.0\nshear = 1.0\n", &["boundary.shear", "bar1d"]),
        (
            BAR,
            "[[boundary]]\nface = \"x-\"\ntype = \"velocity\"\nnormal = 1.0\ntime = { shape = \"table\", t = [0.0, 2e-3, 1e-3], value = [0.0, 1.0, 0.0] }\n",
            &["boundary.time", "strictly increasing", ":18"],
        ),
        (
            BAR,
            "[[boundary]]\nface = \"x-\"\ntype = \"traction\"\nnormal = 1.0\ntime = { shape = \"ricker\", frequency = -5.0, delay = 1e-3 }\n",
            &["boundary.time", "`frequency` must be positive"],
        ),
        (
            BAR,
            "[[boundary]]\nface = \"x-\"\ntype = \"traction\"\nnormal = 1.0\ntime = { shape = \"pulse\", rise = 1e-3 }\n",
            &["boundary.time", "`rise` is not used by shape `pulse`", "duration"],
        ),
        (BAR, "[[boundary]]\nface = \"x-\"\ntype = \"fixed\"\n[[boundary]]\nface = \"x-\"\ntype = \"free\"\n", &["entry 2", "overlaps entry 1", "x-"]),
        (BAR, "[loading]\nvelocity = 1.0\nduration = 1e-3\n[[boundary]]\nface = \"x-\"\ntype = \"fixed\"\n", &["loading.velocity", "[[boundary]]"]),
        (BAR, "", &["[loading]", "[[boundary]]"]),
        (BAR, "[[boundary]]\nface = \"x-\"\ntype = \"fixed\"\n[initial]\nvelocity = [1.0, 2.0]\n", &["initial.velocity", "1 component"]),
        (BLOCK, "[[boundary]]\nface = \"y+\"\ntype = \"fixed\"\nrange = [0.2, 0.7]\n", &["boundary.range", "outside", "0.5"]),
        (BLOCK, "[[boundary]]\nface = \"y+\"\ntype = \"fixed\"\nrange = [0.21, 0.22]\n", &["boundary.range", "no particle"]),
        (
            BLOCK,
            "[[boundary]]\nface = \"y+\"\ntype = \"fixed\"\nrange = [0.0, 0.3]\n[[boundary]]\nface = \"y+\"\ntype = \"free\"\nrange = [0.2, 0.5]\n",
            &["entry 2", "overlaps entry 1", "[0, 0.3]"],
        ),
        (
            BLOCK,
            "[[boundary]]\nface = \"x+\"\ntype = \"velocity\"\nnormal = 1.0\n[[boundary]]\nface = \"y+\"\ntype = \"velocity\"\nnormal = 0.0\nshear = 2.0\n",
            &["entry 2", "entry 1", "both prescribe vx", "(0.5, 1)"],
        ),
    ];
    for (k, (base, extra, want)) in cases.iter().enumerate() {
        let (code, err) = run_text(&format!("bad{k}"), &format!("{base}{extra}"));
        assert_eq!(code, 2, "case {k}: {err}");
        for w in *want {
            assert!(err.contains(w), "case {k}: `{w}` not in: {err}");
        }
    }
}
