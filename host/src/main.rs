//! `tsph`: run Taylor-SPH cases from TOML case files.

mod cli;

use clap::{Parser, Subcommand};
use std::path::PathBuf;
use std::process::ExitCode;
use tsph_host::case;
use tsph_host::{note, say};
use tsph_host::run::{self, RunError};
use tsph_host::case::setup;

#[derive(Parser)]
#[command(
    name = "tsph",
    version,
    about = "Taylor-SPH for shock waves in elasto-viscoplastic solids",
    long_about = "Taylor-SPH (Mabssout & Herreros 2011): two-step Taylor time integration with a \
corrected Lagrangian SPH on two particle sets, for stress-velocity elastodynamics with Perzyna \
viscoplasticity.\n\nUnits are SI throughout (m, s, kg, Pa); stress is tension positive.\n\n\
Exit codes: 0 success, 1 numerical failure or an output that could not be written (outputs up \
to the last good step are kept), 2 bad input (the message names the file, key and line; also a \
folder holding another run's files or in use by another run), 130 stopped by SIGINT, 143 by \
SIGTERM and 129 by SIGHUP, 128 + N by the other signals that would end the process (QUIT, USR1, USR2, ALRM, XCPU) \
(checkpoint and outputs written; `tsph resume DIR` continues). A closed stdout is not an \
error. See docs/outputs.md."
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Run one case file and write history.csv, summary.json and one SVG plot per probe.
    #[command(long_about = "Run one case file.\n\nWrites into DIR:\n  history.csv   header \
`t,<probe>,...`; t in s, then one column per probe in SI units (Pa, m/s)\n  summary.json  \
case, method, steps, dt, n_real, n_virtual, wall_seconds, max_speed, checksum (FNV-1a 64 of \
the probe samples), errors (L1 error of each probe with an analytical solution) and more\n  \
<probe>.svg   the probe against time, with the analytical solution where there is one\n\n\
Case files are TOML; see host/cases/ for the keys. Unknown keys are errors.\n\nDIR must be new \
or empty: a DIR holding another run's outputs is refused unless --force replaces them; a second \
run into a DIR in use fails at once (DIR/tsph.lock). Ctrl-C or SIGTERM ends the current step and \
keeps the work (exit 130 or 143; `tsph resume DIR` continues).")]
    Run {
        /// The case file (TOML).
        case: PathBuf,
        /// Output directory (created if missing).
        #[arg(long, value_name = "DIR")]
        out: PathBuf,
        /// Override a case-file key, e.g. `--set time.dt=2.5e-5` or `--set material.model=elastic`;
        /// an entry of an array of tables by its index from 0: `--set boundary[0].normal=-1e6`,
        /// `--set probe[1].x=0.05`, `--set boundary[3].time.frequency=200.0`. The value is one TOML
        /// value on one line (nothing after it); a bare word that is not valid TOML is a string.
        /// Repeatable. A key that does not exist, or an index past the file's tables, is an
        /// error, as in the file.
        #[arg(long = "set", value_name = "SECTION.KEY=VALUE")]
        set: Vec<String>,
        /// Write DIR/checkpoint.bin every N steps (versioned, checksummed); `tsph resume DIR`
        /// continues from it after a crash or a kill, with byte-identical outputs.
        #[arg(long, value_name = "N")]
        checkpoint_every: Option<u64>,
        /// Replace the outputs of an earlier run in DIR. Without it, a DIR that holds any is
        /// refused. Only the files that run's summary.json records as its own are deleted: a DIR
        /// holding any other file is refused.
        #[arg(long)]
        force: bool,
        /// No progress on stderr (errors are still printed).
        #[arg(long, short)]
        quiet: bool,
    },
    /// Dry run: validate a case (as `run` does, the particles set up too) and print its Courant
    /// numbers, stability limit, particle counts, steps, memory, every file the run writes with
    /// its size, and the run's wall time estimated on this machine (a few timed steps, outputs
    /// written into a temporary folder it removes); for a body, its particles and volumes against
    /// the shape's exact measure, and per material its particles and stability limit. Writes
    /// nothing else but the picture `--picture` asks for.
    Check {
        /// The case file (TOML).
        case: PathBuf,
        /// Override a case-file key, as for `run` (`section.key=value`, `section[i].key=value`).
        #[arg(long = "set", value_name = "SECTION.KEY=VALUE")]
        set: Vec<String>,
        /// Print one JSON object instead of the text: the numbers (counts, steps, dt, Courant
        /// numbers, the stability limit), the body's volumes, every report line by heading.
        #[arg(long)]
        json: bool,
        /// Also write the picture of the discretised body (SVG, as `body.svg` of a run: particles
        /// coloured by material, surface particles ringed; a 3D block's section) to FILE.
        #[arg(long, value_name = "FILE")]
        picture: Option<PathBuf>,
        /// Draw the surface particles' outward normals in the picture (as `output.normals`).
        #[arg(long, requires = "picture")]
        normals: bool,
    },
    /// Continue a run that was killed, from DIR/checkpoint.bin (written by `run
    /// --checkpoint-every N`). The case is rebuilt from the checkpoint, not from the case file as
    /// it may be now; history.csv and fields.csv come out byte-identical to an uninterrupted run.
    Resume {
        /// The output directory of the interrupted run.
        dir: PathBuf,
        /// No progress on stderr (errors are still printed).
        #[arg(long, short)]
        quiet: bool,
    },
    /// Deterministic benchmark: fixed workloads (1D bar, 2D specimen and scaled lattices, TSPH
    /// and Taylor-Galerkin), timed per particle-step, with a checksum of each result.
    Bench {
        /// Print one JSON object instead of a table.
        #[arg(long)]
        json: bool,
        /// Shorter workloads (a smoke test of the benchmark itself).
        #[arg(long)]
        quick: bool,
        /// Run only this workload (for instance `specimen_2d` under callgrind).
        #[arg(long, value_name = "NAME")]
        only: Option<String>,
        /// Run only this method's workloads: `tsph` (the paper's scheme), `tsph-monotone` (the default
        /// limited scheme, `scheme.limiter = "smooth"`; the name is from when the default was
        /// `monotone`), `tsph-f32` (the paper's scheme in single
        /// precision, 2D specimen lattices only) or `tg` (for instance the TSPH step alone under
        /// callgrind).
        #[arg(long, value_name = "METHOD", value_parser = cli::bench::METHODS)]
        method: Option<String>,
        /// Read the case files from DIR (default: the paper's cases built into tsph).
        #[arg(long, value_name = "DIR")]
        cases: Option<PathBuf>,
    },
    /// Reproduce the paper: every case with the paper's time steps, the counterparts of Fig. 3-10
    /// and 13-17, a work-precision study and a Courant-number sweep, and DIR/report.md.
    #[command(long_about = "Reproduce the paper.\n\nRuns every case of the paper with the paper's \
time steps (TSPH 5e-5 s; Taylor-Galerkin 1e-5 s elastic and 8e-6 s viscoplastic; Newmark 8e-6 s; \
2D TSPH 4e-5 s and TG 2e-5 s), writes DIR/figNN.svg for Fig. 3-10 and 13-17, a work-precision \
study and a Courant-number sweep of the elastic bar (work_precision.svg, courant_sweep.svg), each \
run's own outputs in DIR/runs/<id>/, and DIR/report.md with the tables and the findings. Prints \
progress as it goes.")]
    Paper {
        /// Output directory (created if missing).
        #[arg(long, value_name = "DIR")]
        out: PathBuf,
        /// Read the case files from DIR (default: the paper's cases built into tsph).
        #[arg(long, value_name = "DIR")]
        cases: Option<PathBuf>,
    },
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    match cli.command {
        Command::Bench { json, quick, only, method, cases } => match cli::bench::bench(cases.as_deref(), quick, !json, only.as_deref(), method.as_deref()) {
            Ok(r) => {
                if json {
                    say!("{}", serde_json::to_string_pretty(&r).unwrap_or_default());
                } else {
                    say!("machine: {}", r.machine);
                    say!("ns/p-step and p-steps/s: the fastest of {} batches; mean: over all timed steps", cli::bench::BATCHES);
                    for line in cli::bench::table(&r).lines() {
                        say!("{line}");
                    }
                }
                ExitCode::SUCCESS
            }
            Err(e) => failure(e),
        },
        Command::Paper { out, cases } => {
            let existed = out.exists();
            match cli::paper::paper(cases.as_deref(), &out) {
                Ok(_) => ExitCode::SUCCESS,
                Err(e) => {
                    if !existed {
                        remove_if_empty(&out);
                    }
                    failure(e)
                }
            }
        }
        Command::Run {
            case,
            out,
            set,
            checkpoint_every,
            force,
            quiet,
        } => {
            install_signals();
            if checkpoint_every == Some(0) {
                note!("error: --checkpoint-every must be at least 1");
                return ExitCode::from(2);
            }
            let result = case::load(&case, &set).map_err(RunError::Input).and_then(|l| {
                let s = setup::prepare(&l).map_err(RunError::Input)?;
                let c = run::Control {
                    checkpoint_every,
                    case_file: l.file.clone(),
                    case_text: l.text.clone(),
                    overrides: l.overrides.clone(),
                    resume: None,
                    force,
                };
                run::run_watched(&s, &out, &c, &mut cli::watch::Terminal::new(!quiet))
            });
            report(result, &out)
        }
        Command::Check { case, set, json, picture, normals } => {
            let r = case::load(&case, &set)
                .map_err(RunError::Input)
                .and_then(|l| setup::prepare(&l).map_err(RunError::Input))
                .and_then(|s| {
                    if let Some(p) = &picture {
                        tsph_host::run::check::picture(&s, p, normals || s.normals)?;
                    }
                    if json {
                        tsph_host::run::check::check_json(&s).map(|v| v.to_string())
                    } else {
                        tsph_host::run::check::check(&s)
                    }
                });
            match r {
                Ok(text) => {
                    say!("{}", text.trim_end());
                    ExitCode::SUCCESS
                }
                Err(e) => failure(e),
            }
        }
        Command::Resume { dir, quiet } => {
            if let Some(m) = tsph_host::run::resume::completed(&dir) {
                say!("{m}");
                return ExitCode::SUCCESS;
            }
            install_signals();
            let result = tsph_host::run::checkpoint::Checkpoint::load(&dir)
                .map_err(|m| {
                    RunError::Input(case::InputError {
                        location: String::new(),
                        message: m,
                    })
                })
                .and_then(|k| {
                    let l = case::parse(k.case_file.clone(), k.case_text.clone(), &k.overrides)
                        .map_err(RunError::Input)?;
                    let s = setup::prepare(&l).map_err(RunError::Input)?;
                    let c = run::Control {
                        checkpoint_every: (k.every > 0).then_some(k.every),
                        case_file: k.case_file.clone(),
                        case_text: k.case_text.clone(),
                        overrides: k.overrides.clone(),
                        resume: Some(k),
                        force: false,
                        };
                    run::run_watched(&s, &dir, &c, &mut cli::watch::Terminal::new(!quiet))
                });
            report(result, &dir)
        }
    }
}

fn report(result: Result<run::Outcome, RunError>, out: &std::path::Path) -> ExitCode {
    match result {
        Ok(o) => {
            let s = &o.summary;
            say!(
                "{}: {} steps of {:e} s, {} real + {} virtual particles, {:.3} s",
                s.case, s.steps, s.dt, s.n_real, s.n_virtual, s.wall_seconds
            );
            for (probe, m) in &s.metrics {
                say!(
                    "  {probe}: L1 {:.4}, plateau {:.4}, overshoot {:.4}, undershoot {:.4} (vs {})",
                    m.metrics.l1, m.metrics.plateau, m.metrics.overshoot, m.metrics.undershoot, m.reference
                );
            }
            say!("  checksum {}  -> {}", s.checksum, out.display());
            ExitCode::SUCCESS
        }
        Err(e) => failure(e),
    }
}

/// Prints the error and gives its exit code: 2 for bad input, 130 or 143 for an interrupt, 1
/// otherwise.
fn failure(e: RunError) -> ExitCode {
    note!("error: {e}");
    match e {
        RunError::Input(_) => ExitCode::from(2),
        RunError::Interrupted(sig, _) => ExitCode::from(sig.exit_code()),
        _ => ExitCode::from(1),
    }
}

/// Removes `dir` (and its `runs/` folder) if a failing command left them empty.
fn remove_if_empty(dir: &std::path::Path) {
    let _ = std::fs::remove_dir(dir.join("runs"));
    let _ = std::fs::remove_dir(dir);
}

/// SIGINT, SIGTERM, SIGHUP and the other terminating signals (QUIT, USR1, USR2, ALRM, XCPU) stop a
/// run after the current step, with its work kept.
fn install_signals() {
    if let Err(e) = cli::signals::install() {
        note!("warning: cannot install the SIGINT/SIGTERM handlers ({e}): an interrupt ends the run without a checkpoint");
    }
}
