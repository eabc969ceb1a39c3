//! `tsph paper`: every case of the paper with the paper's time steps, the counterparts of
//! Fig. 3-10 and 13-17, a work-precision study and a Courant-number sweep, and `report.md`.

use tsph_host::say;
use tsph_host::run::{self, Outcome, RunError};
use tsph_host::case::setup::{self, Setup};
use tsph_host::outputs::svg::{Plot, Series};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::time::Instant;

const COLORS: [&str; 4] = ["#1f77b4", "#2ca02c", "#9467bd", "#ff7f0e"];

/// One run of the paper: which case file, which overrides.
struct Job {
    id: &'static str,
    case: &'static str,
    set: Vec<String>,
}

fn job(id: &'static str, case: &'static str, set: &[&str]) -> Job {
    Job {
        id,
        case,
        set: set.iter().map(|s| s.to_string()).collect(),
    }
}

struct Done {
    setup: Setup,
    outcome: Outcome,
}

fn label(s: &Setup) -> String {
    let m = match s.method {
        setup::Method::Tsph if s.limiter != tsph::Limiter::None => "TSPH monotone".to_string(),
        setup::Method::Tsph => "TSPH".to_string(),
        setup::Method::Tg { mass: tsph::Mass::Lumped, .. } => "TG (lumped)".to_string(),
        setup::Method::Tg { .. } => "TG".to_string(),
        setup::Method::Newmark => "Newmark".to_string(),
    };
    format!("{m}, dt = {:e} s", s.dt)
}

/// Runs one case of the paper into `dir` as [`run::run`] does, with the notes on stderr.
fn run_case(s: &Setup, dir: &Path) -> Result<run::Outcome, RunError> {
    tsph_host::run::folder::real_dir(dir)?;
    let c = run::Control { force: true, ..run::Control::default() };
    run::run_watched(s, dir, &c, &mut crate::cli::watch::Terminal::new(false))
}

fn execute(cases: Option<&Path>, out: &Path, j: &Job) -> Result<Done, RunError> {
    let l = tsph_host::case::shipped::load(cases, j.case, &j.set)?;
    let mut setup = setup::prepare(&l)?;
    setup.name = j.id.to_string();
    let outcome = run_case(&setup, &out.join("runs").join(j.id))?;
    Ok(Done { setup, outcome })
}

fn probe_index(d: &Done, probe: &str) -> usize {
    d.setup.probes.iter().position(|p| p.name == probe).unwrap_or(0)
}

fn metrics<'a>(d: &'a Done, probe: &str) -> Option<&'a tsph_host::outputs::metrics::Metrics> {
    d.outcome.summary.metrics.get(probe).map(|m| &m.metrics)
}

/// A figure: the probe of several runs against time, with the first run's reference.
fn figure(title: &str, probe: &str, runs: &[&Done]) -> Plot {
    let mut series = Vec::new();
    if let Some(first) = runs.first() {
        let spec = &first.setup.probes[probe_index(first, probe)];
        if let Some((f, _, _)) = tsph_host::outputs::bar::reference(&first.setup, spec) {
            let end = first.outcome.history.last().map_or(0.0, |r| r.0);
            let scale = if probe.starts_with("sigma") { 1e-3 } else { 1.0 };
            series.push(tsph_host::outputs::bar::reference_series(f.as_ref(), end, scale));
        }
    }
    for (k, d) in runs.iter().enumerate() {
        let i = probe_index(d, probe);
        let scale = if probe.starts_with("sigma") { 1e-3 } else { 1.0 };
        series.push(Series {
            label: label(&d.setup),
            color: COLORS[k % COLORS.len()],
            dashed: false,
            points: d.outcome.history.iter().map(|(t, r)| (t * 1e3, r[i] * scale)).collect(),
        });
    }
    let ylabel = if probe.starts_with("sigma") {
        "stress σ(L, t) [kPa] (tension positive)"
    } else {
        "velocity v(L/2, t) [m/s]"
    };
    Plot {
        title: title.into(),
        xlabel: "time t [ms]".into(),
        ylabel: ylabel.into(),
        series,
        ..Default::default()
    }
}

fn pct(x: f64) -> String {
    format!("{:.1} %", 100.0 * x)
}

/// A Markdown table: the header row `head`, the separator, then one line per row of cells.
fn table(rep: &mut String, head: &[&str], rows: impl IntoIterator<Item = Vec<String>>) {
    let _ = writeln!(rep, "| {} |", head.join(" | "));
    let _ = writeln!(rep, "|{}", "---|".repeat(head.len()));
    for r in rows {
        let _ = writeln!(rep, "| {} |", r.join(" | "));
    }
}

/// Writes `plot` as the SVG file `out/name`.
fn write_plot(out: &Path, name: &str, plot: &Plot) -> Result<(), RunError> {
    let p = out.join(name);
    tsph_host::outputs::write::write_atomic(&p, plot.to_svg().as_bytes()).map_err(run::io(&p))
}

/// Runs everything and writes `out/report.md` and the figures.
pub fn paper(cases: Option<&Path>, out: &Path) -> Result<PathBuf, RunError> {
    let t0 = Instant::now();
    // The folders it writes into are its own, not links planted in their place (`runs/` linked
    // to another folder, say): as `tsph run`, it never writes through a link.
    for d in [out.join("runs"), out.join("runs").join("studies")] {
        tsph_host::run::folder::real_dir(&d)?;
    }
    std::fs::create_dir_all(out).map_err(run::io(out))?;
    let jobs = vec![
        job("bar_elastic_tsph", "bar_elastic.toml", &[]),
        job("bar_elastic_monotone", "bar_elastic.toml", &["scheme.limiter=monotone"]),
        job("bar_elastic_newmark", "bar_elastic.toml", &["case.method=newmark", "time.dt=8e-6"]),
        job("bar_elastic_tg", "bar_elastic.toml", &["case.method=tg", "time.dt=1e-5"]),
        job("bar_n0_tsph", "bar_perzyna_n0.toml", &[]),
        job("bar_n0_monotone", "bar_perzyna_n0.toml", &["scheme.limiter=monotone"]),
        job("bar_n0_tg", "bar_perzyna_n0.toml", &["case.method=tg", "time.dt=8e-6"]),
        job("bar_n0_newmark", "bar_perzyna_n0.toml", &["case.method=newmark", "time.dt=8e-6"]),
        job("bar_n2_tsph", "bar_perzyna_n2.toml", &[]),
        job("bar_n2_monotone", "bar_perzyna_n2.toml", &["scheme.limiter=monotone"]),
        job("bar_n2_tg", "bar_perzyna_n2.toml", &["case.method=tg", "time.dt=8e-6"]),
        job("specimen_tsph", "specimen_2d.toml", &[]),
        job("specimen_monotone", "specimen_2d.toml", &["scheme.limiter=monotone"]),
        job("specimen_tg", "specimen_2d.toml", &["case.method=tg", "time.dt=2e-5"]),
    ];
    let mut done = Vec::new();
    for j in &jobs {
        let d = execute(cases, out, j)?;
        say!(
            "[{:5.1} s] {:<22} {:>6} steps, {:.3} s",
            t0.elapsed().as_secs_f64(),
            j.id,
            d.outcome.summary.steps,
            d.outcome.summary.wall_seconds
        );
        done.push(d);
    }
    let by = |id: &str| done.iter().find(|d| d.setup.name == id).expect("every job ran");
    // Figures 3-10.
    struct Fig<'a> {
        n: u32,
        what: &'static str,
        probe: &'static str,
        runs: Vec<&'a Done>,
    }
    let figs = vec![
        Fig { n: 3, what: "elastic bar, σ(L, t), TSPH: paper's scheme and monotone", probe: "sigma_L", runs: vec![by("bar_elastic_tsph"), by("bar_elastic_monotone")] },
        Fig { n: 4, what: "elastic bar, σ(L, t), Newmark (average acceleration)", probe: "sigma_L", runs: vec![by("bar_elastic_newmark")] },
        Fig { n: 5, what: "elastic bar, σ(L, t), Taylor-Galerkin", probe: "sigma_L", runs: vec![by("bar_elastic_tg")] },
        Fig { n: 6, what: "elastic bar, v(L/2, t), TSPH: paper's scheme and monotone", probe: "v_mid", runs: vec![by("bar_elastic_tsph"), by("bar_elastic_monotone")] },
        Fig { n: 7, what: "elastic bar, v(L/2, t), Taylor-Galerkin", probe: "v_mid", runs: vec![by("bar_elastic_tg")] },
        Fig { n: 8, what: "Perzyna N = 0, σ(L, t), TSPH (paper's scheme and monotone) vs eq. 38", probe: "sigma_L", runs: vec![by("bar_n0_tsph"), by("bar_n0_monotone")] },
        Fig { n: 9, what: "Perzyna N = 0, σ(L, t), TG and Newmark vs eq. 38", probe: "sigma_L", runs: vec![by("bar_n0_tg"), by("bar_n0_newmark")] },
        Fig { n: 10, what: "Perzyna N = 2, σ(L, t), TSPH (paper's scheme and monotone) vs TG", probe: "sigma_L", runs: vec![by("bar_n2_tsph"), by("bar_n2_monotone"), by("bar_n2_tg")] },
    ];
    let mut rep = String::new();
    let _ = writeln!(rep, "# The paper reproduced: Taylor-SPH vs Taylor-Galerkin vs Newmark\n");
    let _ = writeln!(
        rep,
        "Produced by `tsph paper --out {}` in {:.0} s (the whole command, on this machine: {}). \
         Every run's own outputs (history.csv, summary.json, plots, fields and VTU for the specimen) \
         are in `runs/<id>/`. Stress is tension positive; the paper plots magnitudes.\n",
        out.display(),
        0.0,
        machine()
    );
    let _ = writeln!(rep, "## Figures 3-10: the bar (100 particles, L = 1 m)\n");
    let _ = writeln!(
        rep,
        "L1: relative L1 error over the run against the analytical solution; plateau: largest error \
         at least 0.25 ms from a jump, over the peak; overshoot: `max |num|` above the peak, over \
         the peak; undershoot: the largest excursion to the other side of zero after a pulse, over \
         the peak. `-`: no analytical solution (N = 2).\n"
    );
    let mut rows = Vec::new();
    for f in &figs {
        let name = format!("fig{:02}.svg", f.n);
        write_plot(out, &name, &figure(&format!("Fig. {}: {}", f.n, f.what), f.probe, &f.runs))?;
        for d in &f.runs {
            let s = &d.outcome.summary;
            let m = metrics(d, f.probe);
            let cell = |g: &dyn Fn(&tsph_host::outputs::metrics::Metrics) -> f64, as_pct: bool| match m {
                Some(m) if as_pct => pct(g(m)),
                Some(m) => format!("{:.4}", g(m)),
                None => "-".into(),
            };
            rows.push(vec![
                format!("[{}]({name})", f.n),
                f.what.split(',').next().unwrap_or("").to_string(),
                label(&d.setup).split(',').next().unwrap_or("").to_string(),
                format!("{:e}", s.dt),
                s.steps.to_string(),
                cell(&|m| m.l1, false),
                cell(&|m| m.plateau, true),
                cell(&|m| m.overshoot, true),
                cell(&|m| m.undershoot, true),
                format!("{:.3}", s.wall_seconds),
            ]);
        }
    }
    table(&mut rep, &["figure", "case", "method", "dt [s]", "steps", "L1", "plateau", "overshoot", "undershoot", "wall [s]"], rows);
    // The 2D specimen: Fig. 13-17.
    let _ = writeln!(rep, "\n## Figures 13-17: the specimen (21 x 41 nodes)\n");
    let sp_t = by("specimen_tsph");
    let sp_m = by("specimen_monotone");
    let sp_g = by("specimen_tg");
    for (fig, d, file) in [
        ("13", sp_t, "evp.svg"),
        ("14", sp_t, "deformed.svg"),
        ("13_monotone", sp_m, "evp.svg"),
        ("14_monotone", sp_m, "deformed.svg"),
        ("16", sp_g, "evp.svg"),
        ("17", sp_g, "deformed.svg"),
    ] {
        let from = out.join("runs").join(&d.setup.name).join(file);
        let to = out.join(format!("fig{fig}.svg"));
        // Read and written anew (a link planted at `to` is replaced, not written through).
        let bytes = std::fs::read(&from).map_err(|e| RunError::Io(format!("cannot copy {}: {e}", from.display())))?;
        tsph_host::outputs::write::write_atomic(&to, &bytes).map_err(run::io(&to))?;
    }
    let p = out.join("fig15.svg");
    tsph_host::outputs::write::write_atomic(&p, tsph_host::outputs::specimen::mesh_svg(21, 41, 0.5, 1.0).as_bytes()).map_err(run::io(&p))?;
    let _ = writeln!(
        rep,
        "Viscoplastic strain: [Fig. 13](fig13.svg) (TSPH), [Fig. 13, monotone](fig13_monotone.svg) \
         (TSPH with `limiter = \"monotone\"`), [Fig. 16](fig16.svg) (TG); deformed configuration: \
         [Fig. 14](fig14.svg), [Fig. 14, monotone](fig14_monotone.svg), [Fig. 17](fig17.svg); the T3 mesh: [Fig. 15](fig15.svg) \
         (each cell split along its \"/\" diagonal, from lower left to upper right: the band from A \
         runs across the diagonals, not along them).\n"
    );
    let rows = [sp_t, sp_m, sp_g].into_iter().filter_map(|d| {
        let s = &d.outcome.summary;
        s.band.as_ref().map(|b| {
            vec![
                label(&d.setup).split(',').next().unwrap_or("").to_string(),
                format!("{:e}", s.dt),
                s.steps.to_string(),
                format!("{:.1}", b.angle_deg),
                format!("{:.2}", b.contrast),
                format!("{:.3} m", b.width_at_quarter_height),
                format!("{:.3}", b.evp_max),
                format!("{:.2}", s.max_speed),
                b.first_yield_time.map_or("-".into(), |t| format!("{:.2}", t * 1e3)),
                format!("{:.3}", s.wall_seconds),
            ]
        })
    });
    let head = ["method", "dt [s]", "steps", "band angle [deg]", "contrast", "width at y = 0.25 m", "evp max", "max speed [m/s]", "first yield [ms]", "wall [s]"];
    table(&mut rep, &head, rows);
    plane_wave(cases, out, &mut rep, &t0)?;
    // Work-precision and Courant sweep on the elastic bar.
    say!("[{:5.1} s] work-precision study", t0.elapsed().as_secs_f64());
    let wp = work_precision(cases, out)?;
    say!("[{:5.1} s] Courant-number sweep", t0.elapsed().as_secs_f64());
    let cs = courant_sweep(cases, out)?;
    write_studies(&mut rep, out, &wp, &cs, &done)?;
    let total = t0.elapsed().as_secs_f64();
    let rep = rep.replacen(" in 0 s (", &format!(" in {total:.0} s ("), 1);
    let path = out.join("report.md");
    tsph_host::outputs::write::write_atomic(&path, rep.as_bytes()).map_err(run::io(&path))?;
    say!("[{total:5.1} s] report: {}", path.display());
    Ok(path)
}

fn machine() -> String {
    let cpu = std::fs::read_to_string("/proc/cpuinfo")
        .ok()
        .and_then(|c| c.lines().find(|l| l.starts_with("model name")).map(|l| l.split(':').nth(1).unwrap_or("").trim().to_string()))
        .unwrap_or_else(|| "unknown CPU".into());
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    format!("{cpu}, {cores} cores, one used")
}

/// One point of a study.
#[derive(Debug, Clone)]
struct Point {
    method: String,
    particles: usize,
    courant: f64,
    dt: f64,
    l1: Option<f64>,
    overshoot: Option<f64>,
    plateau: Option<f64>,
    wall: f64,
    note: String,
}

fn bar_point(cases: Option<&Path>, out: &Path, id: &str, method: &[&str], particles: usize, courant: f64) -> Result<Point, RunError> {
    // c = 200 m/s for the paper's material; dx = L / (particles - 1).
    let dt = courant * (1.0 / (particles - 1) as f64) / 200.0;
    let mut set: Vec<String> = method.iter().map(|s| s.to_string()).collect();
    set.push(format!("geometry.particles={particles}"));
    set.push(format!("time.dt={dt:e}"));
    set.push("time.allow_unstable=true".into());
    let l = tsph_host::case::shipped::load(cases, "bar_elastic.toml", &set)?;
    let mut s = setup::prepare(&l)?;
    s.name = id.to_string();
    let name = label(&s).split(',').next().unwrap_or("").to_string();
    let dir = out.join("runs").join("studies").join(id);
    // A point of the study: the metrics of sigma(L, t), if any, the time, or a note.
    let point = |m: Option<tsph_host::outputs::metrics::Metrics>, wall: f64, note: String| Point {
        method: name.clone(),
        particles,
        courant,
        dt,
        l1: m.map(|m| m.l1),
        overshoot: m.map(|m| m.overshoot),
        plateau: m.map(|m| m.plateau),
        wall,
        note,
    };
    match run_case(&s, &dir) {
        // An unstable run may stay finite to the end: flag one whose speed exceeds ten times the
        // loading velocity (the exact solution never exceeds it).
        Ok(o) if o.summary.max_speed > 10.0 => Ok(point(None, f64::NAN, format!("unstable: max speed {:.1e} m/s", o.summary.max_speed))),
        Ok(o) => Ok(point(o.summary.metrics.get("sigma_L").map(|m| m.metrics), o.summary.wall_seconds, String::new())),
        Err(RunError::Numerical(msg)) => Ok(point(None, f64::NAN, format!("unstable: {}", msg.split(';').next().unwrap_or("")))),
        Err(e) => Err(e),
    }
}

fn work_precision(cases: Option<&Path>, out: &Path) -> Result<Vec<Point>, RunError> {
    let mut pts = Vec::new();
    let methods: [(&str, &[&str], &[f64]); 4] = [
        ("tsph", &[], &[0.99, 0.5]),
        ("monotone", &["scheme.limiter=monotone"], &[0.99, 0.5, 0.25]),
        ("tg", &["case.method=tg"], &[0.198, 0.5]),
        ("newmark", &["case.method=newmark"], &[0.158, 0.5, 1.0]),
    ];
    for (m, set, courants) in methods {
        for &c in courants {
            // dx halves from one lattice to the next, so at a fixed Courant number the pulse
            // lasts the same fraction of a step on all of them.
            for n in [100usize, 199, 397, 793] {
                let id = format!("wp_{m}_{n}_{c}");
                pts.push(bar_point(cases, out, &id, set, n, c)?);
            }
        }
    }
    Ok(pts)
}

fn courant_sweep(cases: Option<&Path>, out: &Path) -> Result<Vec<Point>, RunError> {
    let mut pts = Vec::new();
    let methods: [(&str, &[&str]); 4] = [
        ("tsph", &[]),
        ("monotone", &["scheme.limiter=monotone"]),
        ("tg", &["case.method=tg"]),
        ("tgl", &["case.method=tg", "fem.mass=lumped"]),
    ];
    for (m, set) in methods {
        // The limited scheme also at the small Courant numbers it is meant for.
        let low: &[f64] = if m == "monotone" { &[0.1, 0.2, 0.37] } else { &[] };
        for &c in low.iter().chain([0.25, 0.4, 0.5, 0.577, 0.6, 0.75, 0.9, 0.99, 1.0].iter()) {
            let id = format!("cs_{m}_{c}");
            pts.push(bar_point(cases, out, &id, set, 100, c)?);
        }
    }
    Ok(pts)
}

fn opt(x: Option<f64>, p: bool) -> String {
    match x {
        Some(v) if p => pct(v),
        Some(v) => format!("{v:.4}"),
        None => "-".into(),
    }
}

fn write_studies(rep: &mut String, out: &Path, wp: &[Point], cs: &[Point], done: &[Done]) -> Result<(), RunError> {
    let _ = writeln!(rep, "\n## Work-precision study: elastic bar, σ(L, t)\n");
    let _ = writeln!(
        rep,
        "L1 error against the CPU time of the time loop, over lattices of 100, 199, 397 and 793 \
         particles (dx halved each time), each method at its paper Courant number (TSPH 0.99, TG 0.198, Newmark 0.158: \
         the paper's time steps on the 100-particle bar) and at larger ones. See \
         [work_precision.svg](work_precision.svg).\n"
    );
    let rows = wp.iter().map(|p| {
        vec![
            p.method.clone(),
            p.courant.to_string(),
            p.particles.to_string(),
            format!("{:.3e}", p.dt),
            opt(p.l1, false),
            opt(p.overshoot, true),
            if p.wall.is_finite() { format!("{:.4}", p.wall) } else { p.note.clone() },
        ]
    });
    table(rep, &["method", "Courant", "particles", "dt [s]", "L1", "overshoot", "CPU [s]"], rows);
    // Plot: one series per (method, Courant).
    let mut series = Vec::new();
    let mut keys: Vec<(String, f64)> = Vec::new();
    for p in wp {
        if !keys.iter().any(|k| k.0 == p.method && k.1 == p.courant) {
            keys.push((p.method.clone(), p.courant));
        }
    }
    let palette = ["#1f77b4", "#aec7e8", "#2ca02c", "#98df8a", "#9467bd", "#c5b0d5", "#8c564b"];
    for (k, (m, c)) in keys.iter().enumerate() {
        series.push(Series {
            label: format!("{m}, C = {c}"),
            color: palette[k % palette.len()],
            dashed: *c > 0.6 && m != "TSPH",
            points: wp
                .iter()
                .filter(|p| &p.method == m && p.courant == *c && p.wall > 0.0)
                .filter_map(|p| p.l1.map(|l| (p.wall.max(1e-6), l)))
                .collect(),
        });
    }
    let plot = Plot {
        title: "Work-precision, elastic bar: L1 error of σ(L, t) against CPU time".into(),
        xlabel: "CPU time of the time loop [s] (log)".into(),
        ylabel: "relative L1 error (log)".into(),
        series,
        log_x: true,
        log_y: true,
    };
    write_plot(out, "work_precision.svg", &plot)?;
    // Cheapest method per accuracy target.
    let _ = writeln!(rep, "\nCheapest run that reaches a given accuracy:\n");
    for target in [0.1, 0.05, 0.02, 0.01] {
        let best = wp
            .iter()
            .filter(|p| p.l1.is_some_and(|l| l <= target) && p.wall.is_finite())
            .min_by(|a, b| a.wall.total_cmp(&b.wall));
        let per_method: Vec<String> = ["TSPH", "TSPH monotone", "TG", "Newmark"]
            .iter()
            .map(|m| {
                wp.iter()
                    .filter(|p| p.method == *m && p.l1.is_some_and(|l| l <= target) && p.wall.is_finite())
                    .min_by(|a, b| a.wall.total_cmp(&b.wall))
                    .map_or(format!("{m}: not reached"), |p| format!("{m}: {:.4} s ({} particles, C = {})", p.wall, p.particles, p.courant))
            })
            .collect();
        let _ = writeln!(
            rep,
            "- L1 <= {target}: {}; {}.",
            best.map_or("no run".into(), |p| format!("**{}** ({} particles, C = {}, {:.4} s)", p.method, p.particles, p.courant, p.wall)),
            per_method.join("; ")
        );
    }
    let _ = writeln!(rep, "\n## Courant-number sweep: elastic bar, 100 particles\n");
    let _ = writeln!(
        rep,
        "`C = c dt / dx`. TSPH and the lumped TG are stable up to 1 (von Neumann), the \
         consistent-mass TG up to `1/sqrt(3) = 0.577`; runs above a limit are made with \
         `time.allow_unstable = true` and marked when they blow up. See \
         [courant_sweep.svg](courant_sweep.svg).\n"
    );
    let rows = cs.iter().map(|p| {
        vec![
            p.method.clone(),
            p.courant.to_string(),
            format!("{:.3e}", p.dt),
            if p.note.is_empty() { opt(p.l1, false) } else { p.note.clone() },
            opt(p.plateau, true),
            opt(p.overshoot, true),
        ]
    });
    table(rep, &["method", "C", "dt [s]", "L1", "plateau", "overshoot"], rows);
    let mut series = Vec::new();
    for (k, m) in ["TSPH", "TG", "TG (lumped)", "TSPH monotone"].iter().enumerate() {
        for (what, dashed) in [("L1", false), ("overshoot", true)] {
            series.push(Series {
                label: format!("{m}: {what}"),
                color: COLORS[k],
                dashed,
                points: cs
                    .iter()
                    .filter(|p| p.method == *m)
                    .filter_map(|p| {
                        let v = if what == "L1" { p.l1 } else { p.overshoot };
                        v.filter(|x| *x < 2.0).map(|v| (p.courant, v))
                    })
                    .collect(),
            });
        }
    }
    let plot = Plot {
        title: "Courant-number sweep, elastic bar (100 particles)".into(),
        xlabel: "Courant number c dt / dx".into(),
        ylabel: "L1 error, overshoot (fraction of the peak)".into(),
        series,
        ..Default::default()
    };
    write_plot(out, "courant_sweep.svg", &plot)?;
    findings(rep, wp, cs, done);
    Ok(())
}

fn findings(rep: &mut String, wp: &[Point], cs: &[Point], done: &[Done]) {
    let by = |id: &str| done.iter().find(|d| d.setup.name == id);
    let m = |id: &str, probe: &str| by(id).and_then(|d| d.outcome.summary.metrics.get(probe)).map(|m| m.metrics);
    let _ = writeln!(rep, "\n## Findings (measured in this run)\n");
    if let (Some(t), Some(g), Some(n)) = (
        m("bar_elastic_tsph", "sigma_L"),
        m("bar_elastic_tg", "sigma_L"),
        m("bar_elastic_newmark", "sigma_L"),
    ) {
        let _ = writeln!(
            rep,
            "- **Oscillations at the front, elastic bar, paper time steps.** Overshoot / undershoot / \
             plateau error: TSPH {} / {} / {}, TG {} / {} / {}, Newmark {} / {} / {}. {}",
            pct(t.overshoot), pct(t.undershoot), pct(t.plateau),
            pct(g.overshoot), pct(g.undershoot), pct(g.plateau),
            pct(n.overshoot), pct(n.undershoot), pct(n.plateau),
            if t.overshoot < g.overshoot && t.overshoot < n.overshoot && t.l1 < g.l1 && t.l1 < n.l1 {
                "The paper's qualitative finding holds: TSPH oscillates least and is the most accurate; it is not free of oscillations."
            } else {
                "The paper's qualitative finding does not fully hold here: see the table."
            }
        );
        let _ = writeln!(rep, "- L1 errors at the paper's time steps: TSPH {:.4}, TG {:.4}, Newmark {:.4}.", t.l1, g.l1, n.l1);
    }
    // Efficiency claim: TSPH at 5e-5 vs the best TG on 100 particles.
    let tsph = cs.iter().find(|p| p.method == "TSPH" && (p.courant - 0.99).abs() < 1e-9);
    // TG on the same 100-particle lattice: the sweep's stable runs and the paper's step.
    let tg_ok: Vec<&Point> = cs
        .iter()
        .chain(wp.iter().filter(|p| p.particles == 100))
        .filter(|p| p.method == "TG" && p.l1.is_some() && p.courant <= 0.577 + 1e-9)
        .collect();
    if let Some(t) = tsph {
        let best = tg_ok.iter().min_by(|a, b| a.l1.unwrap_or(9.0).total_cmp(&b.l1.unwrap_or(9.0)));
        if let (Some(tl), Some(b)) = (t.l1, best) {
            let reach = tg_ok.iter().filter(|p| p.l1.is_some_and(|l| l <= tl)).max_by(|a, b| a.dt.total_cmp(&b.dt));
            let _ = writeln!(
                rep,
                "- **The paper's efficiency claim** (TSPH runs at a 5x larger time step for the same \
                 accuracy): TSPH at dt = {:.2e} s reaches L1 {:.4}; TG's best stable run on the same \
                 lattice reaches L1 {:.4} at dt = {:.2e} s (C = {}). {}",
                t.dt,
                tl,
                b.l1.unwrap_or(f64::NAN),
                b.dt,
                b.courant,
                match reach {
                    Some(r) => format!("TG reaches TSPH's accuracy at dt = {:.2e} s: a ratio of {:.1}.", r.dt, t.dt / r.dt),
                    None => format!(
                        "TG does not reach TSPH's accuracy at any stable time step on this lattice; at the paper's TG step (1e-5 s) the ratio of time steps is {:.1} and TSPH is also the more accurate.",
                        t.dt / 1e-5
                    ),
                }
            );
        }
    }
    let below = cs.iter().filter(|p| p.method == "TSPH" && p.courant < 0.95).filter_map(|p| p.overshoot).fold(0.0_f64, f64::max);
    let _ = writeln!(
        rep,
        "- **\"No dispersion\"** holds for TSPH only near C = 1: its overshoot is {} at C = 0.99 and up to {} below C = 0.95 (the dispersion of a Lax-Wendroff-type scheme); at C = 1 it is exact.",
        opt(cs.iter().find(|p| p.method == "TSPH" && (p.courant - 0.99).abs() < 1e-9).and_then(|p| p.overshoot), true),
        pct(below)
    );
    // The limited scheme.
    let mono: Vec<&Point> = cs.iter().filter(|p| p.method == "TSPH monotone" && p.l1.is_some()).collect();
    if let (Some(first), Some(last)) = (mono.first(), mono.last()) {
        let worst = mono.iter().filter_map(|p| p.overshoot).fold(0.0_f64, f64::max);
        let l1s: Vec<String> = mono.iter().map(|p| format!("{:.4} (C = {})", p.l1.unwrap_or(f64::NAN), p.courant)).collect();
        let _ = writeln!(
            rep,
            "- **The monotone scheme** (`limiter = \"monotone\"`, TVD-limited half step) from C = {} to {}: largest overshoot {}; L1 {}.",
            first.courant,
            last.courant,
            pct(worst),
            l1s.join(", ")
        );
    }
    // Convergence.
    for m in ["TSPH", "TSPH monotone", "TG", "Newmark"] {
        let mut v: Vec<&Point> = wp.iter().filter(|p| p.method == m && p.l1.is_some()).collect();
        v.sort_by_key(|p| p.particles);
        let c0 = v.first().map(|p| p.courant).unwrap_or(0.0);
        let seq: Vec<String> = v.iter().filter(|p| p.courant == c0).map(|p| format!("{:.4}", p.l1.unwrap_or(f64::NAN))).collect();
        let _ = writeln!(rep, "- Convergence, {m} at C = {c0}, 100/199/397/793 particles: L1 = {}.", seq.join(", "));
    }
}

/// The laterally confined plane wave (`plane_wave_2d.toml`) with both schemes at the paper's 2D
/// time step (P-wave Courant number 0.37) and at 0.99, against its exact solution: the 1D bar's
/// with the P-wave modulus.
fn plane_wave(cases: Option<&Path>, out: &Path, rep: &mut String, t0: &Instant) -> Result<(), RunError> {
    println!("[{:5.1} s] plane wave", t0.elapsed().as_secs_f64());
    let (e, nu, rho) = (8e7, 0.3, 2000.0);
    let m = e * (1.0 - nu) / ((1.0 + nu) * (1.0 - 2.0 * nu));
    let bar = tsph_host::outputs::analytic::ElasticBar { length: 1.0, density: rho, young: m, v0: 1.0, duration: 2e-3 };
    let dy = 1.0 / 40.0;
    let _ = writeln!(rep, "\n## A plane wave in 2D: the specimen's lattice, both x faces symmetric\n");
    let _ = writeln!(
        rep,
        "`plane_wave_2d.toml`: 21 x 41 particles, top pushed down at 1 m/s for 2 ms, bottom fixed, \
         elastic. Its exact solution is the 1D bar's with the P-wave modulus `E (1 - nu) / ((1 + nu)(1 - 2 nu))`; \
         `syy` at the bottom centre against it. See [plane_wave.svg](plane_wave.svg).\n"
    );
    let mut rows = Vec::new();
    let mut series = vec![tsph_host::outputs::bar::reference_series(&|t| bar.stress(1.0, t), 10e-3, 1e-3)];
    for (k, (courant, lim)) in [(0.37, "none"), (0.37, "monotone"), (0.99, "none"), (0.99, "monotone")].into_iter().enumerate() {
        let dt = courant * dy / bar.c();
        let set = vec![format!("time.dt={dt:e}"), format!("scheme.limiter={lim}")];
        let id = format!("plane_wave_{lim}_{courant}");
        let l = tsph_host::case::shipped::load(cases, "plane_wave_2d.toml", &set)?;
        let mut setup = setup::prepare(&l)?;
        setup.name = id.clone();
        let o = run_case(&setup, &out.join("runs").join(&id))?;
        let i = setup.probes.iter().position(|p| p.name == "syy_bottom").unwrap_or(0);
        let samples: Vec<(f64, f64)> = o.history.iter().map(|(t, r)| (*t, r[i])).collect();
        if let Some(mt) = tsph_host::outputs::metrics::compare(&samples, 10e-3, |t| bar.stress(1.0, t)) {
            rows.push(vec![
                lim.to_string(),
                courant.to_string(),
                format!("{dt:.3e}"),
                format!("{:.4}", mt.l1),
                pct(mt.plateau),
                pct(mt.overshoot),
                pct(mt.undershoot),
            ]);
        }
        series.push(Series {
            label: format!("{lim}, C = {courant}"),
            color: COLORS[k % COLORS.len()],
            dashed: courant > 0.5,
            points: samples.iter().map(|(t, y)| (t * 1e3, y * 1e-3)).collect(),
        });
    }
    let plot = Plot {
        title: "Plane wave in 2D: syy at the bottom centre".into(),
        xlabel: "time t [ms]".into(),
        ylabel: "stress syy [kPa] (tension positive)".into(),
        series,
        ..Default::default()
    };
    table(rep, &["scheme", "C", "dt [s]", "L1", "plateau", "overshoot", "undershoot"], rows);
    write_plot(out, "plane_wave.svg", &plot)
}
