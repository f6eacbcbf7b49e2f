//! What `sphview view` and `sphview snapshot` start from: a scene (simulated live, at a
//! particle count the adapter can play) or a stored run (replayed).

use super::ViewError;
use super::calibrate::{self, Calibration};
use super::controller::Controller;
use crate::gpu::Context;
use crate::io::run_file::{self, Run};
use crate::scene::Scene;
use crate::scene::init;
use std::path::Path;
use std::sync::Arc;

pub enum Input {
    Scene(Scene),
    /// A stored run and the scene it was made from.
    Run(Box<Run>, Scene),
}

impl Input {
    /// A folder or a `.sphrun` file is a stored run; another path a scene file; none the
    /// built-in default scene.
    pub fn load(path: Option<&Path>) -> Result<Self, ViewError> {
        let Some(path) = path else {
            return Ok(Input::Scene(Scene::builtin_default()));
        };
        if !(path.is_dir() || path.extension().is_some_and(|e| e == "sphrun")) {
            return Ok(Input::Scene(Scene::load(path)?));
        }
        let file = run_file::locate(path);
        let run = run_file::read(&file).map_err(|e| ViewError::Run(format!("{e:#}")))?;
        if let Some(d) = &run.damage {
            eprintln!("{}: damaged after {} states ({d}); showing those", file.display(), run.states.len());
        }
        if run.states.is_empty() {
            return Err(ViewError::Run(format!("{}: no intact state", file.display())));
        }
        let scene = Scene::parse(&run.header.scene, &format!("{} (its scene)", file.display()))?;
        Ok(Input::Run(Box::new(run), scene))
    }

    pub fn scene(&self) -> &Scene {
        match self {
            Input::Scene(s) | Input::Run(_, s) => s,
        }
    }
}

/// The scene scaled to about `n` particles (`--particles`).
pub fn choose_count(scene: &Scene, n: usize) -> Result<Scene, ViewError> {
    if n == 0 {
        return Err(ViewError::Input("--particles must be ≥ 1".into()));
    }
    Ok(scene.with_particles(n)?)
}

/// The scene at `particles` when given, else as calibrated on `ctx`.
pub fn choose(ctx: &Arc<Context>, scene: &Scene, particles: Option<usize>) -> Result<Calibration, ViewError> {
    match particles {
        Some(n) => {
            let s = choose_count(scene, n)?;
            let got = init::particle_count(&s);
            // Measured like the calibration, so the pacing aims at what the adapter can.
            let steps = crate::sim::params::Params::new(&s).steps_for(s.duration) as f64;
            let story = calibrate::step_time(ctx, &s, 8)? * steps;
            let target_ratio = calibrate::target_ratio(s.duration, story);
            Ok(Calibration { note: format!("{got} particles (asked for {n})"), scene: s, particles: got, target_ratio })
        }
        None => calibrate::calibrate(ctx, scene, calibrate::STORY_BUDGET),
    }
}

/// The controller for `input`: a replay, or a live run of the chosen scene; and the
/// note saying which.
pub fn controller(
    ctx: Arc<Context>,
    input: Input,
    particles: Option<usize>,
) -> Result<(Controller, String), ViewError> {
    match input {
        Input::Run(run, scene) => {
            let note = format!("replay: {} states of {} particles", run.states.len(), run.header.particles);
            Ok((Controller::replay(ctx, scene, *run)?, note))
        }
        Input::Scene(scene) => {
            let c = choose(&ctx, &scene, particles)?;
            let mut controller = Controller::new_live(ctx, c.scene)?;
            controller.set_target_ratio(c.target_ratio);
            Ok((controller, c.note))
        }
    }
}
