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

use crate::common;

use common::{case, column, run_history as run};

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
    // A pick on the window's first sample would measure the window, not the arrival.
    assert!(v[i0].abs() < half, "the signal is above half its window maximum at the window's start ({:.4} s)", window.0);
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
/// the traces (t, simulated, exact), and the run's history (for the buried receivers).
fn lamb(k: usize, material: (f64, f64, f64), set: &[&str]) -> (Vec<Trace>, Vec<f64>, Vec<Traces>, Record) {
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
    (traces, t, plots, Record { names, rows, dt, width, force })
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
    lamb_checked(1, &[]);
}

/// Runs `lamb_2d` refined `k` times with the overrides `set` (the shipped material) and checks
/// the surface and buried receivers against the exact solutions; `TSPH_LAMB_SVG=PATH` and
/// `TSPH_LAMB_BURIED_SVG=PATH` write the figures.
fn lamb_checked(k: usize, set: &[&str]) {
    let material = (2000.0, 5e7, 0.25);
    let (traces, t, plots, record) = lamb(k, material, set);
    if let Ok(path) = std::env::var("TSPH_LAMB_SVG") {
        figure(&path, &t, &plots);
    }
    let l = Lamb::new(material.0, material.1, material.2);
    check(&traces, 1.0 / l.a, 1.0 / l.p_r);
    let (buried, plots) = buried(&l, &record);
    if let Ok(path) = std::env::var("TSPH_LAMB_BURIED_SVG") {
        buried_figure(&path, &t, record.dt, &plots);
    }
    check_buried(&buried);
}

/// An unseen case: Poisson's ratio 1/3 (c_p = 2 c_s), another density and modulus.
#[test]
fn lamb_2d_another_material() {
    let material = (2700.0, 6e7, 1.0 / 3.0);
    let set = ["material.density=2700.0", "material.young=6e7", "material.poisson=0.3333333333333333"];
    let (traces, _, _, record) = lamb(1, material, &set);
    let l = Lamb::new(material.0, material.1, material.2);
    check(&traces, 1.0 / l.a, 1.0 / l.p_r);
    check_buried(&buried(&l, &record).0);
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
    lamb_checked(k, &set);
}

fn figure(path: &str, t: &[f64], plots: &[Traces]) {
    use tsph_host::outputs::svg::{Plot, Series};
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

// ---------------------------------------------------------------------------------------------
// Buried receivers: the P and S waves apart.
//
// The exact solution at depth `z > 0` below the surface, offset `x > 0` from the line load
// (same conventions as above: z down, `sigma_zz = -F(t) delta(x)`, `sigma_xz = 0` on `z = 0`).
// Displacement potentials `u_x = phi_x - psi_z`, `u_z = phi_z + psi_x`, each a superposition of
// `exp(-s (p x + alpha z))` (P) and `exp(-s (p x + beta z))` (S) over the imaginary p axis. The two
// surface conditions give the amplitudes, and
//
// `u_z(x, z, s) = F(s) / (2 pi i mu) int [alpha (b^2 - 2 p^2) / R exp(-s alpha z) + 2 p^2 alpha / R exp(-s beta z)] exp(-s p x) dp`,
// `u_x(x, z, s) = F(s) / (2 pi i mu) int [p (b^2 - 2 p^2) / R exp(-s alpha z) - 2 p alpha beta / R exp(-s beta z)] exp(-s p x) dp`;
//
// at `z = 0` the two terms of `u_z` add up to the surface solution's `b^2 alpha / R`. Each term
// goes onto its own Cagniard path, on which its exponent is `-s t` with `t` real:
//
// - P: `t = p x + alpha z`, `p = (t x + i z q) / r^2`, `alpha = (t z - i x q) / r^2`,
//   `q = sqrt(t^2 - a^2 r^2)`, from the P arrival `t = a r` (`r^2 = x^2 + z^2`);
// - S: `t = p x + beta z`, the same with `b`, from the S arrival `b r`;
// - S head wave: beyond the critical angle (`x / r > a / b`, the ray more than
//   `asin(c_s / c_p)` from the vertical) the S path meets the real axis at `b x / r > a`, past the
//   branch point of `alpha`, and the contour wraps the cut between: for
//   `a x + sqrt(b^2 - a^2) z < t < b r`, `p = (t x - z sqrt(b^2 r^2 - t^2)) / r^2` is real, `beta`
//   real, `alpha = -i sqrt(p^2 - a^2)` (the upper side of the cut).
//
// On each, the Green's function (displacement per unit impulse) is `Im[f(p) dp/dt] / (pi mu)`
// with `f` the term's integrand; both paths start with an inverse square root at their arrival,
// removed by `t = t_arrival + sigma^2` (`t = b r - sigma^2` for the head wave). The velocity is
// `F' * G`, a sum over the quadrature nodes, since `G` does not depend on the observation time.
// The Rayleigh pole lies outside both contours: at depth the Rayleigh wave is part of these
// integrals (it decays as `exp(-k z sqrt(1 - c_R^2 / c_s^2))` and more: 2 % of its surface
// amplitude at 3 m here).
//
// Self-checks of this solution (each able to fail):
// - depth -> 0: it tends to the surface solution above, an independent computation (`K`, the
//   Hilbert transform; Lamb's formula) (`lamb_buried_solution_tends_to_the_surface_one`);
// - the plane wave: a uniform pressure (the line load summed over all positions) sends a plane P
//   wave, so `int v_z dx = F(t - a z) / (rho c_p)` at every depth (p = 0 of the transform: this
//   fixes the P term's amplitude by the physics, whatever the derivation above), and the first
//   moment `int x v_x dx = [Fi(t - a z) / b^2 - 2 a Fi(t - b z) / b^3] / mu` (`Fi` the running
//   integral of `F`; the p-derivative of the integrands at 0) separates the P and S terms in
//   time, which checks the S path and the head wave at depth
//   (`lamb_buried_solution_has_the_plane_wave_moments`).

/// A complex number (the Cagniard paths).
#[derive(Clone, Copy, Debug)]
struct Cx {
    re: f64,
    im: f64,
}

impl Cx {
    fn new(re: f64, im: f64) -> Self {
        Cx { re, im }
    }
    fn real(re: f64) -> Self {
        Cx { re, im: 0.0 }
    }
    fn mul(self, o: Cx) -> Cx {
        Cx::new(self.re * o.re - self.im * o.im, self.re * o.im + self.im * o.re)
    }
    fn div(self, o: Cx) -> Cx {
        let d = o.re * o.re + o.im * o.im;
        Cx::new((self.re * o.re + self.im * o.im) / d, (self.im * o.re - self.re * o.im) / d)
    }
    fn add(self, o: Cx) -> Cx {
        Cx::new(self.re + o.re, self.im + o.im)
    }
    fn scale(self, k: f64) -> Cx {
        Cx::new(self.re * k, self.im * k)
    }
    /// The principal square root (`Re >= 0`, the cut along the negative reals).
    fn sqrt(self) -> Cx {
        let m = self.re.hypot(self.im);
        let re = (0.5 * (m + self.re)).max(0.0).sqrt();
        let im = (0.5 * (m - self.re)).max(0.0).sqrt();
        Cx::new(re, if self.im < 0.0 { -im } else { im })
    }
}

/// One quadrature node of a buried receiver's Green's functions: the time `tau` [s] and the
/// downward and horizontal displacements per unit impulse of the line force, times the node's
/// share of `dtau` [m / (N s / m) s].
#[derive(Clone, Copy, Debug)]
struct Node {
    tau: f64,
    gz: f64,
    gx: f64,
}

/// Which Cagniard path a node lies on.
#[derive(Clone, Copy, PartialEq)]
enum Route {
    P,
    S,
    Head,
}

impl Lamb {
    /// `R(p) = (b^2 - 2 p^2)^2 + 4 p^2 alpha beta` for complex `p` and the radicals given.
    fn rayleigh_c(&self, p: Cx, al: Cx, be: Cx) -> Cx {
        let p2 = p.mul(p);
        let d = Cx::real(self.b * self.b).add(p2.scale(-2.0));
        d.mul(d).add(p2.mul(al).mul(be).scale(4.0))
    }

    /// The Green's functions' nodes at `(x, z)` for `tau` up to `t_max`, `n` nodes on each
    /// path (`n / 4` on the head wave's).
    fn buried_nodes(&self, x: f64, z: f64, t_max: f64, n: usize) -> Vec<Node> {
        let (a, b) = (self.a, self.b);
        let r2 = x * x + z * z;
        let r = r2.sqrt();
        let mut nodes = Vec::new();
        let k = 1.0 / (PI * self.mu);
        for route in [Route::P, Route::S, Route::Head] {
            // (start, sigma range, count).
            let (t_k, s_top, m) = match route {
                Route::P => (a * r, (t_max - a * r).max(0.0).sqrt(), n),
                Route::S => (b * r, (t_max - b * r).max(0.0).sqrt(), n),
                Route::Head => {
                    if x / r <= a / b {
                        continue;
                    }
                    let th = a * x + (b * b - a * a).sqrt() * z;
                    (b * r, (b * r - th.min(t_max)).max(0.0).sqrt(), n / 4)
                }
            };
            if s_top <= 0.0 {
                continue;
            }
            let ds = s_top / m as f64;
            for i in 0..m {
                let s = ds * (i as f64 + 0.5);
                let (t, p, al, be, jac) = match route {
                    Route::P | Route::S => {
                        let t = t_k + s * s;
                        let root = (s * s + 2.0 * t_k).sqrt();
                        let q = s * root;
                        let p = Cx::new(t * x / r2, z * q / r2);
                        let own = Cx::new(t * z / r2, -x * q / r2);
                        // dp/dt dt = (x + i z t / q) / r^2 2 sigma dsigma.
                        let jac = Cx::new(2.0 * s * x / r2, 2.0 * z * t / (root * r2));
                        if route == Route::P {
                            let be = Cx::real(b * b).add(p.mul(p).scale(-1.0)).sqrt();
                            (t, p, own, be, jac)
                        } else {
                            let al = Cx::real(a * a).add(p.mul(p).scale(-1.0)).sqrt();
                            (t, p, al, own, jac)
                        }
                    }
                    Route::Head => {
                        let t = t_k - s * s;
                        let root = (2.0 * t_k - s * s).sqrt();
                        let pr = (t * x - z * s * root) / r2;
                        let al = Cx::new(0.0, -(pr * pr - a * a).max(0.0).sqrt());
                        let be = Cx::real((b * b - pr * pr).max(0.0).sqrt());
                        let jac = Cx::real((2.0 * s * x + 2.0 * z * t / root) / r2);
                        (t, Cx::real(pr), al, be, jac)
                    }
                };
                let rr = self.rayleigh_c(p, al, be);
                let (fz, fx) = if route == Route::P {
                    let d = Cx::real(b * b).add(p.mul(p).scale(-2.0));
                    (al.mul(d).div(rr), p.mul(d).div(rr))
                } else {
                    let p2 = p.mul(p);
                    (p2.mul(al).scale(2.0).div(rr), p.mul(al).mul(be).scale(-2.0).div(rr))
                };
                nodes.push(Node { tau: t, gz: k * fz.mul(jac).im * ds, gx: k * fx.mul(jac).im * ds });
            }
        }
        nodes
    }

    /// Downward and horizontal velocity [m/s] at the nodes' receiver at time `t` for the line
    /// force whose derivative is `fd`, nonzero only for `|t - t0| < w`.
    fn buried_velocity(nodes: &[Node], t: f64, fd: &dyn Fn(f64) -> f64, t0: f64, w: f64) -> (f64, f64) {
        let (mut vz, mut vx) = (0.0, 0.0);
        for nd in nodes {
            let u = t - nd.tau;
            if (u - t0).abs() < w {
                let f = fd(u);
                vz += f * nd.gz;
                vx += f * nd.gx;
            }
        }
        (vz, vx)
    }

    /// The nodes of the strip load `|x'| < width / 2` (total force `F`), as a list per
    /// Gauss-Legendre point with its weight.
    fn buried_strip(&self, x: f64, z: f64, width: f64, t_max: f64, n: usize) -> Vec<Node> {
        const G: [(f64, f64); 4] = [
            (-0.861_136_311_594_052_6, 0.347_854_845_137_453_9),
            (-0.339_981_043_584_856_3, 0.652_145_154_862_546_1),
            (0.339_981_043_584_856_3, 0.652_145_154_862_546_1),
            (0.861_136_311_594_052_6, 0.347_854_845_137_453_9),
        ];
        let mut all = Vec::new();
        for (g, wg) in G {
            for nd in self.buried_nodes(x - 0.5 * width * g, z, t_max, n) {
                all.push(Node { tau: nd.tau, gz: 0.5 * wg * nd.gz, gx: 0.5 * wg * nd.gx });
            }
        }
        all
    }
}

/// The Ricker wavelet `(1 - 2 A) exp(-A)`, `A = (pi f (t - t0))^2`.
fn ricker(f: f64, t0: f64) -> impl Fn(f64) -> f64 {
    move |t: f64| {
        let a = (PI * f * (t - t0)).powi(2);
        (1.0 - 2.0 * a) * (-a).exp()
    }
}

/// The relative L2 difference of `a` from `b`.
fn rel_l2(a: &[f64], b: &[f64]) -> f64 {
    let d: f64 = a.iter().zip(b).map(|(x, y)| (x - y).powi(2)).sum();
    let n: f64 = b.iter().map(|y| y * y).sum();
    (d / n).sqrt()
}

#[test]
fn lamb_buried_solution_tends_to_the_surface_one() {
    // The vertical velocity at x = 3 m, depth z -> 0 (a point load), against the surface
    // solution (`Lamb::velocity`: the pole's Hilbert transform and Lamb's G on the real axis),
    // over 0 to 100 ms. The Rayleigh wave decays with depth (its amplitude falls linearly at
    // first), so the difference falls in proportion to z.
    let l = Lamb::new(2000.0, 5e7, 0.25);
    let (freq, t0, force, w) = (50.0, 0.03, 3e4, 0.03);
    let fd0 = ricker_derivative(freq, t0);
    let fd = move |t: f64| force * fd0(t);
    let x = 3.0;
    let ts: Vec<f64> = (0..400).map(|i| 0.25e-3 * i as f64).collect();
    let surface: Vec<f64> = ts.iter().map(|&t| l.velocity(x, t, &fd, t0, 3.0 / freq)).collect();
    let (zs, mut d, mut traces) = ([0.01, 0.02, 0.04], Vec::new(), Vec::new());
    for z in zs {
        let nodes = l.buried_nodes(x, z, 0.1 - t0 + w, 8000);
        let v: Vec<f64> = ts.iter().map(|&t| Lamb::buried_velocity(&nodes, t, &fd, t0, w).0).collect();
        d.push(rel_l2(&v, &surface));
        println!("Lamb buried, x = {x} m, depth {z} m: relative L2 difference from the surface solution {:.3e}", d[d.len() - 1]);
        traces.push(v);
    }
    // The Rayleigh wave decays with depth, so the difference grows as z at first (1.0e-2 at
    // 1 cm); extrapolated to z = 0 through the three depths (Lagrange, a quadratic in z:
    // 8/3 v(z) - 2 v(2 z) + 1/3 v(4 z)) the trace is the surface one. A sign or factor error in
    // the S or the head-wave term would leave a difference of order 1 (at z -> 0 the head wave
    // is the surface trace between the P and S arrivals).
    let v0: Vec<f64> = (0..ts.len()).map(|i| 8.0 / 3.0 * traces[0][i] - 2.0 * traces[1][i] + traces[2][i] / 3.0).collect();
    let d0 = rel_l2(&v0, &surface);
    println!("Lamb buried, x = {x} m, extrapolated to depth 0: relative L2 difference {d0:.3e}");
    assert!(d[0] < 0.02 && d[0] < d[1] && d[1] < d[2], "{d:?}");
    assert!(d0 < 2e-3, "{d0}");
}

#[test]
fn lamb_buried_solution_has_the_plane_wave_moments() {
    // At depth z: int v_z dx = F(t - a z) / (rho c_p) (the plane P wave of a uniform pressure)
    // and int x v_x dx = [Fi(t - a z) / b^2 - 2 a Fi(t - b z) / b^3] / mu, over all x (v_z is
    // even in x, v_x odd: twice the integral over x > 0), at times across both arrivals.
    let l = Lamb::new(2000.0, 5e7, 0.25);
    let (freq, t0, force, w) = (50.0, 0.03, 3e4, 0.03);
    let (a, b, mu) = (l.a, l.b, l.mu);
    let rho = mu * b * b;
    let fd0 = ricker_derivative(freq, t0);
    let fd = move |t: f64| force * fd0(t);
    let f0 = ricker(freq, t0);
    let fi = |t: f64| force * (t - t0) * (-(PI * freq * (t - t0)).powi(2)).exp();
    for z in [3.0, 1.0] {
        let ts: Vec<f64> = (0..).map(|i| t0 + a * z - 0.02 + 2e-3 * i as f64).take_while(|&t| t < t0 + b * z + 0.02).collect();
        let t_max = ts[ts.len() - 1] - t0 + w;
        // Beyond r = c_p t_max nothing has arrived by the last time.
        let (x_max, m) = (t_max / a, 1200);
        let hx = x_max / m as f64;
        let (mut iz, mut ix) = (vec![0.0; ts.len()], vec![0.0; ts.len()]);
        for j in 0..m {
            let x = hx * (j as f64 + 0.5);
            let nodes = l.buried_nodes(x, z, t_max, 1500);
            for (k, &t) in ts.iter().enumerate() {
                let (vz, vx) = Lamb::buried_velocity(&nodes, t, &fd, t0, w);
                iz[k] += 2.0 * vz * hx;
                ix[k] += 2.0 * x * vx * hx;
            }
        }
        let ez: Vec<f64> = ts.iter().map(|&t| force * f0(t - a * z) * a / rho).collect();
        let ex: Vec<f64> = ts.iter().map(|&t| (fi(t - a * z) / (b * b) - 2.0 * a * fi(t - b * z) / b.powi(3)) / mu).collect();
        let (sz, sx) = (ez.iter().fold(0.0f64, |m, v| m.max(v.abs())), ex.iter().fold(0.0f64, |m, v| m.max(v.abs())));
        let dz = iz.iter().zip(&ez).fold(0.0f64, |m, (p, q)| m.max((p - q).abs())) / sz;
        let dx = ix.iter().zip(&ex).fold(0.0f64, |m, (p, q)| m.max((p - q).abs())) / sx;
        println!("Lamb buried, depth {z} m, {} times: int v_z dx within {dz:.2e}, int x v_x dx within {dx:.2e} of the plane-wave moments (of their largest values)", ts.len());
        // Measured: 3.8e-6 and 2.3e-5 at 3 m, 1.4e-5 and 4.8e-5 at 1 m (the quadratures in x and t).
        assert!(dz < 2e-4 && dx < 2e-4, "depth {z}: {dz} {dx}");
    }
}

/// A run's history and the load it was driven by.
struct Record {
    names: Vec<String>,
    rows: Vec<Vec<f64>>,
    dt: f64,
    /// Loaded width [m] and force amplitude [N/m] of the line load.
    width: f64,
    force: f64,
}

/// The measures of one buried receiver.
struct BuriedTrace {
    x: f64,
    depth: f64,
    /// Travel times r / c_p, r / c_s [s].
    tp: f64,
    ts: f64,
    /// Onset picks, simulated minus exact [s].
    p_lag: f64,
    s_lag: f64,
    /// Peaks (value, time) of the P wave on v_r and the S wave on v_theta, exact and simulated.
    p_peak: ((f64, f64), (f64, f64)),
    s_peak: ((f64, f64), (f64, f64)),
}

/// A buried receiver's offset and its traces: simulated v_r, v_theta [m/s] at the history's
/// times, exact ones every `dt` from 0 to `FIGURE_END`.
type BuriedTraces = (f64, [Vec<f64>; 2], [Vec<f64>; 2]);

/// The exact traces of the figure run on past the simulation's end, so that the legend (top
/// right) sits over their tails.
const FIGURE_END: f64 = 0.16;

/// The buried receivers of `lamb_2d.toml` (offset x, depth, probes of vx and vy), measured in the
/// ray's frame: `v_r` along the ray from the load (away from it), `v_theta` across it
/// (`v_theta = vx cos(theta) - v_z sin(theta)`, theta from the downward vertical), the P and S
/// waves' directions of motion in the far field.
fn buried(l: &Lamb, rec: &Record) -> (Vec<BuriedTrace>, Vec<BuriedTraces>) {
    let (freq, t0, w) = (50.0, 0.03, 0.03);
    let (cp, cs) = (1.0 / l.a, 1.0 / l.b);
    let fd = ricker_derivative(freq, t0);
    let force = rec.force;
    let fd = move |t: f64| force * fd(t);
    let t: Vec<f64> = rec.rows.iter().map(|r| r[0]).collect();
    let t_end = t[t.len() - 1];
    let dt = rec.dt;
    let mut out = Vec::new();
    let mut plots = Vec::new();
    for (x, depth, px, py) in [(2.0f64, 3.0, "vx_2m_deep", "vy_2m_deep"), (4.0, 3.0, "vx_4m_deep", "vy_4m_deep")] {
        let r = x.hypot(depth);
        let (sn, cn) = (x / r, depth / r);
        let end = FIGURE_END.max(t_end);
        let nodes = l.buried_strip(x, depth, rec.width, end - t0 + w, 3000);
        let (mut er, mut et) = (Vec::new(), Vec::new());
        let n_exact = (end / dt).round() as usize + 1;
        for i in 0..n_exact {
            let ti = t.get(i).copied().unwrap_or(i as f64 * dt);
            let (vz, vx) = Lamb::buried_velocity(&nodes, ti, &fd, t0, w);
            er.push(vx * sn + vz * cn);
            et.push(vx * cn - vz * sn);
        }
        // The code's vy is upwards: v_z = -vy.
        let (sx, sy) = (column(&rec.names, &rec.rows, px), column(&rec.names, &rec.rows, py));
        let sr: Vec<f64> = sx.iter().zip(&sy).map(|(vx, vy)| vx * sn - vy * cn).collect();
        let st: Vec<f64> = sx.iter().zip(&sy).map(|(vx, vy)| vx * cn + vy * sn).collect();
        let (tp, ts) = (r / cp, r / cs);
        let mid = t0 + 0.5 * (tp + ts);
        let pw = (t0 + tp - 1.5 / freq, mid);
        let sw = (mid, t0 + ts + 1.0 / freq);
        let p_lag = onset(&sr, dt, pw) - onset(&er, dt, pw);
        let s_lag = onset(&st, dt, sw) - onset(&et, dt, sw);
        let p_peak = (peak(&er, dt, pw), peak(&sr, dt, pw));
        let s_peak = (peak(&et, dt, sw), peak(&st, dt, sw));
        let p_xc = lag(&sr, &er, dt, pw, 0.25 / freq);
        let s_xc = lag(&st, &et, dt, sw, 0.25 / freq);
        // After the S wave: what the absorbing bottom and side send back.
        let late = ((sw.1 + 0.5 / freq) / dt).round() as usize;
        let res = |s: &[f64], e: &[f64]| s[late..].iter().zip(&e[late..]).fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
        println!(
            "Lamb buried x = {x} m, depth {depth} m (r {r:.3} m, {:.1} deg): P travel time {:.3} ms, onset lag {:+.3} ms ({:+.2} %), \
             cross-correlation lag {:+.3} ms; S travel time {:.3} ms, onset lag {:+.3} ms ({:+.2} %), cross-correlation lag {:+.3} ms; \
             P peak v_r exact {:.5} m/s at {:.2} ms, simulated {:.5} at {:.2} ms (ratio {:.3}); \
             S peak v_theta exact {:.5} at {:.2} ms, simulated {:.5} at {:.2} ms (ratio {:.3}); \
             after {:.1} ms: largest difference v_r {:.2e}, v_theta {:.2e} m/s",
            sn.asin().to_degrees(),
            tp * 1e3,
            p_lag * 1e3,
            100.0 * p_lag / tp,
            p_xc * 1e3,
            ts * 1e3,
            s_lag * 1e3,
            100.0 * s_lag / ts,
            s_xc * 1e3,
            p_peak.0 .0,
            p_peak.0 .1 * 1e3,
            p_peak.1 .0,
            p_peak.1 .1 * 1e3,
            p_peak.1 .0 / p_peak.0 .0,
            s_peak.0 .0,
            s_peak.0 .1 * 1e3,
            s_peak.1 .0,
            s_peak.1 .1 * 1e3,
            s_peak.1 .0 / s_peak.0 .0,
            late as f64 * dt * 1e3,
            res(&sr, &er),
            res(&st, &et),
        );
        out.push(BuriedTrace { x, depth, tp, ts, p_lag, s_lag, p_peak, s_peak });
        plots.push((x, [sr, st], [er, et]));
    }
    (out, plots)
}

/// P and S onsets within 3 % of the travel times, the peaks (same sign) within 10 %.
fn check_buried(traces: &[BuriedTrace]) {
    for b in traces {
        let (x, z) = (b.x, b.depth);
        assert!(b.p_lag.abs() < 0.03 * b.tp, "x = {x}, depth {z}: P lag {}", b.p_lag);
        assert!(b.s_lag.abs() < 0.03 * b.ts, "x = {x}, depth {z}: S lag {}", b.s_lag);
        for (what, (e, s)) in [("P", b.p_peak), ("S", b.s_peak)] {
            assert!((s.0 / e.0 - 1.0).abs() < 0.1, "x = {x}, depth {z}: {what} peak {s:?} vs exact {e:?}");
        }
    }
}

fn buried_figure(path: &str, t: &[f64], dt: f64, plots: &[BuriedTraces]) {
    use tsph_host::outputs::svg::{Plot, Series};
    let mut series = Vec::new();
    let colors = [["#1f77b4", "#2ca02c"], ["#d62728", "#ff7f0e"]];
    for ((x, sim, _), c) in plots.iter().zip(colors) {
        for ((what, v), color) in ["v_r", "v_theta"].iter().zip(sim).zip(c) {
            series.push(Series {
                label: format!("TSPH {what}, x = {x} m"),
                color,
                dashed: false,
                points: t.iter().zip(v).map(|(a, b)| (a * 1e3, *b)).collect(),
            });
        }
    }
    // One legend entry for the four exact traces.
    for (k, v) in plots.iter().flat_map(|(_, _, exact)| exact).enumerate() {
        series.push(Series {
            label: if k == 0 { "exact (Cagniard-de Hoop)".into() } else { String::new() },
            color: "black",
            dashed: true,
            points: v.iter().enumerate().map(|(i, b)| (i as f64 * dt * 1e3, *b)).collect(),
        });
    }
    let plot = Plot {
        title: "Lamb's problem 3 m deep: velocity along (v_r) and across (v_theta) the ray".into(),
        xlabel: "t [ms]".into(),
        ylabel: "v [m/s]".into(),
        series,
        log_x: false,
        log_y: false,
    };
    std::fs::write(path, plot.to_svg()).unwrap();
    println!("wrote {path}");
}

/// By hand (`cargo test --release -p tsph-host --test lamb lamb_2d_absorbing -- --ignored
/// --nocapture`, about a minute): what the absorbing faces send back. `lamb_2d.toml` is run as
/// shipped, twice as wide (the side x+ at 20 m) and twice as wide and deep (the bottom 12.8 m
/// down, every probe raised with the surface). The scheme and the lattice spacing are the same,
/// so the runs agree until a wave from a face reaches a probe: shipped minus wide is what the
/// side sends back, wide minus wide-and-deep what the bottom does (neither of the far faces'
/// reflections is back within 130 ms). At the buried receivers the bottom's reflection of the P
/// wave is compared with the exact P wave at the receiver's mirror image in the bottom.
#[test]
#[ignore]
fn lamb_2d_absorbing_faces_by_hand() {
    let text = std::fs::read_to_string(case("lamb_2d.toml")).unwrap();
    let dir = std::env::temp_dir().join(format!("tsph-lamb-{}-faces", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let variant = |name: &str, swaps: &[(&str, &str)]| {
        let mut t = text.clone();
        for (from, to) in swaps {
            assert!(t.contains(from), "{from}");
            t = t.replace(from, to);
        }
        let f = dir.join(format!("{name}.toml"));
        std::fs::write(&f, t).unwrap();
        f
    };
    let wide = [("width = 10.0 ", "width = 20.0 "), ("nx = 201", "nx = 401")];
    let deep = [
        ("width = 10.0 ", "width = 20.0 "),
        ("nx = 201", "nx = 401"),
        ("height = 6.4 ", "height = 12.8 "),
        ("ny = 129", "ny = 257"),
        ("y = 6.4\n", "y = 12.8\n"),
        ("y = 3.4\n", "y = 9.8\n"),
    ];
    let (_, names, ship) = run(&case("lamb_2d.toml"), "ship", &[]);
    let (_, _, wide) = run(&variant("wide", &wide), "wide", &[]);
    let (_, _, big) = run(&variant("deep", &deep), "deep", &[]);
    let t: Vec<f64> = ship.iter().map(|r| r[0]).collect();
    let dt = t[1] - t[0];
    let l = Lamb::new(2000.0, 5e7, 0.25);
    let (freq, t0, w, force, width) = (50.0, 0.03, 0.03, 3e4, 0.15);
    let fd = ricker_derivative(freq, t0);
    let fd = move |t: f64| force * fd(t);
    // Largest |a - b| (a vector of components per row) and its time; the first time it exceeds
    // `floor`.
    let diff = |a: &[Vec<f64>], b: &[Vec<f64>], cols: &[usize], floor: f64, span: (f64, f64)| {
        let (mut m, mut tm, mut first) = (0.0f64, 0.0, None);
        for i in 0..t.len() {
            if t[i] < span.0 - 1e-12 || t[i] > span.1 + 1e-12 {
                continue;
            }
            let d = cols.iter().map(|&c| (a[i][c] - b[i][c]).powi(2)).sum::<f64>().sqrt();
            if d > m {
                (m, tm) = (d, t[i]);
            }
            if first.is_none() && d > floor {
                first = Some(t[i]);
            }
        }
        (m, tm, first.unwrap_or(f64::NAN))
    };
    let since = |first: f64| {
        if first.is_nan() {
            "(never above 0.1 % of the peak)".to_string()
        } else {
            format!("from {:.1} ms", first * 1e3)
        }
    };
    let col = |n: &str| names.iter().position(|c| c == n).unwrap();
    let all = (0.0, t[t.len() - 1]);
    for (probe, peak_of) in [("vy_3m", "vy_3m"), ("vy_6m", "vy_6m")] {
        let c = col(probe);
        let peak = big.iter().fold(0.0f64, |m, r| m.max(r[col(peak_of)].abs()));
        for (face, a, b) in [("side", &ship, &wide), ("bottom", &wide, &big)] {
            let (m, tm, first) = diff(a, b, &[c], 1e-3 * peak, all);
            println!(
                "Lamb {probe}: the {face} sends back {}, at most {m:.2e} m/s at {:.1} ms ({:.2} % of the peak {peak:.4})",
                since(first),
                tm * 1e3,
                100.0 * m / peak
            );
        }
    }
    for (x, z, px, py) in [(2.0f64, 3.0f64, "vx_2m_deep", "vy_2m_deep"), (4.0, 3.0, "vx_4m_deep", "vy_4m_deep")] {
        let cols = [col(px), col(py)];
        let peak = big.iter().fold(0.0f64, |m, r| m.max(r[cols[0]].hypot(r[cols[1]])));
        for (face, a, b) in [("side", &ship, &wide), ("bottom", &wide, &big)] {
            let (m, tm, first) = diff(a, b, &cols, 1e-3 * peak, all);
            println!(
                "Lamb buried x = {x} m: the {face} sends back {}, at most {m:.2e} m/s at {:.1} ms ({:.2} % of the largest |v| {peak:.4})",
                since(first),
                tm * 1e3,
                100.0 * m / peak
            );
        }
        // The bottom's P reflection: its window around the P arrival at the mirror image
        // (x, 2 x 6.4 - z), against the exact P wave there (the wave the bottom would pass on if it
        // absorbed everything).
        let zi = 2.0 * 6.4 - z;
        let ri = x.hypot(zi);
        let tc = t0 + ri * l.a;
        let span = (tc - 0.6 / freq, tc + 0.4 / freq);
        let (m, tm, _) = diff(&wide, &big, &cols, f64::INFINITY, span);
        let nodes = l.buried_strip(x, zi, width, span.1 - t0 + w, 3000);
        let mut inc = 0.0f64;
        let mut ti = span.0;
        while ti <= span.1 {
            let (vz, vx) = Lamb::buried_velocity(&nodes, ti, &fd, t0, w);
            inc = inc.max(vz.hypot(vx));
            ti += dt;
        }
        let angle = (x / zi).atan();
        let (rp, rs, _) = absorbing_reflection(2000.0, 5e7, 0.25, false, angle);
        println!(
            "Lamb buried x = {x} m: the bottom's P reflection (incidence {:.1} deg, {:.1} to {:.1} ms): at most {m:.2e} m/s at {:.1} ms, \
             {:.2} % of the exact P wave at the mirror image ({inc:.3e} m/s); plane-wave theory of the condition: P {:.2} %, S {:.2} %",
            angle.to_degrees(),
            span.0 * 1e3,
            span.1 * 1e3,
            tm * 1e3,
            100.0 * m / inc,
            100.0 * rp.re.hypot(rp.im),
            100.0 * rs.re.hypot(rs.im)
        );
    }
}

/// The plane-wave reflection of the `absorbing` condition `sigma_n = -rho c_p v_n`,
/// `tau = -rho c_s v_t` (the continuum form of the face condition, the first-order viscous
/// boundary of Lysmer and Kuhlemeyer). A harmonic plane wave, `exp(i w (t - s . r))`, P
/// (`incident_s = false`) or SV, arrives at `angle` from the normal; returns the reflected P and
/// S displacement amplitudes over the incident one (complex: past the critical angle of an
/// incident S wave the reflected P is evanescent) and the energy balance's residual.
///
/// The body is `z > 0`, the face `z = 0` with the outward normal `-z`, so the condition reads
/// `sigma_zz = rho c_p v_z`, `sigma_xz = rho c_s v_x`. For a wave of slowness `s` and
/// displacement `U`, `sigma_ij / (i w) = -(lambda (U . s) delta_ij + mu (U_i s_j + U_j s_i))` and
/// `v / (i w) = U`. The energy balance (averaged over a period, over `w^2 / 2`): the incident
/// flux into the face, `rho |U|^2 eta / slowness^2` (`eta` the normal slowness), equals the
/// reflected fluxes plus the power the dashpots take, `rho c_p |U_z|^2 + rho c_s |U_x|^2` of the
/// total displacement on the face; the residual is relative to the incident flux.
fn absorbing_reflection(density: f64, young: f64, poisson: f64, incident_s: bool, angle: f64) -> (Cx, Cx, f64) {
    let mu = young / (2.0 * (1.0 + poisson));
    let lambda = young * poisson / ((1.0 + poisson) * (1.0 - 2.0 * poisson));
    let (cp, cs) = (((lambda + 2.0 * mu) / density).sqrt(), (mu / density).sqrt());
    let (a, b) = (1.0 / cp, 1.0 / cs);
    let p = if incident_s { b } else { a } * angle.sin();
    let ep = Cx::real(a * a - p * p).sqrt();
    let es = Cx::real(b * b - p * p).sqrt();
    let neg = |z: Cx| z.scale(-1.0);
    // The two condition residuals of a wave (U, s), over i w.
    let rows = |u: [Cx; 2], s: [Cx; 2]| -> [Cx; 2] {
        let us = u[0].mul(s[0]).add(u[1].mul(s[1]));
        let szz = neg(us.scale(lambda).add(u[1].mul(s[1]).scale(2.0 * mu)));
        let sxz = neg(u[0].mul(s[1]).add(u[1].mul(s[0])).scale(mu));
        [szz.add(neg(u[1].scale(density * cp))), sxz.add(neg(u[0].scale(density * cs)))]
    };
    let pp = Cx::real(p);
    // Incident toward -z (s_z < 0); reflected toward +z. P polarised along s, SV across it.
    let (ui, si) = if incident_s {
        ([es.scale(1.0 / b), pp.scale(1.0 / b)], [pp, neg(es)])
    } else {
        ([pp.scale(1.0 / a), neg(ep).scale(1.0 / a)], [pp, neg(ep)])
    };
    let (up, sp) = ([pp.scale(1.0 / a), ep.scale(1.0 / a)], [pp, ep]);
    let (us, ss) = ([es.scale(1.0 / b), neg(pp).scale(1.0 / b)], [pp, es]);
    let (ri, rp, rs) = (rows(ui, si), rows(up, sp), rows(us, ss));
    // rp R_P + rs R_S = -ri (Cramer).
    let det = rp[0].mul(rs[1]).add(neg(rs[0].mul(rp[1])));
    let r_p = neg(ri[0]).mul(rs[1]).add(ri[1].mul(rs[0])).div(det);
    let r_s = rp[0].mul(neg(ri[1])).add(neg(neg(ri[0]).mul(rp[1]))).div(det);
    let n2 = |z: Cx| z.re * z.re + z.im * z.im;
    let (c_in, e_in) = if incident_s { (cs, es) } else { (cp, ep) };
    let flux_in = density * c_in * c_in * e_in.re;
    // An evanescent wave (eta imaginary) carries no flux into the body.
    let flux_out = density * (cp * cp * ep.re * n2(r_p) + cs * cs * es.re * n2(r_s));
    let total = |k: usize| ui[k].add(r_p.mul(up[k])).add(r_s.mul(us[k]));
    let dashpots = density * (cp * n2(total(1)) + cs * n2(total(0)));
    (r_p, r_s, (flux_in - flux_out - dashpots) / flux_in)
}

#[test]
fn absorbing_face_reflects_as_the_viscous_boundary() {
    // Expected, from the condition itself: no reflection at normal incidence (the condition is
    // the outgoing characteristic); the energy balance to round-off at every angle (the incident
    // flux = the reflected fluxes + what the dashpots take); total reflection of the same kind
    // at grazing incidence. The measured angles of lamb_2d's bottom are 11.5 and 22.2 degrees.
    for (density, young, poisson) in [(2000.0, 5e7, 0.25), (2700.0, 6e7, 1.0 / 3.0)] {
        for incident_s in [false, true] {
            let kind = if incident_s { "S" } else { "P" };
            let (rp, rs, _) = absorbing_reflection(density, young, poisson, incident_s, 0.0);
            let n = |z: Cx| z.re.hypot(z.im);
            assert!(n(rp) < 1e-14 && n(rs) < 1e-14, "{kind} at normal incidence: {rp:?} {rs:?}");
            let mut line = String::new();
            for deg in [11.5f64, 22.2, 30.0, 45.0, 55.0, 70.0, 85.0] {
                let (rp, rs, e) = absorbing_reflection(density, young, poisson, incident_s, deg.to_radians());
                assert!(e.abs() < 1e-12, "{kind} at {deg} deg: energy residual {e}");
                line += &format!(" {deg} deg: P {:.4} S {:.4};", n(rp), n(rs));
                // The figures the README and docs/case-files.md quote for nu = 1/4: an incident P
                // wave sends back less than 2 % (each kind) up to 30 degrees, an incident S wave
                // about 10 % S at 22 degrees.
                if poisson == 0.25 && !incident_s && deg <= 30.0 {
                    assert!(n(rp) < 0.02 && n(rs) < 0.02, "P at {deg} deg: {} {}", n(rp), n(rs));
                }
                if poisson == 0.25 && incident_s && deg == 22.2 {
                    assert!((0.09..0.11).contains(&n(rs)), "S at 22.2 deg: {}", n(rs));
                }
            }
            println!("absorbing face, nu = {poisson:.3}, incident {kind}: reflected amplitudes{line}");
            let (rp, rs, _) = absorbing_reflection(density, young, poisson, incident_s, (90.0f64 - 1e-4).to_radians());
            let same = if incident_s { n(rs) } else { n(rp) };
            assert!((same - 1.0).abs() < 1e-3, "{kind} at grazing incidence: {rp:?} {rs:?}");
        }
    }
}
