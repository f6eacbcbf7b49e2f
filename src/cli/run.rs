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

use super::{interrupt, load_scene_text};
use crate::io::run_file::{Ending, RunEnd, RunFolder, RunWriter};
use crate::io::state_file::{self, Format};
use crate::scene::init;
use crate::sim::cpu::CpuSolver;
use crate::sim::diagnostics::Diagnostics;
use crate::sim::health::{self, Health, HealthError};
use crate::sim::limits::cfl_speed;
use crate::sim::params::Params;
use crate::sim::solver::Solver;
use anyhow::{Context, bail};
use clap::{Args, ValueEnum};
use indicatif::{ProgressBar, ProgressStyle};
use std::path::PathBuf;
use std::time::Instant;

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
    #[arg(long, conflicts_with = "steps")]
    pub until: Option<f64>,
    /// Simulate this many steps.
    #[arg(long)]
    pub steps: Option<u64>,
    /// Store the run in this folder (run.sphrun) at the scene's output rate.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Also write each state as its own file in this format (state_NNNNNN.EXT).
    #[arg(long, value_enum, requires = "out")]
    pub format: Option<Format>,
    /// Worker threads of the CPU backend (default: all cores).
    #[arg(long)]
    pub threads: Option<usize>,
    /// Print a line of diagnostics every this many simulated seconds.
    #[arg(long)]
    pub log_every: Option<f64>,
    /// No progress bar.
    #[arg(long)]
    pub quiet: bool,
}

pub fn run(a: &RunArgs) -> anyhow::Result<()> {
    let (scene, text) = load_scene_text(a.scene.as_ref())?;
    let params = Params::new(&scene);
    let steps = match (a.steps, a.until) {
        (Some(n), _) => n,
        (None, Some(t)) if t.is_finite() && t >= 0.0 => params.steps_for(t),
        (None, Some(t)) => bail!("--until must be a time ≥ 0, got {t}"),
        (None, None) => params.steps_for(params.duration),
    };
    let log_every = match a.log_every {
        Some(t) if t.is_finite() && t > 0.0 => {
            // Whole output intervals; beyond u64 (a huge --log-every) only the last line.
            let interval = params.output_interval();
            Some(params.steps_for(t).max(1).div_ceil(interval).saturating_mul(interval))
        }
        Some(t) => bail!("--log-every must be a time > 0, got {t}"),
        None => None,
    };
    let mut builder = rayon::ThreadPoolBuilder::new();
    if let Some(t) = a.threads {
        if t == 0 {
            bail!("--threads must be ≥ 1");
        }
        builder = builder.num_threads(t);
    }
    let pool = builder.build().context("cannot start worker threads")?;
    let folder = a.out.as_deref().map(RunFolder::lock).transpose()?;
    pool.install(|| {
        let points = init::lattice_points(&scene);
        let gpu = super::adapters::gpu_for_run(a.backend, a.precision == Precision::F64, &params, &points)?;
        let f32_solver = gpu.is_some() || a.precision == Precision::F32;
        let mut solver: Box<dyn Solver> = match (gpu, a.precision) {
            (Some(g), _) => Box::new(g),
            (None, Precision::F32) => Box::new(CpuSolver::<f32>::new(params.clone(), &points)),
            (None, Precision::F64) => Box::new(CpuSolver::<f64>::new(params.clone(), &points)),
        };
        if f32_solver {
            for w in health::f32_warnings(&params) {
                note!("warning: {w}");
            }
        }
        let mut stored = match &folder {
            Some(f) => {
                let w = RunWriter::create(&f.run_path(), &text, scene.dimension, points.len())?;
                let old = f.remove_old_states()?;
                if old > 0 {
                    note!("note: removed {old} state files of an earlier run from {}", f.dir().display());
                }
                Some(w)
            }
            None => None,
        };
        if init::starts_moving(&scene) {
            solver.set_velocities(&init::initial_velocities(&scene))?;
        }
        outln!("scene      {}", if scene.title.is_empty() { "(untitled)" } else { &scene.title })?;
        outln!("backend    {}", solver.describe())?;
        interrupt::install();
        let health = Health::new(&scene, &params, points.len());
        let plan = RunPlan { steps, log_every, health };
        simulate(solver.as_mut(), &plan, a, stored.as_mut())
    })
}

/// What `simulate` does: steps, log lines, bounds.
struct RunPlan {
    steps: u64,
    /// Steps between log lines, a multiple of the output interval.
    log_every: Option<u64>,
    health: Health,
}

/// Steps the solver, checking its health and writing states at the output rate, then
/// writes the end record and prints the summary.
fn simulate(
    solver: &mut dyn Solver,
    plan: &RunPlan,
    a: &RunArgs,
    mut stored: Option<&mut RunWriter>,
) -> anyhow::Result<()> {
    let steps = plan.steps;
    let interval = solver.params().output_interval();
    let bar = if a.quiet { ProgressBar::hidden() } else { ProgressBar::new(steps) };
    bar.set_style(
        ProgressStyle::with_template("{bar:40} {pos}/{len} steps  t = {msg}  {per_sec}  eta {eta}")
            .expect("a valid progress template"),
    );
    let mut watch = SpeedWatch { limit: cfl_speed(solver.params()), warned: false };
    let mut written = 0;
    // The health check, then the state stored: a state that fails is not stored.
    let mut checked = |solver: &mut dyn Solver, store: bool| -> anyhow::Result<Option<HealthError>> {
        if let Err(e) = plan.health.check(&solver.health()?) {
            return Ok(Some(e));
        }
        if let (Some(run), true) = (stored.as_deref_mut(), store) {
            let state = solver.state()?;
            run.append(&state)?;
            if let (Some(dir), Some(format)) = (&a.out, a.format) {
                state_file::write(&state_file::numbered_path(dir, written, format), &state, format)?;
            }
            written += 1;
        }
        Ok(None)
    };
    let start = Instant::now();
    let mut ending = checked(solver, true)?.map(Stop::Health);
    let mut done = 0;
    while done < steps && ending.is_none() {
        if interrupt::requested() {
            ending = Some(Stop::Interrupted);
            break;
        }
        let n = interval.min(steps - done);
        solver.advance(n)?;
        done += n;
        let at_output = done % interval == 0;
        if at_output || done == steps {
            ending = checked(solver, at_output)?.map(Stop::Health);
        }
        if let Some(every) = plan.log_every
            && ending.is_none()
            && (done % every == 0 || done == steps)
        {
            bar.suspend(|| log_line(solver, &mut watch))?;
        }
        bar.set_position(done);
        bar.set_message(format!("{:.3} s", solver.time()));
    }
    let wall = start.elapsed().as_secs_f64();
    bar.finish_and_clear();
    let end = RunEnd {
        ending: match &ending {
            None => Ending::Planned,
            Some(Stop::Health(e)) => Ending::Stopped(e.to_string()),
            Some(Stop::Interrupted) => Ending::Interrupted,
        },
        time: solver.time(),
        step: solver.steps(),
    };
    let path = stored.as_deref().map(|w| w.path().to_path_buf());
    if let Some(run) = stored {
        run.finish(&end)?;
    }
    let d = solver.diagnostics()?;
    watch.check(d.max_speed, d.time);
    print_summary(&d, solver.steps(), wall, solver.time())?;
    if let Some(path) = &path {
        outln!("states     {written} stored in {}", path.display())?;
        if let Some(format) = a.format {
            outln!("           and as state_NNNNNN.{} files", format.extension())?;
        }
    }
    match ending {
        None => Ok(()),
        Some(Stop::Health(e)) => bail!("the run was stopped by its health check: {e}"),
        Some(Stop::Interrupted) => bail!("interrupted at t = {:.4} s (step {})", end.time, end.step),
    }
}

/// Why a run stopped early.
enum Stop {
    Health(HealthError),
    Interrupted,
}

/// Warns once when a measured speed breaks the CFL bound the run started under
/// (docs/model.md, time integration); checked at the log lines and at the end.
struct SpeedWatch {
    limit: f64,
    warned: bool,
}

impl SpeedWatch {
    fn check(&mut self, speed: f64, time: f64) {
        if !self.warned && speed > self.limit {
            self.warned = true;
            note!(
                "warning: at t = {time:.4} s the speed {speed:.3} m/s breaks the CFL bound of dt, \
                 0.25 h/dt − c = {:.3} m/s; the run may be unstable (see `sphview check`)",
                self.limit
            );
        }
    }
}

fn log_line(solver: &mut dyn Solver, watch: &mut SpeedWatch) -> anyhow::Result<()> {
    let d = solver.diagnostics()?;
    watch.check(d.max_speed, d.time);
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
