//! `sphview run`: simulate headless, optionally store the run, print a summary.
//!
//! With `--out DIR` the states go into the stored run `DIR/run.sphrun` (see
//! [`crate::io::run_file`]), which `replay`, `pov`, `render` and `export` read; with
//! `--format` each state is also written as its own file. Everything that can fail
//! before the first step (the scene, the backend, the GPU) is tried before an earlier
//! run in `DIR` is replaced; the folder is locked while the run writes into it.
//!
//! Every output interval the health check ([`crate::sim::health`]) looks at the
//! particles; the first violation stops the run, with the states before it stored.

use super::bounds;
use super::progress::Progress;
use crate::drive::{Choice, DriveError, Engine, Outputs, Source, Stop, Tick, check_steps, drive, start};
use crate::io::manifest::Manifest;
use crate::io::output::remove_stale_temporaries;
use crate::io::run_file::{RunFolder, RunWriter};
use crate::io::state_file::{self, Format};
use crate::sim::diagnostics::Diagnostics;
use crate::sim::solver::Solver;
use anyhow::{Context, bail};
use clap::{Args, ValueEnum};
use indicatif::ProgressBar;
use std::path::PathBuf;

#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum Backend {
    Cpu,
    Gpu,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum, Default)]
pub enum Precision {
    #[default]
    F32,
    F64,
}

/// The engine `--backend` and `--precision` ask for: by default the GPU when it can run
/// the scene, else the CPU (f64 is the CPU's only).
fn choice(backend: Option<Backend>, precision: Precision) -> anyhow::Result<Choice> {
    Ok(match (backend, precision) {
        (Some(Backend::Gpu), Precision::F64) => bail!("the GPU backend computes in f32 only"),
        (Some(Backend::Gpu), Precision::F32) => Choice::Only(Engine::Gpu),
        (Some(Backend::Cpu), Precision::F32) => Choice::Only(Engine::CpuF32),
        (_, Precision::F64) => Choice::Only(Engine::CpuF64),
        (None, Precision::F32) => Choice::Auto,
    })
}

#[derive(Args, Debug, Default)]
pub struct RunArgs {
    /// Scene file (TOML); the built-in default scene when left out.
    pub scene: Option<PathBuf>,
    /// Backend (default: gpu when an adapter exists, else cpu with a note).
    #[arg(long, value_enum)]
    pub backend: Option<Backend>,
    /// Precision of the CPU backend.
    #[arg(long, value_enum, default_value_t)]
    pub precision: Precision,
    /// Simulate until this time, s (default: the scene's duration).
    #[arg(long, allow_negative_numbers = true, conflicts_with = "steps", value_parser = bounds::time)]
    pub until: Option<f64>,
    /// Simulate this many steps.
    #[arg(long, allow_negative_numbers = true, value_parser = bounds::count::<u64>(0..=u64::MAX))]
    pub steps: Option<u64>,
    /// Store the run in this folder (run.sphrun) at the scene's output rate.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Also write each state as its own file in this format (state_NNNNNN.EXT).
    #[arg(long, value_enum, requires = "out")]
    pub format: Option<Format>,
    /// Worker threads of the CPU backend (default: all cores).
    #[arg(long, allow_negative_numbers = true, value_parser = bounds::count::<usize>(1..=4096))]
    pub threads: Option<usize>,
    /// Print a line of diagnostics every this many simulated seconds.
    #[arg(long, allow_negative_numbers = true, value_parser = bounds::positive)]
    pub log_every: Option<f64>,
    /// No progress bar.
    #[arg(long)]
    pub quiet: bool,
    /// Go on, with a warning, past a broken physics rule of the health check
    /// (docs/health.md, "Physics rules"; the scene field `allow_unphysical`).
    #[arg(long)]
    pub allow_unphysical: bool,
}

pub fn run(a: &RunArgs) -> anyhow::Result<()> {
    let source = Source::open(a.scene.as_deref())?.allowing_unphysical(a.allow_unphysical);
    let Source::Scene { scene, text, .. } = &source else {
        bail!("{}: `run` simulates a scene; this is a stored run (see `sphview replay`)", source.name());
    };
    let params = source.params();
    // The drive goes by simulated time: `--steps N` is the time of N steps of the
    // scene's fixed dt.
    let until = match (a.steps, a.until) {
        (Some(n), _) => n as f64 * params.dt,
        (None, Some(t)) => params.end_time(t),
        (None, None) => params.end_time(params.duration),
    };
    // Whole output intervals (at least one); beyond u64 (a huge --log-every) only the
    // last line.
    let log_every = a.log_every.map(|t| (params.period(t) / params.output_period() - 1e-9).ceil().max(1.0) as u64);
    check_steps(&params, 0.0, until)?;
    let choice = choice(a.backend, a.precision)?;
    let mut builder = rayon::ThreadPoolBuilder::new();
    if let Some(t) = a.threads {
        builder = builder.num_threads(t);
    }
    let pool = builder.build().context("cannot start worker threads")?;
    let folder = a.out.as_deref().map(RunFolder::lock).transpose()?;
    pool.install(|| {
        let mut run = start(scene, choice, None)?;
        for n in &run.notes {
            note!("{n}");
        }
        let mut stored = match &folder {
            Some(f) => {
                let w = RunWriter::create(&f.run_path(), text, scene.dimension, run.particles)?;
                let old = f.remove_old_states()?;
                if old > 0 {
                    note!("note: removed {old} state files of an earlier run from {}", f.dir().display());
                }
                let stale = remove_stale_temporaries(f.dir())?;
                if stale > 0 {
                    note!("note: removed {stale} temporaries a killed writer left in {}", f.dir().display());
                }
                // The earlier run's exports and frames are not this run's.
                let mut manifest = Manifest::load(f.dir())?;
                let derived = manifest.remove_except(&[f.run_path()], &|_| true)?;
                if derived > 0 {
                    note!(
                        "note: removed {derived} files (exports, frames) made from an earlier run in {}",
                        f.dir().display()
                    );
                }
                manifest.add(&f.run_path(), false);
                manifest.save()?;
                Some(w)
            }
            None => None,
        };
        outln!("scene      {}", if scene.title.is_empty() { "(untitled)" } else { &scene.title })?;
        outln!("backend    {}", run.solver.describe())?;
        let mut watch = Progress::interruptible(a.quiet);
        let bar = watch.bar.clone();
        let out = Outputs { states: false, file: stored.as_mut() };
        let report = drive(&mut run, until, out, &mut watch, &mut |solver, tick: Tick<'_>| {
            after_stretch(solver, &tick, a, log_every, &bar).map_err(|e| DriveError::Caller(e.into()))
        });
        bar.finish_and_clear();
        let report = report?;
        let d = run.solver.diagnostics()?;
        print_summary(&d, run.solver.steps(), report.wall, run.solver.time())?;
        for line in run.solver.report() {
            outln!("{line}")?;
        }
        if let Some(w) = &stored {
            outln!("states     {} stored in {}", report.states, w.path().display())?;
            if let Some(format) = a.format {
                outln!("           and as state_NNNNNN.{} files", format.extension())?;
            }
        }
        match report.stop {
            None => Ok(()),
            Some(Stop::Health(e)) => bail!("the run was stopped by its health check: {e}"),
            Some(Stop::Interrupted) => {
                bail!("interrupted at t = {:.4} s (step {})", run.solver.time(), run.solver.steps())
            }
        }
    })
}

/// After each stretch: the state file of a stored state, the log line (every
/// `log_every`-th output time, and the end).
fn after_stretch(
    solver: &mut dyn Solver,
    tick: &Tick<'_>,
    a: &RunArgs,
    log_every: Option<u64>,
    bar: &ProgressBar,
) -> anyhow::Result<()> {
    if let (Some((i, state)), Some(dir), Some(format)) = (tick.state, &a.out, a.format) {
        state_file::write(&state_file::numbered_path(dir, i, format), state, format)?;
    }
    if let Some(every) = log_every
        && tick.done > 0.0
        && (tick.output.is_some_and(|k| k.is_multiple_of(every)) || tick.end)
    {
        bar.suspend(|| log_line(solver))?;
    }
    Ok(())
}

fn log_line(solver: &mut dyn Solver) -> anyhow::Result<()> {
    let d = solver.diagnostics()?;
    let c = d.centre_of_mass;
    outln!(
        "t {:9.4}  KE {:.4e}  PE {:.4e}  com [{:.4}, {:.4}, {:.4}]  rg {:.4}  compression max {:.2} % mean {:.3} %  under-dense {:.1} %  vmax {:.3}  out {}",
        d.time,
        d.kinetic_energy,
        d.potential_energy,
        c[0],
        c[1],
        c[2],
        d.radius_of_gyration,
        100.0 * d.max_compression,
        100.0 * d.mean_compression,
        100.0 * d.under_dense_fraction,
        d.max_speed,
        d.outside
    )
}

fn print_summary(d: &Diagnostics, steps: u64, wall: f64, time: f64) -> anyhow::Result<()> {
    let per_s = |x: f64| if wall > 0.0 { x / wall } else { f64::INFINITY };
    outln!("particles  {}", d.particles)?;
    outln!("steps      {steps} ({time:.4} s simulated)")?;
    outln!("wall time  {wall:.3} s")?;
    outln!("steps/s    {:.1}", per_s(steps as f64))?;
    outln!("particle-steps/s  {:.4e}", per_s(steps as f64 * d.particles as f64))?;
    outln!("simulated s per wall s  {:.4}", per_s(time))?;
    outln!(
        "compression    max {:.3} %, mean {:.4} % (ρ/ρ0 − 1 above 0)",
        100.0 * d.max_compression,
        100.0 * d.mean_compression
    )?;
    outln!("under-dense    {:.2} % of the particles below 0.99 ρ0 (free surface)", 100.0 * d.under_dense_fraction)?;
    // Diagnostics leave non-finite particles out of the sums: say so rather than print
    // the finite particles' figures as if they were all.
    let of_finite = if d.non_finite > 0 {
        format!(" (of the finite particles; {} not finite)", d.non_finite)
    } else {
        String::new()
    };
    outln!("max speed  {:.4} m/s{of_finite}", d.max_speed)?;
    outln!("kinetic energy    {:.6e} J{of_finite}", d.kinetic_energy)?;
    outln!("potential energy  {:.6e} J", d.potential_energy)?;
    outln!("outside container {}", d.outside)?;
    outln!("non-finite        {}", d.non_finite)
}
