//! `sphview pov`: one POV-Ray scene per state, from a stored run or a live simulation.
//! Also the state sources that `render`, `export` and `replay` share.

use crate::io::pov::{self, View};
use crate::io::run_file::{self, Ending, RunHeader, RunReader};
use crate::scene::Scene;
use crate::scene::init;
use crate::sim::cpu::CpuSolver;
use crate::sim::health::{Health, Summary};
use crate::sim::params::Params;
use crate::sim::solver::Solver;
use crate::sim::state::State;
use anyhow::{Context, bail};
use clap::Args;
use indicatif::{ProgressBar, ProgressStyle};
use std::path::{Path, PathBuf};

#[derive(Args, Debug)]
pub struct PovArgs {
    /// A stored run (its folder or its run.sphrun file), or a scene file (TOML) to
    /// simulate live with the CPU backend.
    pub input: PathBuf,
    /// Folder for the .pov files and the materials include.
    #[arg(long)]
    pub out: PathBuf,
    #[command(flatten)]
    pub frames: FrameArgs,
}

/// Which states become frames, and how they look.
#[derive(Args, Debug, Clone, Default)]
pub struct FrameArgs {
    /// Also draw each particle as a green sphere of radius 0.2 h.
    #[arg(long)]
    pub particles: bool,
    /// Use every K-th state only.
    #[arg(long, default_value_t = 1, value_name = "K")]
    pub every: usize,
    /// For a scene: simulate until this time, s (default: the scene's duration).
    #[arg(long)]
    pub until: Option<f64>,
    /// No progress bar.
    #[arg(long)]
    pub quiet: bool,
}

/// Where states come from.
pub enum Source {
    /// A stored run file.
    Run(PathBuf),
    /// A scene simulated live.
    Scene(PathBuf),
}

impl Source {
    /// A folder or a `.sphrun` file is a stored run; anything else a scene file.
    pub fn of(path: &Path) -> Self {
        if path.is_dir() || path.extension().is_some_and(|e| e == "sphrun") {
            Source::Run(run_file::locate(path))
        } else {
            Source::Scene(path.to_path_buf())
        }
    }
}

/// The scene a stored run was made from, resolved.
pub fn run_params(path: &Path, header: &RunHeader) -> anyhow::Result<(Scene, Params)> {
    let name = format!("{} (its scene)", path.display());
    let scene = Scene::parse(&header.scene, &name)?;
    let params = Params::new(&scene);
    if params.dim != header.dim {
        bail!("{}: the header says {}D, its scene {}D", path.display(), header.dim, params.dim);
    }
    // The cheap bound, not the count: counting fills the lattice, which a crafted
    // header's scene could make large.
    let most = init::lattice_bound(&scene);
    if header.particles > most {
        bail!("{}: the header says {} particles, its scene makes at most {most}", path.display(), header.particles);
    }
    Ok((scene, params))
}

/// Calls `f(index, params, state)` for every `every`-th state of the source, in time
/// order (`index` counts the states passed to `f`), and returns how many there were.
/// A damaged stored run, one cut short, and a state that fails the health check are
/// reported on stderr, and the states before them are used; a live simulation that
/// fails the health check is an error. An interrupt stops after the current file.
pub fn for_each_state(
    source: &Source,
    every: usize,
    until: Option<f64>,
    quiet: bool,
    mut f: impl FnMut(usize, &Params, &State) -> anyhow::Result<()>,
) -> anyhow::Result<usize> {
    if every == 0 {
        bail!("--every must be ≥ 1");
    }
    super::interrupt::install();
    let mut count = 0;
    let mut take = |i: usize, p: &Params, s: &State| -> anyhow::Result<()> {
        if super::interrupt::requested() {
            bail!("interrupted after {count} states");
        }
        if i.is_multiple_of(every) {
            f(count, p, s)?;
            count += 1;
        }
        Ok(())
    };
    match source {
        Source::Run(path) => {
            if until.is_some() {
                bail!("--until applies to a scene, not to a stored run");
            }
            let mut reader = RunReader::open(path)?;
            let (scene, params) = run_params(path, reader.header())?;
            let health = Health::new(&scene, &params, reader.header().particles as usize);
            let mut i = 0;
            loop {
                match reader.next_state() {
                    Ok(Some(s)) => {
                        if let Err(e) = health.check(&Summary::of_state(&params, &s)) {
                            note!("warning: state {i} fails the health check ({e}); using the {i} states before it");
                            break;
                        }
                        take(i, &params, &s)?
                    }
                    Ok(None) => {
                        if let Some(why) = reader.cut_short() {
                            note!("warning: {why}");
                        }
                        if let Some(end) = reader.end().filter(|e| e.ending != Ending::Planned) {
                            note!("note: the run {}", end.describe());
                        }
                        break;
                    }
                    Err(e) => {
                        note!("warning: {e:#}; using the {i} states before it");
                        break;
                    }
                }
                i += 1;
            }
        }
        Source::Scene(path) => {
            let scene = Scene::load(path)?;
            simulate(&scene, until, quiet, |i, p, s| take(i, p, s))?;
        }
    }
    Ok(count)
}

/// Simulates a scene with the CPU backend (f32) and calls `f(index, params, state)` at
/// the scene's output rate, from the initial state on, as `sphview run --out` stores
/// them; a state that fails the health check is an error.
pub fn simulate(
    scene: &Scene,
    until: Option<f64>,
    quiet: bool,
    mut f: impl FnMut(usize, &Params, &State) -> anyhow::Result<()>,
) -> anyhow::Result<()> {
    let params = Params::new(scene);
    let steps = match until {
        Some(t) if t.is_finite() && t >= 0.0 => params.steps_for(t),
        Some(t) => bail!("--until must be a time ≥ 0, got {t}"),
        None => params.steps_for(params.duration),
    };
    let interval = params.output_interval();
    let points = init::lattice_points(scene);
    let health = Health::new(scene, &params, points.len());
    let mut solver = CpuSolver::<f32>::new(params.clone(), &points);
    if init::starts_moving(scene) {
        crate::sim::solver::Solver::set_velocities(&mut solver, &init::initial_velocities(scene))?;
    }
    let bar = if quiet { ProgressBar::hidden() } else { ProgressBar::new(steps) };
    bar.set_style(
        ProgressStyle::with_template("{bar:40} {pos}/{len} steps  eta {eta}").expect("a valid progress template"),
    );
    let mut index = 0;
    f(index, &params, &Solver::state(&mut solver)?)?;
    let mut done = 0;
    while done + interval <= steps {
        solver.advance(interval)?;
        done += interval;
        index += 1;
        bar.set_position(done);
        health.check(&Solver::health(&mut solver)?).context("the simulation failed its health check")?;
        f(index, &params, &Solver::state(&mut solver)?)?;
    }
    bar.finish_and_clear();
    Ok(())
}

/// The frames written, and the frame rate that plays them in real time (the states'
/// own rate, 1 / (output interval · dt), not the scene's rounded output rate).
pub struct Frames {
    pub paths: Vec<PathBuf>,
    pub fps: f64,
    /// How many of them changed (the others already held the same scene).
    pub changed: usize,
}

/// Writes `frame_NNNNNN.pov` for the chosen states, and the materials include.
pub fn write_frames(source: &Source, out: &Path, a: &FrameArgs) -> anyhow::Result<Frames> {
    std::fs::create_dir_all(out).with_context(|| format!("cannot create {}", out.display()))?;
    pov::write_materials(out)?;
    let mut paths = Vec::new();
    let mut changed = 0;
    let mut fps = 0.0;
    let mut view: Option<View> = None;
    for_each_state(source, a.every, a.until, a.quiet, |i, params, s| {
        let view = view.get_or_insert_with(|| View::new(params));
        fps = params.stored_rate() / a.every as f64;
        let angle = params.timeline.at(s.time).angle_deg;
        let path = pov::frame_path(out, i);
        let caption = format!("sphview {}: frame {i} (state {})", env!("CARGO_PKG_VERSION"), i * a.every);
        if pov::write_frame_file(&path, view, s, angle, a.particles, &caption)? {
            changed += 1;
        }
        paths.push(path);
        Ok(())
    })?;
    if paths.is_empty() {
        bail!("no states to write frames of");
    }
    Ok(Frames { paths, fps, changed })
}

pub fn pov(a: &PovArgs) -> anyhow::Result<()> {
    let frames = write_frames(&Source::of(&a.input), &a.out, &a.frames)?;
    outln!(
        "frames     {} in {} ({} new or changed, {:.6} fps)",
        frames.paths.len(),
        a.out.display(),
        frames.changed,
        frames.fps
    )?;
    Ok(())
}
