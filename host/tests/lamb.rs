//! Lamb's problem (`host/cases/lamb_2d.toml`): a vertical line load with a Ricker wavelet in time
//! on the free surface of an elastic half-space, in plane strain. The vertical surface velocity
//! at two distances is compared with the exact solution computed here from the physics: Lamb's
//! (1904) line-load problem solved by the Cagniard-de Hoop method, convolved numerically with the
//! load's time function.
//!
//! The exact solution. Half-space `z > 0` (z down, depth), surface `z = 0`, a line force
//! `F(t)` per unit thickness pushing down (+z) at `x = 0`. Slownesses `a = 1/c_p`, `b = 1/c_s`,
//! `alpha = sqrt(a^2 - p^2)`, `beta = sqrt(b^2 - p^2)`, the Rayleigh function
//! `R(p) = (b^2 - 2 p^2)^2 + 4 p^2 alpha beta`. With displacement potentials and the boundary
//! conditions `sigma_zz = -F(t) delta(x)`, `sigma_xz = 0` at `z = 0`, the transformed vertical
//! surface displacement is `u_z(x, s) = F(s) b^2 / (2 pi i mu) int alpha / R(p) exp(-s p x) dp`
//! along the imaginary p axis; deformed onto the Cagniard path `p = t / x` (here the real axis
//! `p > a`, around the branch cut) it is the convolution `u_z = F * G` with the Green's function
//!
//! `G(x, t) = b^2 / (pi mu x) Im[alpha / R](t / x + i0)` for `t > x / c_p`, 0 before.
//!
//! `G` starts at the P arrival `x / c_p`, has a kink at the S arrival `x / c_s`, and a pole at the
//! Rayleigh arrival `x / c_R` (the real root of `R` beyond `b`): there
//! `G ~ K / (t - x / c_R)` with `K = -b^2 sqrt(p_R^2 - a^2) / (pi mu R'(p_R))` (`R` written for
//! `p > b`), independent of `x`: the Rayleigh wave of a line load does not spread. The velocity
//! `v_z = F' * G` is computed as `F' * (G - K / (t - t_R))` (a bounded integrand, trapezoidal
//! rule) plus `K pi H[F'](t - t_R)`, the Hilbert transform of `F'`, as a principal-value integral
//! `K int_0^inf (F'(u - s) - F'(u + s)) / s ds`. The loaded strip's width (two particles and their
//! mirror images) is accounted for by averaging over it (Gauss-Legendre).
//!
//! A check of `G` itself (sign and factor): integrated over the whole surface, the response to
//! an impulse is that of a uniform pressure, the 1D plane P wave: `int G dx = 1 / (rho c_p)`,
//! i.e. `(2 b^4 / pi) int_a^inf Im[alpha / R](p) / p dp = a` (`lamb_green_function_has_the_plane_wave_mean`).
//!
//! The code's conventions: stress is tension positive, the `y+` face (the surface, `y = height`)
//! has the outward normal `+y`, so `normal = -2e5` Pa is a pressure pushing down; `vy` is positive
//! upwards, so `vy = -v_z`. The load acts on the axis of symmetry `x = 0` (face `x-`, symmetry:
//! `vx = 0`, `sxy = 0`), so the block `x >= 0` is half of the symmetric problem, and the force of
//! the whole line load per unit thickness is the traction times the loaded width, the particles'
//! shares of the face and their mirror images: `2e5 Pa x 3 dx = 3e4 N/m`.

use std::f64::consts::PI;
use std::path::{Path, PathBuf};
use std::process::Command;

fn case(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("cases").join(name)
}

/// Runs `file` (with `--set` overrides); returns the summary and the history columns by name.
fn run(file: &Path, tag: &str, set: &[&str]) -> (serde_json::Value, Vec<String>, Vec<Vec<f64>>) {
    // One folder per call: the tests run in parallel.
    static CALLS: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);
    let n = CALLS.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    let out = std::env::temp_dir().join(format!("tsph-lamb-{}-{tag}-{n}", std::process::id()));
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

fn column(names: &[String], rows: &[Vec<f64>], name: &str) -> Vec<f64> {
    let k = names.iter().position(|n| n == name).unwrap_or_else(|| panic!("no column {name}"));
    rows.iter().map(|r| r[k]).collect()
}

/// Lamb's line-load problem for one material (plane strain).
struct Lamb {
    /// Shear modulus [Pa].
    mu: f64,
    /// Slownesses 1/c_p, 1/c_s, 1/c_R [s/m].
    a: f64,
    b: f64,
    p_r: f64,
    /// Coefficient of the Rayleigh pole of `Im[alpha / R]`: `c / (p - p_R)`.
    c_pole: f64,
}

impl Lamb {
    fn new(density: f64, young: f64, poisson: f64) -> Self {
        let mu = young / (2.0 * (1.0 + poisson));
        let lambda = young * poisson / ((1.0 + poisson) * (1.0 - 2.0 * poisson));
        let a = (density / (lambda + 2.0 * mu)).sqrt();
        let b = (density / mu).sqrt();
        let mut l = Lamb { mu, a, b, p_r: 0.0, c_pole: 0.0 };
        // The Rayleigh root: R_r(b) = b^4 > 0, R_r(p) -> 2 p^2 (a^2 - b^2) < 0 for large p.
        let (mut lo, mut hi) = (b, 2.0 * b);
        for _ in 0..200 {
            let m = 0.5 * (lo + hi);
            if l.rayleigh(m) > 0.0 {
                lo = m
            } else {
                hi = m
            }
        }
        l.p_r = 0.5 * (lo + hi);
        let h = 1e-6 * l.p_r;
        let slope = (l.rayleigh(l.p_r + h) - l.rayleigh(l.p_r - h)) / (2.0 * h);
        l.c_pole = -(l.p_r * l.p_r - a * a).sqrt() / slope;
        l
    }

    /// `R(p)` for real `p > b` (on the Cagniard path both radicals are imaginary there).
    fn rayleigh(&self, p: f64) -> f64 {
        let (a, b) = (self.a, self.b);
        (b * b - 2.0 * p * p).powi(2) - 4.0 * p * p * (p * p - a * a).sqrt() * (p * p - b * b).sqrt()
    }

    /// `Im[alpha / R](p + i0)` for real `p`; on the upper side of the cut `alpha = -i sqrt(p^2 - a^2)`.
    fn im_g(&self, p: f64) -> f64 {
        let (a, b) = (self.a, self.b);
        if p <= a {
            0.0
        } else if p < b {
            let al = (p * p - a * a).sqrt();
            let d = (b * b - 2.0 * p * p).powi(2);
            let e = 4.0 * p * p * al * (b * b - p * p).sqrt();
            -al * d / (d * d + e * e)
        } else {
            -(p * p - a * a).sqrt() / self.rayleigh(p)
        }
    }

    /// `G(x, t)`: downward surface displacement per unit impulse of the line force [m / (N s / m)].
    fn green(&self, x: f64, t: f64) -> f64 {
        self.b * self.b / (PI * self.mu * x) * self.im_g(t / x)
    }

    /// `K` of the pole `G ~ K / (t - t_R)`.
    fn k_pole(&self) -> f64 {
        self.b * self.b * self.c_pole / (PI * self.mu)
    }

    /// Downward vertical surface velocity at distance `x > 0` at time `t` for the line force
    /// `F(t)` whose derivative is `fd`, nonzero only for `|t - t0| < w`.
    fn velocity(&self, x: f64, t: f64, fd: &dyn Fn(f64) -> f64, t0: f64, w: f64) -> f64 {
        let n = 4000;
        let (tr, k) = (x * self.p_r, self.k_pole());
        // Regular part: int F'(t - tau) (G(tau) - K / (tau - t_R)) dtau, tau in t - t0 +- w.
        let (lo, hi) = (t - t0 - w, t - t0 + w);
        let h = (hi - lo) / n as f64;
        let reg = |tau: f64| {
            let g = if tau > self.a * x { self.green(x, tau) } else { 0.0 };
            g - k / (tau - tr)
        };
        let mut sum = 0.0;
        for i in 0..=n {
            let tau = lo + h * i as f64;
            // Next to the pole the difference is bounded but cancels: take the neighbours' mean.
            let r = if (tau - tr).abs() < 1e-3 * h {
                0.5 * (reg(tau - 0.5 * h) + reg(tau + 0.5 * h))
            } else {
                reg(tau)
            };
            let wgt = if i == 0 || i == n { 0.5 } else { 1.0 };
            sum += wgt * fd(t - tau) * r;
        }
        let regular = sum * h;
        // Pole: K PV int F'(t - tau) / (tau - t_R) dtau = K int_0^inf (F'(u - s) - F'(u + s)) / s ds.
        let u = t - tr;
        let top = (u - t0).abs() + w;
        let hs = top / n as f64;
        let mut pv = 0.0;
        for i in 0..n {
            let s = hs * (i as f64 + 0.5);
            pv += (fd(u - s) - fd(u + s)) / s;
        }
        regular + k * pv * hs
    }

    /// The velocity for a uniform load over the strip `|x'| < width / 2` (total force `F`).
    fn strip_velocity(&self, x: f64, width: f64, t: f64, fd: &dyn Fn(f64) -> f64, t0: f64, w: f64) -> f64 {
        // 4-point Gauss-Legendre on [-1, 1].
        const G: [(f64, f64); 4] = [
            (-0.861_136_311_594_052_6, 0.347_854_845_137_453_9),
            (-0.339_981_043_584_856_3, 0.652_145_154_862_546_1),
            (0.339_981_043_584_856_3, 0.652_145_154_862_546_1),
            (0.861_136_311_594_052_6, 0.347_854_845_137_453_9),
        ];
        G.iter().map(|(g, wg)| 0.5 * wg * self.velocity(x - 0.5 * width * g, t, fd, t0, w)).sum()
    }
}

/// Ricker wavelet `(1 - 2 A) exp(-A)`, `A = (pi f (t - t0))^2`, and its derivative.
fn ricker_derivative(f: f64, t0: f64) -> impl Fn(f64) -> f64 {
    move |t: f64| {
        let s = t - t0;
        let a = (PI * f * s).powi(2);
        let ad = 2.0 * (PI * f).powi(2) * s;
        ad * (2.0 * a - 3.0) * (-a).exp()
    }
}

/// The lag [s] of `sim` behind `exact` (both sampled every `dt` from 0) over the samples
/// `window`: the maximum of the cross-correlation, refined by a parabola through three lags.
fn lag(sim: &[f64], exact: &[f64], dt: f64, window: (f64, f64), max_lag: f64) -> f64 {
    let (i0, i1) = ((window.0 / dt).round() as i64, (window.1 / dt).round() as i64);
    let kmax = (max_lag / dt).round() as i64;
    let corr = |k: i64| -> f64 {
        (i0..=i1)
            .map(|i| {
                let j = i + k;
                let s = if j >= 0 && (j as usize) < sim.len() { sim[j as usize] } else { 0.0 };
                s * exact[i as usize]
            })
            .sum()
    };
    let (mut best, mut kb) = (f64::MIN, 0);
    for k in -kmax..=kmax {
        let c = corr(k);
        if c > best {
            best = c;
            kb = k;
        }
    }
    let (cm, c0, cp) = (corr(kb - 1), best, corr(kb + 1));
    let den = cm - 2.0 * c0 + cp;
    let frac = if den < 0.0 { 0.5 * (cm - cp) / den } else { 0.0 };
    (kb as f64 + frac) * dt
}

/// The time [s] at which `|v|` first reaches half its largest value over the samples `window`
/// (linear between samples): the onset of the wave in that window.
fn onset(v: &[f64], dt: f64, window: (f64, f64)) -> f64 {
    let (i0, i1) = ((window.0 / dt).round() as usize, ((window.1 / dt).round() as usize).min(v.len() - 1));
    let half = 0.5 * v[i0..=i1].iter().fold(0.0f64, |m, x| m.max(x.abs()));
    let i = (i0.max(1)..=i1).find(|&i| v[i].abs() >= half).unwrap();
    let (a, b) = (v[i - 1].abs(), v[i].abs());
    (i as f64 - 1.0 + (half - a) / (b - a)) * dt
}

/// Largest `|v|` over the samples in `window`, and its time (parabola through three samples).
fn peak(v: &[f64], dt: f64, window: (f64, f64)) -> (f64, f64) {
    let (i0, i1) = ((window.0 / dt).round() as usize, ((window.1 / dt).round() as usize).min(v.len() - 2));
    let i = (i0..=i1).max_by(|&p, &q| v[p].abs().total_cmp(&v[q].abs())).unwrap();
    let (ym, y0, yp) = (v[i - 1].abs(), v[i].abs(), v[i + 1].abs());
    let den = ym - 2.0 * y0 + yp;
    let frac = if den < 0.0 { 0.5 * (ym - yp) / den } else { 0.0 };
    (v[i].signum() * (y0 - 0.25 * (ym - yp) * frac), (i as f64 + frac) * dt)
}

#[test]
fn lamb_green_function_has_the_plane_wave_mean() {
    // (2 b^4 / pi) int_a^inf Im[alpha / R](p) / p dp = a; the pole's principal value is taken by
    // subtracting c / (p_R (p - p_R)) and adding its integral analytically; beyond P_max the
    // integrand is 1 / (2 p^2 (b^2 - a^2)).
    let l = Lamb::new(2000.0, 5e7, 0.25);
    let (a, b, pr, c) = (l.a, l.b, l.p_r, l.c_pole);
    let f = |p: f64| {
        let d = p - pr;
        if d.abs() < 1e-9 * pr {
            0.0
        } else {
            l.im_g(p) / p - c / (pr * d)
        }
    };
    let mut sum = 0.0;
    // [a, b]: p = a + (b - a)(1 - cos th) / 2 (dense at both ends, where the radicals vanish).
    let n = 200_000;
    for i in 0..n {
        let th = PI * (i as f64 + 0.5) / n as f64;
        let p = a + (b - a) * 0.5 * (1.0 - th.cos());
        sum += f(p) * (b - a) * 0.5 * th.sin() * PI / n as f64;
    }
    // [b, 4 b]: p = b + 3 b s^2 (dense at b).
    for i in 0..n {
        let s = (i as f64 + 0.5) / n as f64;
        let p = b + 3.0 * b * s * s;
        sum += f(p) * 6.0 * b * s / n as f64;
    }
    // [4 b, P_max]: in ln p.
    let pmax = 4000.0 * b;
    let (l0, l1) = ((4.0 * b).ln(), pmax.ln());
    for i in 0..n {
        let p = (l0 + (l1 - l0) * (i as f64 + 0.5) / n as f64).exp();
        sum += f(p) * p * (l1 - l0) / n as f64;
    }
    sum += c / pr * ((pmax - pr) / (pr - a)).ln() + 1.0 / (2.0 * pmax * (b * b - a * a));
    let mean = 2.0 * b.powi(4) / PI * sum;
    println!("Lamb: c_R / c_s = {:.6}, (2 b^4 / pi) int Im g / p dp = {mean:.6e}, a = {a:.6e}", b / pr);
    // The Rayleigh speed for Poisson's ratio 1/4 is 0.919402 c_s (the root of a cubic in closed form).
    assert!((b / pr - 0.919_402).abs() < 2e-6, "{}", b / pr);
    assert!((mean / a - 1.0).abs() < 1e-4, "{mean} vs {a}");
}

/// The measures of one distance.
struct Trace {
    x: f64,
    p_lag: f64,
    r_lag: f64,
    r_ratio: f64,
    r_peak_exact: (f64, f64),
    r_peak_sim: (f64, f64),
}

/// A receiver's distance [m], simulated and exact `vy` [m/s] at the history's times.
type Traces = (f64, Vec<f64>, Vec<f64>);

/// Runs `lamb_2d.toml` refined `k` times (dx / k, dt / k, the same loaded width in particles and
/// the same force: traction x k), with `set` overrides; returns the measures at 3 m and 6 m and
/// the traces (t, simulated, exact).
fn lamb(k: usize, material: (f64, f64, f64), set: &[&str]) -> (Vec<Trace>, Vec<f64>, Vec<Traces>) {
    // The case's data (host/cases/lamb_2d.toml); the material (density, Young's modulus,
    // Poisson's ratio) must be the case's or `set`'s.
    let (density, young, poisson) = material;
    let (freq, t0) = (50.0, 0.03);
    let dx = 0.05 / k as f64;
    let width = 3.0 * dx; // the loaded particles' shares of the face and their mirror images
    let traction = 2e5 * k as f64;
    let force = traction * width; // N per metre of thickness: 3e4 N/m
    let l = Lamb::new(density, young, poisson);
    let (cp, cs, cr) = (1.0 / l.a, 1.0 / l.b, 1.0 / l.p_r);

    let text = std::fs::read_to_string(case("lamb_2d.toml")).unwrap();
    let file = if k == 1 {
        case("lamb_2d.toml")
    } else {
        let mut t = text.clone();
        for (from, to) in [
            ("nx = 201", format!("nx = {}", 200 * k + 1)),
            ("ny = 129", format!("ny = {}", 128 * k + 1)),
            ("normal = -2.0e5", format!("normal = {:e}", -traction)),
            ("range = [0.0, 0.075]", format!("range = [0.0, {:e}]", 1.5 * dx)),
            ("dt = 1.0e-4", format!("dt = {:e}", 1e-4 / k as f64)),
        ] {
            assert!(t.contains(from), "{from}");
            t = t.replace(from, &to);
        }
        let dir = std::env::temp_dir().join(format!("tsph-lamb-{}-k{k}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let f = dir.join("lamb_2d.toml");
        std::fs::write(&f, t).unwrap();
        f
    };
    let (s, names, rows) = run(&file, &format!("lamb-k{k}"), set);
    assert_eq!(s["complete"], true);
    let dt = s["dt"].as_f64().unwrap();
    println!("Lamb, refinement {k} {set:?}: {} real particles, dt {dt:e} s, {:.1} s", s["n_real"], s["wall_seconds"].as_f64().unwrap());
    let t: Vec<f64> = rows.iter().map(|r| r[0]).collect();
    // The force probe: the x >= 0 half of the line load, traction x share of the face.
    let load = column(&names, &rows, "load");
    let i0 = (t0 / dt).round() as usize;
    assert!((load[i0] + 0.5 * force).abs() < 1e-9 * force, "half load at the peak {}", load[i0]);

    let fd = ricker_derivative(freq, t0);
    let fd = move |t: f64| force * fd(t);
    let w = 3.0 / freq;
    let mut traces = Vec::new();
    let mut plots = Vec::new();
    for (x, probe) in [(3.0, "vy_3m"), (6.0, "vy_6m")] {
        let sim = column(&names, &rows, probe);
        // vy is upwards, the exact v_z downwards.
        let exact: Vec<f64> = t.iter().map(|&ti| -l.strip_velocity(x, width, ti, &fd, t0, w)).collect();
        let (tp, ts, tr) = (x / cp, x / cs, x / cr);
        // P: from a period and a half before the wavelet's centre to a period before the
        // Rayleigh wave's (the body-wave part; the P wave is 1 to 2 % of the Rayleigh wave).
        // Rayleigh: the lag of the cross-correlation.
        let pw = (t0 + tp - 1.5 / freq, t0 + tr - 1.0 / freq);
        // Rayleigh (with the S wave, which arrives (1/c_s - 1/c_R) x ahead of it, within the
        // wavelet's period here): a period either side.
        let rw = (t0 + tr - 1.0 / freq, t0 + tr + 1.0 / freq);
        // The P wave's arrival: its half-amplitude onset. (A cross-correlation over its window
        // is dominated at 3 m by the leading tail of the 50 times larger Rayleigh wave.)
        let p_lag = onset(&sim, dt, pw) - onset(&exact, dt, pw);
        let r_lag = lag(&sim, &exact, dt, rw, 0.25 / freq);
        let (pe, ps) = (peak(&exact, dt, rw), peak(&sim, dt, rw));
        // Relative L2 difference of the traces up to the end of the Rayleigh window.
        let n = ((rw.1 / dt).round() as usize).min(sim.len());
        let l2 = (sim[..n].iter().zip(&exact[..n]).map(|(a, b)| (a - b).powi(2)).sum::<f64>()
            / exact[..n].iter().map(|b| b * b).sum::<f64>())
        .sqrt();
        println!(
            "Lamb x = {x} m: P travel time {:.3} ms, lag {:+.3} ms ({:+.2} %); S {:.3} ms; Rayleigh {:.3} ms, lag {:+.3} ms ({:+.2} %); \
             Rayleigh peak exact {:.5} m/s at {:.2} ms, simulated {:.5} m/s at {:.2} ms, ratio {:.4}; L2 {:.3}",
            tp * 1e3,
            p_lag * 1e3,
            100.0 * p_lag / tp,
            ts * 1e3,
            tr * 1e3,
            r_lag * 1e3,
            100.0 * r_lag / tr,
            pe.0,
            pe.1 * 1e3,
            ps.0,
            ps.1 * 1e3,
            ps.0 / pe.0,
            l2
        );
        traces.push(Trace { x, p_lag, r_lag, r_ratio: ps.0 / pe.0, r_peak_exact: pe, r_peak_sim: ps });
        plots.push((x, sim, exact));
    }
    (traces, t, plots)
}

/// Arrival times within 3 % of the travel times, the Rayleigh peak within 10 % (same sign).
fn check(traces: &[Trace], cp: f64, cr: f64) {
    for tr in traces {
        let x = tr.x;
        assert!(tr.p_lag.abs() < 0.03 * x / cp, "x = {x}: P lag {}", tr.p_lag);
        assert!(tr.r_lag.abs() < 0.03 * x / cr, "x = {x}: Rayleigh lag {}", tr.r_lag);
        assert!(
            (tr.r_ratio - 1.0).abs() < 0.1,
            "x = {x}: Rayleigh peak {:?} vs exact {:?}",
            tr.r_peak_sim,
            tr.r_peak_exact
        );
    }
}

/// `lamb_2d.toml` as shipped (dx = 5 cm, 40 particles per S wavelength at the wavelet's peak
/// frequency, Courant number 0.35, the default scheme). With `TSPH_LAMB_SVG=PATH` it writes the
/// figure of both traces (docs/lamb_2d.svg).
#[test]
fn lamb_2d_surface_velocity_matches_the_exact_solution() {
    let material = (2000.0, 5e7, 0.25);
    let (traces, t, plots) = lamb(1, material, &[]);
    if let Ok(path) = std::env::var("TSPH_LAMB_SVG") {
        figure(&path, &t, &plots);
    }
    let l = Lamb::new(material.0, material.1, material.2);
    check(&traces, 1.0 / l.a, 1.0 / l.p_r);
}

/// An unseen case: Poisson's ratio 1/3 (c_p = 2 c_s), another density and modulus.
#[test]
fn lamb_2d_another_material() {
    let material = (2700.0, 6e7, 1.0 / 3.0);
    let set = ["material.density=2700.0", "material.young=6e7", "material.poisson=0.3333333333333333"];
    let (traces, _, _) = lamb(1, material, &set);
    let l = Lamb::new(material.0, material.1, material.2);
    check(&traces, 1.0 / l.a, 1.0 / l.p_r);
}

/// By hand: `TSPH_LAMB_REFINE=2` (dx / 2, dt / 2; about 100 k particles, a few minutes) and/or
/// `TSPH_LAMB_SET="scheme.limiter=none"` (comma-separated overrides);
/// `cargo test --release -p tsph-host --test lamb -- --ignored --nocapture`.
#[test]
#[ignore]
fn lamb_2d_by_hand() {
    let k = std::env::var("TSPH_LAMB_REFINE").ok().and_then(|v| v.parse().ok()).unwrap_or(2);
    let set = std::env::var("TSPH_LAMB_SET").unwrap_or_default();
    let set: Vec<&str> = set.split(',').filter(|s| !s.is_empty()).collect();
    let material = (2000.0, 5e7, 0.25);
    let (traces, t, plots) = lamb(k, material, &set);
    if let Ok(path) = std::env::var("TSPH_LAMB_SVG") {
        figure(&path, &t, &plots);
    }
    let l = Lamb::new(material.0, material.1, material.2);
    check(&traces, 1.0 / l.a, 1.0 / l.p_r);
}

fn figure(path: &str, t: &[f64], plots: &[Traces]) {
    use tsph_host::svg::{Plot, Series};
    let mut series = Vec::new();
    for ((x, sim, exact), colors) in plots.iter().zip([("#1f77b4", "black"), ("#d62728", "#555")]) {
        series.push(Series {
            label: format!("TSPH, x = {x} m"),
            color: colors.0,
            dashed: false,
            points: t.iter().zip(sim).map(|(a, b)| (a * 1e3, *b)).collect(),
        });
        series.push(Series {
            label: format!("exact (Lamb), x = {x} m"),
            color: colors.1,
            dashed: true,
            points: t.iter().zip(exact).map(|(a, b)| (a * 1e3, *b)).collect(),
        });
    }
    let plot = Plot {
        title: "Lamb's problem: vertical surface velocity, Ricker line load (50 Hz)".into(),
        xlabel: "t [ms]".into(),
        ylabel: "vy [m/s] (upwards)".into(),
        series,
        log_x: false,
        log_y: false,
    };
    std::fs::write(path, plot.to_svg()).unwrap();
    println!("wrote {path}");
}
