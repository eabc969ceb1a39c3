//! User-defined problems: `[[boundary]]`, `[initial]` and the shipped examples, each against an
//! exact answer computed here from the physics (d'Alembert with reflections).

use crate::common;

use common::{case, case_text, p_modulus, run_command, run_history as run, series};
use tsph_host::outputs::analytic::ElasticBar;
use tsph_host::outputs::metrics::compare;

/// Runs a case given as text; returns the exit code and stderr.
fn run_text(tag: &str, text: &str) -> (i32, String) {
    let file = case_text(tag, text);
    let o = run_command(&file, &file.with_extension("out"), &[]).output().unwrap();
    let _ = std::fs::remove_dir_all(file.parent().unwrap());
    (o.status.code().unwrap_or(-1), String::from_utf8_lossy(&o.stderr).into_owned())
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
    let samples = series(&names, &rows, "syy_bottom");
    let m = compare(&samples, 10e-3, |t| bar.stress(1.0, t)).unwrap();
    println!(
        "plane_wave_2d: L1 of syy at the bottom against the P-wave bar = {:.4}, plateau {:.4}, overshoot {:.4}, peak {:.4e} Pa (Courant {:.3})",
        m.l1, m.plateau, m.overshoot, m.peak, s["courant"]
    );
    // Reflected at the fixed bottom: twice the incident amplitude rho c_p v0.
    let zp = (2000.0 * bar.young).sqrt();
    assert!((m.peak - 2.0 * zp).abs() < 1e-6 * zp, "peak {}", m.peak);
    // The default (limited) scheme at C = 0.37: L1 measured 0.067; a failing bound here means
    // the wave no longer arrives or has the wrong size.
    assert!(m.l1 < 0.15, "L1 {}", m.l1);
    // Arrival: the stress first passes half the incident amplitude within 3 steps of H / c_p.
    let c = bar.c();
    let first = samples.iter().find(|p| p.1 < -0.5 * zp).unwrap().0;
    assert!((first - 1.0 / c).abs() <= 3.0 * 4e-5, "arrival {first} vs {}", 1.0 / c);
    // The reaction of the fixed bottom: the mean traction has the same exact solution, and the
    // total force is it times the width (0.5 m), to round-off.
    let mean = series(&names, &rows, "bottom_traction");
    let force = series(&names, &rows, "bottom_force");
    let r = compare(&mean, 10e-3, |t| bar.stress(1.0, t)).unwrap();
    println!("plane_wave_2d: L1 of the bottom's mean reaction traction {:.4}", r.l1);
    assert!(r.l1 < 0.15, "{r:?}");
    for (f, m) in force.iter().zip(mean.iter()) {
        assert!((f.1 - 0.5 * m.1).abs() <= 1e-9 * zp, "{f:?} {m:?}");
    }
    // The scheme as printed (no limiter): L1 measured 0.328.
    let (_, names, rows) = run(&case("plane_wave_2d.toml"), "pw-none", &["scheme.limiter=none"]);
    let m = compare(&series(&names, &rows, "syy_bottom"), 10e-3, |t| bar.stress(1.0, t)).unwrap();
    println!("plane_wave_2d, scheme.limiter = none: L1 {:.4}, overshoot {:.4}", m.l1, m.overshoot);
    assert!(m.l1 < 0.40, "L1 {}", m.l1);
}

/// The 2D plane wave and the 1D bar with `E = M` are one continuous problem: the two
/// discretisations of it (the scheme as printed) stay within 1 % of the peak of each other
/// (measured 0.19 %; they are not the same discrete problem at the lattice's edges).
#[test]
fn plane_wave_2d_equals_the_1d_bar_with_the_p_wave_modulus() {
    let (_, n2, r2) = run(&case("plane_wave_2d.toml"), "pw2", &["scheme.limiter=none"]);
    let m = p_modulus(8e7, 0.3);
    let young = format!("material.young={m:e}");
    let (_, n1, r1) = run(
        &case("bar_elastic.toml"),
        "pw1",
        &["geometry.particles=41", &young, "loading.duration=2e-3", "time.dt=4e-5", "time.end=10e-3", "scheme.limiter=none"],
    );
    let a = series(&n2, &r2, "syy_bottom");
    let b = series(&n1, &r1, "sigma_L");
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
        (BLOCK, "[[boundary]]\nface = \"y-\"\ntype = \"fixed\"\n[[probe]]\nname = \"r\"\nfield = \"force\"\nface = \"z-\"\n", &["probe.face", "`z-`", "y+"]),
        (BLOCK, "[[boundary]]\nface = \"y-\"\ntype = \"fixed\"\n[[probe]]\nname = \"r\"\nfield = \"syy\"\nface = \"y-\"\n", &["probe.field", "`force`", "`traction`"]),
    ];
    for (k, (base, extra, want)) in cases.iter().enumerate() {
        let (code, err) = run_text(&format!("bad{k}"), &format!("{base}{extra}"));
        assert_eq!(code, 2, "case {k}: {err}");
        for w in *want {
            assert!(err.contains(w), "case {k}: `{w}` not in: {err}");
        }
    }
}

/// The elastic bar `[0, L]` pushed at `x = 0` with `v0` for `0 <= t < duration` (then held,
/// `v = 0`), its far end reflecting the velocity with factor `r`: -1 fixed, +1 free, 0 absorbing.
/// d'Alembert with every reflection (method of images): a right-going wave has `sigma = -Z v`, a
/// left-going one `sigma = +Z v`; the pushed end reflects the velocity with factor -1.
struct Bar {
    length: f64,
    c: f64,
    z: f64,
    v0: f64,
    duration: f64,
    r: f64,
}

impl Bar {
    fn paper(duration: f64, r: f64) -> Self {
        let (rho, e): (f64, f64) = (2000.0, 8e7);
        Bar { length: 1.0, c: (e / rho).sqrt(), z: (rho * e).sqrt(), v0: 1.0, duration, r }
    }
    fn g(&self, t: f64) -> f64 {
        if t >= 0.0 && t < self.duration { self.v0 } else { 0.0 }
    }
    /// (right-going, left-going) velocity sums at `(x, t)`.
    fn waves(&self, x: f64, t: f64) -> (f64, f64) {
        let (l, c) = (self.length, self.c);
        let (mut right, mut left, mut k, mut f) = (0.0, 0.0, 0.0, 1.0);
        while t - (2.0 * k * l + x) / c >= 0.0 {
            right += f * self.g(t - (2.0 * k * l + x) / c);
            left += f * self.r * self.g(t - (2.0 * (k + 1.0) * l - x) / c);
            k += 1.0;
            f *= -self.r;
        }
        (right, left)
    }
    fn stress(&self, x: f64, t: f64) -> f64 {
        let (a, b) = self.waves(x, t);
        self.z * (b - a)
    }
    fn velocity(&self, x: f64, t: f64) -> f64 {
        let (a, b) = self.waves(x, t);
        a + b
    }
}

/// `bar_free_end.toml`: the compressive pulse `-Z v0` comes back from the free end as tension
/// `+Z v0`, and the free end moves at `2 v0` while the pulse reflects (d'Alembert, above).
#[test]
fn bar_free_end_reflects_as_tension() {
    let (s, names, rows) = run(&case("bar_free_end.toml"), "free", &[]);
    assert_eq!(s["complete"], true);
    let bar = Bar::paper(1e-3, 1.0);
    let sig = series(&names, &rows, "sigma_mid");
    let m = compare(&sig, 9e-3, |t| bar.stress(0.5, t)).unwrap();
    let v = compare(&series(&names, &rows, "v_L"), 9e-3, |t| bar.velocity(1.0, t)).unwrap();
    println!("bar_free_end: L1 sigma_mid {:.4}, v_L {:.4}; plateau {:.2e}", m.l1, v.l1, m.plateau);
    assert!(m.l1 < 0.05 && v.l1 < 0.05, "{m:?} {v:?}");
    // Tension of equal magnitude: mid-plateau (8 ms) the stress is +Z v0 within 1 %, as the
    // compression was -Z v0 at 3 ms; every plateau sample is within 1 % of the peak.
    let at = |t: f64| sig.iter().find(|p| (p.0 - t).abs() < 1e-9).unwrap().1;
    assert!((at(8e-3) - bar.z).abs() < 0.01 * bar.z, "tension {}, Z v0 {}", at(8e-3), bar.z);
    assert!((at(3e-3) + bar.z).abs() < 0.01 * bar.z, "compression {}", at(3e-3));
    assert!(m.plateau < 0.01, "{m:?}");
}

/// `bar_impact.toml`: a bar at `v0` hits a fixed (bonded) wall at `t = 0`. Characteristics: the
/// wall stops the bar behind a compression front, `sigma = -Z v0`; the front frees at the free
/// end at `L / c` and comes back as an unloading wave (`v = -v0`, `sigma = 0`) reaching the wall at
/// `2 L / c`, which then holds the bar in tension `+Z v0` until `4 L / c`.
#[test]
fn bar_impact_wall_stress_is_rho_c_v0() {
    let (s, names, rows) = run(&case("bar_impact.toml"), "impact", &[]);
    assert_eq!(s["complete"], true);
    let (z, c, l) = (4e5, 200.0, 1.0);
    let wall = |t: f64| if t <= 0.0 { 0.0 } else if t < 2.0 * l / c { -z } else { z };
    let m = compare(&series(&names, &rows, "sigma_wall"), 15e-3, wall).unwrap();
    // Until the unloading wave returns: every sample 0.25 ms from the impact within 1 %.
    let first = compare(&series(&names, &rows, "sigma_wall"), 9.5e-3, wall).unwrap();
    let vmid = |t: f64| {
        let p = t * c / l; // time in units of L / c
        if p < 0.5 { 1.0 } else if p < 1.5 { 0.0 } else if p < 2.5 { -1.0 } else { 0.0 }
    };
    let v = compare(&series(&names, &rows, "v_mid"), 15e-3, vmid).unwrap();
    println!("bar_impact: L1 sigma_wall {:.4}, v_mid {:.4}; wall plateau {:.2e}", m.l1, v.l1, m.plateau);
    assert!(m.l1 < 0.03 && v.l1 < 0.05, "{m:?} {v:?}");
    assert!(first.plateau < 0.01, "{first:?}");
}

/// The largest left-going wave at `x = L/2`, `|sigma + Z v| / 2` (a right-going wave has
/// `sigma = -Z v`), over the whole run, relative to the incident amplitude: what the far end sent
/// back. The exact solution has none at all (the pushed end sends right-going waves only, and
/// nothing comes back from an absorbing end); the scheme's own dispersive tail of the incident
/// pulse is right-going and does not count.
fn reflection(names: &[String], rows: &[Vec<f64>], z: f64, incident: f64) -> f64 {
    let s = series(names, rows, "sigma_mid");
    let v = series(names, rows, "v_mid");
    s.iter().zip(v.iter()).map(|(a, b)| (0.5 * (a.1 + z * b.1)).abs()).fold(0.0, f64::max) / incident
}

/// `bar_absorbing.toml`: the pulse leaves through the absorbing end; the exact answer is no
/// reflection at all. Checked below 1 % of the incident amplitude on the shipped case and on
/// unseen ones: another Courant number, another length and material, a Ricker traction load.
#[test]
fn bar_absorbing_end_reflects_below_one_percent() {
    let (s, names, rows) = run(&case("bar_absorbing.toml"), "abs", &[]);
    assert_eq!(s["complete"], true);
    let bar = Bar::paper(1e-3, 0.0);
    // The incident pulse is past x = L/2 at 3.5 ms; 0.5 ms more for the scheme's own tail.
    let r = reflection(&names, &rows, bar.z, bar.z);
    let leaving = compare(&series(&names, &rows, "sigma_L"), 12e-3, |t| bar.stress(1.0, t)).unwrap();
    println!("bar_absorbing: reflection {r:.2e} of the incident amplitude; L1 of sigma_L {:.4}", leaving.l1);
    assert!(r < 0.01, "reflection {r}");
    // The stress of the particle on the absorbing face: the pulse (20 steps long) passing with
    // its fronts smeared over a few steps (measured L1 0.10).
    assert!(leaving.l1 < 0.15, "{leaving:?}");
    // Courant number 0.5 and 0.25.
    for (dt, tag) in [("time.dt=2.5e-5", "abs-c05"), ("time.dt=1.25e-5", "abs-c025")] {
        let (_, n, rws) = run(&case("bar_absorbing.toml"), tag, &[dt]);
        let r = reflection(&n, &rws, bar.z, bar.z);
        println!("bar_absorbing with {dt}: reflection {r:.2e}");
        assert!(r < 0.01, "{dt}: reflection {r}");
    }
    // Another bar: 3 m, E = 2e8 Pa, rho = 7800 kg/m3 (c = 160 m/s), 301 particles.
    let (_, n, rws) = run(
        &case("bar_absorbing.toml"),
        "abs-steel",
        &["geometry.length=3.0", "geometry.particles=301", "material.young=2e8", "material.density=7800.0", "time.end=30e-3", "time.dt=5e-5"],
    );
    let z = (7800.0f64 * 2e8).sqrt();
    let r = reflection(&n, &rws, z, z);
    println!("bar_absorbing, 3 m steel-like bar: reflection {r:.2e}");
    assert!(r < 0.01, "reflection {r}");
    // A Ricker pressure wavelet (1 kHz, peak 1e5 Pa at 2 ms) on the free end: it passes
    // x = L/2 by about 5.5 ms; a reflection would be back there at 9.5 ms.
    let text = format!(
        "{BAR}[[boundary]]\nface = \"x-\"\ntype = \"traction\"\nnormal = -1.0e5\n\
         time = {{ shape = \"ricker\", frequency = 1000.0, delay = 2.0e-3 }}\n\
         [[boundary]]\nface = \"x+\"\ntype = \"absorbing\"\n\
         [[probe]]\nname = \"sigma_mid\"\nfield = \"sigma\"\nx = 0.5\n\
         [[probe]]\nname = \"v_mid\"\nfield = \"v\"\nx = 0.5\n"
    )
    .replace("end = 4.0e-3", "end = 12.0e-3");
    let dir = std::env::temp_dir().join(format!("tsph-bnd-{}-ricker", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("ricker.toml");
    std::fs::write(&file, text).unwrap();
    let (_, n, rws) = run(&file, "abs-ricker", &[]);
    let peak = series(&n, &rws, "sigma_mid").iter().map(|p| p.1.abs()).fold(0.0, f64::max);
    let r = reflection(&n, &rws, 4e5, 1e5);
    println!("bar_absorbing, Ricker traction: incident peak {peak:.4e} Pa, reflection {r:.2e}");
    assert!((peak - 1e5).abs() < 0.05e5, "incident peak {peak}");
    assert!(r < 0.01, "reflection {r}");
    // The measure sees a reflection: the same wavelet on a free far end comes back whole.
    let free = std::fs::read_to_string(&file).unwrap().replace("type = \"absorbing\"", "type = \"free\"");
    std::fs::write(&file, free).unwrap();
    let (_, n, rws) = run(&file, "abs-ricker-free", &[]);
    let r = reflection(&n, &rws, 4e5, 1e5);
    assert!(r > 0.9, "free end: reflection {r}");
    let _ = std::fs::remove_dir_all(&dir);
}

/// The absorbing condition in 2D at normal incidence: `plane_wave_2d.toml` with its bottom
/// absorbing instead of fixed. The P wave going down has `syy = +Z_p vy`; an up-going reflection
/// would show as `(syy - Z_p vy) / 2` at mid-height. Exact answer: none.
#[test]
fn absorbing_bottom_of_the_plane_wave_reflects_below_one_percent() {
    let text = std::fs::read_to_string(case("plane_wave_2d.toml")).unwrap().replace(
        "type = \"fixed\"          # vx = vy = 0",
        "type = \"absorbing\"",
    ) + "[[probe]]\nname = \"syy_mid\"\nfield = \"syy\"\nx = 0.25\ny = 0.5\n";
    assert!(text.contains("absorbing"));
    let dir = std::env::temp_dir().join(format!("tsph-bnd-{}-pwabs", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("pw_abs.toml");
    std::fs::write(&file, text).unwrap();
    let (_, names, rows) = run(&file, "pw-abs", &[]);
    let _ = std::fs::remove_dir_all(&dir);
    let z = (2000.0 * p_modulus(8e7, 0.3)).sqrt();
    let s = series(&names, &rows, "syy_mid");
    let v = series(&names, &rows, "vy_mid");
    let up = s.iter().zip(v.iter()).map(|(a, b)| (0.5 * (a.1 - z * b.1)).abs()).fold(0.0, f64::max) / z;
    let down = s.iter().zip(v.iter()).map(|(a, b)| (0.5 * (a.1 + z * b.1)).abs()).fold(0.0, f64::max) / z;
    println!("plane wave, absorbing bottom: up-going (reflected) {up:.2e}, down-going (incident) {down:.3} of rho c_p v0");
    assert!(down > 0.9, "incident {down}");
    assert!(up < 0.01, "reflection {up}");
}

/// Unseen bars for the free-end and impact examples: 2 m, `E = 2e8` Pa, `rho = 7800` kg/m^3
/// (`c` = 160 m/s), 161 particles, Courant number 0.8. The probes of the files stay at
/// x = 0.5 m (free end: `sigma_mid`) and x = 1 m (impact: `sigma_wall`, now inside the bar).
#[test]
fn free_end_and_impact_on_another_bar() {
    let (rho, e, l): (f64, f64, f64) = (7800.0, 2e8, 2.0);
    let (c, z) = ((e / rho).sqrt(), (rho * e).sqrt());
    let dt = 0.8 * (l / 160.0) / c;
    let dt_set = format!("time.dt={dt:e}");
    let common = ["geometry.length=2.0", "geometry.particles=161", "material.young=2e8", "material.density=7800.0"];
    // Free end: the pulse is back at x = 0.5 m as tension after (2 L - 0.5) / c.
    let end = format!("time.end={:e}", (2.0 * l - 0.5) / c + 2e-3);
    let mut set: Vec<&str> = common.to_vec();
    set.push(&dt_set);
    set.push(&end);
    let bar = Bar { length: l, c, z, v0: 1.0, duration: 1e-3, r: 1.0 };
    let mut mono = set.clone();
    mono.push("scheme.limiter=monotone");
    let (_, names, rows) = run(&case("bar_free_end.toml"), "free-steel", &mono);
    let m = compare(&series(&names, &rows, "sigma_mid"), f64::INFINITY, |t| bar.stress(0.5, t)).unwrap();
    println!("free end, 2 m bar, monotone: L1 {:.4}, plateau {:.2e}", m.l1, m.plateau);
    // A 16-step pulse whose fronts `monotone` spreads over a few steps at C = 0.8 (measured L1
    // 0.098); the plateaus, tension included, are exact to 1 %.
    assert!(m.l1 < 0.15 && m.plateau < 0.01, "{m:?}");
    // The default scheme (`smooth`) as the file has it, after 280 spacings of travel: no
    // overshoot, the plateaus exact (measured L1 0.064, plateau error 2e-15; the first-round
    // `smooth`, without the Courant-number superbee at its jumps, 0.155 and 0.073).
    let (_, names, rows) = run(&case("bar_free_end.toml"), "free-steel-default", &set);
    let m = compare(&series(&names, &rows, "sigma_mid"), f64::INFINITY, |t| bar.stress(0.5, t)).unwrap();
    println!("free end, 2 m bar, default: L1 {:.4}, plateau {:.2e}", m.l1, m.plateau);
    assert!(m.l1 < 0.1 && m.plateau < 0.01 && m.overshoot < 0.005, "{m:?}");
    // Impact: at x = 1 m the compression -Z v0 holds from (L - x) / c until the unloading wave
    // from the free end arrives at (L + x) / c; compared up to 2 L / c.
    let end = format!("time.end={:e}", 2.0 * l / c);
    let mut set: Vec<&str> = common.to_vec();
    set.push(&dt_set);
    set.push(&end);
    let x = 1.0;
    let exact = |t: f64| if t > (l - x) / c && t < (l + x) / c { -z } else { 0.0 };
    let mut mono = set.clone();
    mono.push("scheme.limiter=monotone");
    let (_, names, rows) = run(&case("bar_impact.toml"), "impact-steel", &mono);
    let m = compare(&series(&names, &rows, "sigma_wall"), 2.0 * l / c, exact).unwrap();
    println!("impact, 2 m bar, stress at x = 1 m, monotone: L1 {:.4}, plateau {:.2e}", m.l1, m.plateau);
    assert!(m.l1 < 0.15 && m.plateau < 0.01, "{m:?}");
    // The default scheme (measured L1 0.0033, plateau error 1e-15, no overshoot; the first-round
    // `smooth` 0.0119 and 0.056: the unloading front arrived with a smooth foot).
    let (_, names, rows) = run(&case("bar_impact.toml"), "impact-steel-default", &set);
    let m = compare(&series(&names, &rows, "sigma_wall"), 2.0 * l / c, exact).unwrap();
    println!("impact, 2 m bar, stress at x = 1 m, default: L1 {:.4}, plateau {:.2e}", m.l1, m.plateau);
    assert!(m.l1 < 0.15 && m.plateau < 0.01 && m.overshoot < 0.005, "{m:?}");
}
