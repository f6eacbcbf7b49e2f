//! Where states come from: a scene, simulated, or a stored run, read back state by
//! state (never whole into memory). One rule for "the state at T" (README, "Runs and
//! states"): the latest state at or before T (within 1e-9 s) — a stored run's last
//! state whose time is ≤ T, or the scene simulated to T (the whole steps that fit in T);
//! a T past the source's end (more than one output interval after a stored run's last
//! state, or after a scene's duration) is an error that names the end.

use super::engine::{Choice, start};
use super::stepping::{Outputs, Watch, advance_to, drive};
use super::stored::{StoredStates, read_at, run_scene, stream};
use super::{DriveError, Started};
use crate::gpu::Context;
use crate::io::run_file::{self, Mark, RunHeader, RunReader};
use crate::number::short;
use crate::scene::{DEFAULT_SCENE, DEFAULT_SCENE_NAME, Scene, SceneError};
use crate::sim::params::Params;
use crate::sim::state::State;
use std::ops::ControlFlow;
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// Tolerance of "at or before T", s.
const AT_TOLERANCE: f64 = 1e-9;

/// A scene or a stored run.
pub enum Source {
    /// A scene and the text it was read from (what a stored run records).
    Scene { scene: Scene, text: String, name: String },
    /// A stored run file, its header checked against the scene it records.
    Stored { path: PathBuf, header: RunHeader, scene: Scene },
}

/// How a scene source is simulated: the engine asked for and the device to use.
#[derive(Clone, Copy)]
pub struct SimulateWith<'a> {
    pub choice: Choice,
    pub gpu: Option<&'a Arc<Context>>,
}

/// A folder or a `.sphrun` file names a stored run; anything else a scene file.
pub fn is_stored_run(path: &Path) -> bool {
    path.is_dir() || path.extension().is_some_and(|e| e == "sphrun")
}

impl Source {
    /// The source at `path`: a stored run (its folder or its `.sphrun` file) or a scene
    /// file; the built-in default scene when there is none.
    pub fn open(path: Option<&Path>) -> Result<Self, DriveError> {
        let Some(path) = path else {
            return Ok(Source::Scene {
                scene: Scene::builtin_default(),
                text: DEFAULT_SCENE.to_string(),
                name: DEFAULT_SCENE_NAME.to_string(),
            });
        };
        if !is_stored_run(path) {
            let name = path.display().to_string();
            let text = std::fs::read_to_string(path)
                .map_err(|e| SceneError::Read { file: name.clone(), message: e.to_string() })?;
            let scene = Scene::parse(&text, &name)?;
            return Ok(Source::Scene { scene, text, name });
        }
        let path = run_file::locate(path);
        let reader = RunReader::open(&path)?;
        let (header, scene) = (reader.header().clone(), run_scene(&path, reader.header())?);
        Ok(Source::Stored { path, header, scene })
    }

    /// The same source, its scene's `allow_unphysical` set when `allow` is
    /// (`--allow-unphysical`, docs/health.md).
    pub fn allowing_unphysical(mut self, allow: bool) -> Self {
        let (Source::Scene { scene, .. } | Source::Stored { scene, .. }) = &mut self;
        scene.allow_unphysical |= allow;
        self
    }

    /// A scene made or changed in code (its text the scene written back as TOML).
    pub fn of_scene(scene: Scene) -> Self {
        Source::Scene { text: scene.to_toml(), scene, name: "<scene made in code>".into() }
    }

    pub fn scene(&self) -> &Scene {
        match self {
            Source::Scene { scene, .. } | Source::Stored { scene, .. } => scene,
        }
    }

    pub fn params(&self) -> Params {
        Params::new(self.scene())
    }

    /// The file the source was read from (a scene file's name as given).
    pub fn name(&self) -> String {
        match self {
            Source::Scene { name, .. } => name.clone(),
            Source::Stored { path, .. } => path.display().to_string(),
        }
    }

    /// The same source with its scene scaled to about `n` particles (a scene only).
    pub fn with_particles(self, n: usize) -> Result<Self, DriveError> {
        match self {
            Source::Scene { scene, name, .. } => {
                if n == 0 {
                    return Err(DriveError::Invalid("a scene needs at least one particle".into()));
                }
                let scene = scene.with_particles(n)?;
                Ok(Source::Scene { text: scene.to_toml(), scene, name })
            }
            Source::Stored { path, header, .. } => Err(DriveError::Invalid(format!(
                "{} is a stored run of {} particles: only a scene can be scaled",
                path.display(),
                header.particles
            ))),
        }
    }

    /// Calls `f(index, params, state)` for every `every`-th state up to `until` (all
    /// when `None`), in time order, and returns how many there were: a stored run's
    /// states, or the scene simulated on `sim` and its states at the scene's output
    /// rate (those `sphview run --out` stores). A stored run that is damaged, cut
    /// short or holds a state that fails the health check gives a note and the states
    /// before it; a simulation that fails its health check, or an interrupt, is an
    /// error.
    pub fn states(
        &self,
        every: usize,
        until: Option<f64>,
        sim: SimulateWith<'_>,
        watch: &mut dyn Watch,
        mut f: impl FnMut(usize, &Params, &State) -> Result<(), DriveError>,
    ) -> Result<usize, DriveError> {
        if every == 0 {
            return Err(DriveError::Invalid("every k-th state needs k ≥ 1".into()));
        }
        if let Some(t) = until {
            check_time(t)?;
        }
        let mut count = 0;
        let mut take = |i: usize, p: &Params, s: &State| -> Result<(), DriveError> {
            if i.is_multiple_of(every) {
                f(count, p, s)?;
                count += 1;
            }
            Ok(())
        };
        match self {
            Source::Stored { path, header, scene } => {
                let params = Params::new(scene);
                let (mut i, mut last) = (0, 0.0);
                stream(path, header, scene, watch, |s, _, watch| {
                    if until.is_some_and(|t| s.time > t + AT_TOLERANCE) {
                        return Ok(ControlFlow::Break(()));
                    }
                    if watch.interrupted() {
                        return Err(DriveError::Interrupted { time: last });
                    }
                    take(i, &params, s)?;
                    (i, last) = (i + 1, s.time);
                    Ok(ControlFlow::Continue(()))
                })?;
            }
            Source::Scene { scene, .. } => {
                let mut run = start(scene, sim.choice, sim.gpu)?;
                tell(&run, watch);
                // The states up to `until` (at or before it), or the whole story.
                let until = until.unwrap_or(run.params.end_time(run.params.duration));
                let params = run.params.clone();
                let report = drive(&mut run, until, Outputs { states: true, file: None }, watch, &mut |_, tick| {
                    if let Some((i, s)) = tick.state {
                        take(i, &params, s)?;
                    }
                    Ok(())
                })?;
                if let Some(stop) = report.stop {
                    return Err(stop.into_error(run.solver.time()));
                }
            }
        }
        Ok(count)
    }

    /// The state at `t` (the rule in the module's comment) and the parameters it was
    /// made with; a scene is simulated on `sim` with its health checked.
    pub fn state_at(
        &self,
        t: f64,
        sim: SimulateWith<'_>,
        watch: &mut dyn Watch,
    ) -> Result<(Params, State), DriveError> {
        match self {
            Source::Stored { .. } => self.stored_at(t, watch),
            Source::Scene { .. } => {
                let mut run = self.simulated_at(t, sim, watch)?;
                let state = run.solver.state()?;
                Ok((run.params, state))
            }
        }
    }

    /// A stored run's state at `t` (an error for a scene source).
    pub fn stored_at(&self, t: f64, watch: &mut dyn Watch) -> Result<(Params, State), DriveError> {
        check_time(t)?;
        let Source::Stored { path, header, scene } = self else {
            return Err(DriveError::Invalid("a scene has no stored states".into()));
        };
        // The place of the best state so far, read once at the end: no copies.
        let mut last: Option<(Mark, f64)> = None;
        let mut past = false;
        stream(path, header, scene, watch, |s, mark, watch| {
            if s.time > t + AT_TOLERANCE {
                past = true;
                return Ok(ControlFlow::Break(()));
            }
            if watch.interrupted() {
                return Err(DriveError::Interrupted { time: last.map_or(0.0, |(_, t)| t) });
            }
            last = Some((mark, s.time));
            Ok(ControlFlow::Continue(()))
        })?;
        let last = match last {
            Some((mark, _)) => Some(read_at(path, mark)?),
            None => None,
        };
        let period = Params::new(scene).output_period();
        match last {
            Some(s) if past || t <= s.time + period => Ok((Params::new(scene), s)),
            Some(s) => Err(DriveError::Invalid(format!(
                "t = {} s is past the end of {}: its last state is at t = {:.6} s",
                short(t),
                path.display(),
                s.time
            ))),
            None => Err(DriveError::Invalid(format!(
                "{} has no intact state at or before t = {} s",
                path.display(),
                short(t)
            ))),
        }
    }

    /// A stored run's healthy intact states, indexed to be read one at a time (an error
    /// for a scene).
    pub fn stored_states(&self, watch: &mut dyn Watch) -> Result<StoredStates, DriveError> {
        let Source::Stored { path, header, scene } = self else {
            return Err(DriveError::Invalid("a scene has no stored states".into()));
        };
        StoredStates::index(path, header, scene, watch)
    }

    /// A scene's run started on `sim` and advanced to `t`, its health checked at every
    /// output time (an error for a stored run).
    pub fn simulated_at(&self, t: f64, sim: SimulateWith<'_>, watch: &mut dyn Watch) -> Result<Started, DriveError> {
        let scene = self.live_scene(t)?;
        let mut run = start(scene, sim.choice, sim.gpu)?;
        tell(&run, watch);
        advance_to(&mut run, t, watch)?;
        Ok(run)
    }

    /// The scene to simulate to `t`: an error for a stored run or a `t` past the
    /// scene's duration.
    pub fn live_scene(&self, t: f64) -> Result<&Scene, DriveError> {
        check_time(t)?;
        let Source::Scene { scene, name, .. } = self else {
            return Err(DriveError::Invalid("a stored run is read back, not simulated".into()));
        };
        if t > scene.duration + AT_TOLERANCE {
            return Err(DriveError::Invalid(format!(
                "t = {} s is past the end of {name}: its duration is {} s",
                short(t),
                short(scene.duration)
            )));
        }
        Ok(scene)
    }
}

/// Passes a started run's notes (the engine fallen back to, f32's range) to the user.
pub fn tell<S: crate::sim::solver::Solver + ?Sized>(run: &Started<S>, watch: &mut dyn Watch) {
    for n in &run.notes {
        watch.note(n);
    }
}

fn check_time(t: f64) -> Result<(), DriveError> {
    if t.is_finite() && t >= 0.0 {
        Ok(())
    } else {
        Err(DriveError::Invalid(format!("a time must be ≥ 0 s, got {}", short(t))))
    }
}
