//! `sphview run`: simulate headless, optionally store the run, print a summary.
//!
//! With `--out DIR` the states go into the stored run `DIR/run.sphrun` (see
//! [`crate::io::run_file`]), which `replay`, `pov`, `render` and `export` read; with
//! `--format` each state is also written as its own file.

use super::load_scene_text;
use crate::io::run_file::{self, RunWriter};
use crate::io::state_file::{self, Format};
use crate::sim::cpu::CpuSolver;
use crate::sim::diagnostics::Diagnostics;
use crate::sim::init;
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
    if let Some(dir) = &a.out {
        std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
    }
    let mut builder = rayon::ThreadPoolBuilder::new();
    if let Some(t) = a.threads {
        if t == 0 {
            bail!("--threads must be ≥ 1");
        }
        builder = builder.num_threads(t);
    }
    let pool = builder.build().context("cannot start worker threads")?;
    pool.install(|| {
        let points = init::lattice_points(&scene);
        let mut stored = match &a.out {
            Some(dir) => Some(RunWriter::create(&dir.join(run_file::FILE_NAME), &text, scene.dimension, points.len())?),
            None => None,
        };
        let gpu = super::adapters::gpu_for_run(a.backend, a.precision == Precision::F64, &params, &points)?;
        let mut solver: Box<dyn Solver> = match (gpu, a.precision) {
            (Some(g), _) => Box::new(g),
            (None, Precision::F32) => Box::new(CpuSolver::<f32>::new(params, &points)),
            (None, Precision::F64) => Box::new(CpuSolver::<f64>::new(params, &points)),
        };
        if init::starts_moving(&scene) {
            solver.set_velocities(&init::initial_velocities(&scene))?;
        }
        println!("scene      {}", if scene.title.is_empty() { "(untitled)" } else { &scene.title });
        println!("backend    {}", solver.describe());
        simulate(solver.as_mut(), steps, a, stored.as_mut())
    })
}

/// Steps the solver, writing states at the output rate, then prints the summary.
fn simulate(
    solver: &mut dyn Solver,
    steps: u64,
    a: &RunArgs,
    mut stored: Option<&mut RunWriter>,
) -> anyhow::Result<()> {
    let p = solver.params().clone();
    let interval = p.steps_for(1.0 / p.output_rate).max(1);
    let bar = if a.quiet { ProgressBar::hidden() } else { ProgressBar::new(steps) };
    bar.set_style(
        ProgressStyle::with_template("{bar:40} {pos}/{len} steps  t = {msg}  {per_sec}  eta {eta}")
            .expect("a valid progress template"),
    );
    let log_every = match a.log_every {
        Some(t) if t.is_finite() && t > 0.0 => Some(p.steps_for(t).max(1).div_ceil(interval) * interval),
        Some(t) => bail!("--log-every must be a time > 0, got {t}"),
        None => None,
    };
    let mut watch = SpeedWatch { limit: cfl_speed(&p), warned: false };
    let mut written = 0;
    let mut write = |solver: &mut dyn Solver, watch: &mut SpeedWatch| -> anyhow::Result<()> {
        if let Some(run) = stored.as_deref_mut() {
            let state = solver.state()?;
            let speed = state.vel.iter().map(|v| v.iter().map(|c| c * c).sum::<f32>().sqrt()).fold(0.0f32, f32::max);
            watch.check(speed as f64, state.time);
            run.append(&state)?;
            if let (Some(dir), Some(format)) = (&a.out, a.format) {
                state_file::write(&state_file::numbered_path(dir, written, format), &state, format)?;
            }
            written += 1;
        }
        Ok(())
    };
    write(solver, &mut watch)?;
    let start = Instant::now();
    let mut done = 0;
    while done < steps {
        let n = interval.min(steps - done);
        solver.advance(n)?;
        done += n;
        if done % interval == 0 {
            bar.suspend(|| write(solver, &mut watch))?;
        }
        if let Some(every) = log_every
            && (done % every == 0 || done == steps)
        {
            bar.suspend(|| log_line(solver, &mut watch))?;
        }
        bar.set_position(done);
        bar.set_message(format!("{:.3} s", solver.time()));
    }
    let wall = start.elapsed().as_secs_f64();
    bar.finish_and_clear();
    let d = solver.diagnostics()?;
    watch.check(d.max_speed, d.time);
    print_summary(&d, steps, wall, solver.time());
    if let Some(dir) = &a.out {
        println!("states     {written} stored in {}", dir.join(run_file::FILE_NAME).display());
        if let Some(format) = a.format {
            println!("           and as state_NNNNNN.{} files", format.extension());
        }
    }
    if d.outside > 0 || d.non_finite > 0 {
        bail!("{} particles outside the container, {} non-finite", d.outside, d.non_finite);
    }
    Ok(())
}

/// Warns once when a measured speed breaks the CFL bound the run started under
/// (docs/model.md, time integration).
struct SpeedWatch {
    limit: f64,
    warned: bool,
}

impl SpeedWatch {
    fn check(&mut self, speed: f64, time: f64) {
        if !self.warned && speed > self.limit {
            self.warned = true;
            eprintln!(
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
    println!(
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
    );
    Ok(())
}

fn print_summary(d: &Diagnostics, steps: u64, wall: f64, time: f64) {
    let per_s = |x: f64| if wall > 0.0 { x / wall } else { f64::INFINITY };
    println!("particles  {}", d.particles);
    println!("steps      {steps} ({time:.4} s simulated)");
    println!("wall time  {wall:.3} s");
    println!("steps/s    {:.1}", per_s(steps as f64));
    println!("particle-steps/s  {:.4e}", per_s(steps as f64 * d.particles as f64));
    println!("simulated s per wall s  {:.4}", per_s(time));
    println!(
        "compression    max {:.3} %, mean {:.4} % (ρ/ρ0 − 1 above 0)",
        100.0 * d.max_compression,
        100.0 * d.mean_compression
    );
    println!("under-dense    {:.2} % of the particles below 0.99 ρ0 (free surface)", 100.0 * d.under_dense_fraction);
    println!("max speed  {:.4} m/s", d.max_speed);
    println!("kinetic energy    {:.6e} J", d.kinetic_energy);
    println!("potential energy  {:.6e} J", d.potential_energy);
    println!("outside container {}", d.outside);
}
