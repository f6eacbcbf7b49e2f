//! The one place that owns the simulation (or a replayed run) and its pacing: the
//! window's panel and keys, and the headless loop, send it [`Event`]s; each frame it
//! encodes that frame's steps into the frame's encoder and reports a [`Status`]
//! (docs/viewer.md).

use super::ViewError;
use crate::gpu::particles::{ParticleBinding, ParticleLayout, UploadedState};
use crate::gpu::{Context, GpuSolver, solver::BATCH};
use crate::io::run_file::Run;
use crate::scene::Scene;
use crate::scene::init;
use crate::sim::params::Params;
use crate::sim::solver::Solver;
use crate::sim::timeline::Overrides;
use std::sync::Arc;
use std::time::Instant;

/// Requests from the UI.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Event {
    TogglePause,
    /// One step (live) or one stored state (replay), then paused.
    Step,
    Restart,
    /// Steps per frame; `None`: chosen each frame from the frame time.
    Substeps(Option<u32>),
    Gravity(bool),
    Central(bool),
    /// The live turn of the box, degrees (added to the timeline's angle).
    Turn(f64),
    /// Replay: go to this time, s.
    Seek(f64),
    /// Replay: simulated seconds per wall second.
    Speed(f64),
}

/// What the HUD shows.
#[derive(Clone, Debug, Default)]
pub struct Status {
    pub time: f64,
    pub steps: u64,
    pub steps_per_s: f64,
    /// Simulated seconds per wall second.
    pub ratio: f64,
    /// What the automatic pacing aims at.
    pub target_ratio: f64,
    pub particles: u32,
    pub paused: bool,
    /// Steps encoded per frame (live).
    pub substeps: u32,
    pub auto_substeps: bool,
    pub replay: bool,
    /// Replay: the run's time span.
    pub span: [f64; 2],
    pub speed: f64,
    pub overrides: Overrides,
    pub angle_deg: f64,
}

enum Source {
    Live(Box<GpuSolver>),
    Replay(Box<Replay>),
}

struct Replay {
    run: Run,
    /// The state shown.
    index: usize,
    /// Playback time, s.
    clock: f64,
    upload: UploadedState,
}

/// The longest frame the automatic pacing allows, s: beyond it steps per frame shrink
/// even when the simulation is slower than its target. On a slow adapter the story
/// comes first: a few frames per second, the simulation at its target (docs/viewer.md).
const MAX_FRAME: f64 = 0.5;

pub struct Controller {
    ctx: Arc<Context>,
    scene: Scene,
    params: Params,
    source: Source,
    paused: bool,
    substeps: Option<u32>,
    auto: f64,
    /// Simulated seconds per wall second the automatic pacing aims at.
    target_ratio: f64,
    speed: f64,
    overrides: Overrides,
    last_frame: Option<Instant>,
    rate: Rate,
    /// Counts restarts: passes bound to the solver's buffers rebuild when it changes.
    generation: u64,
}

/// Steps and simulated time per wall second over the last second or so.
#[derive(Default)]
struct Rate {
    since: Option<(Instant, u64, f64)>,
    steps_per_s: f64,
    ratio: f64,
}

impl Rate {
    fn update(&mut self, steps: u64, time: f64) {
        let now = Instant::now();
        match self.since {
            Some((t0, s0, time0)) => {
                let dt = now.duration_since(t0).as_secs_f64();
                if dt >= 1.0 {
                    self.steps_per_s = steps.saturating_sub(s0) as f64 / dt;
                    self.ratio = (time - time0) / dt;
                    self.since = Some((now, steps, time));
                }
            }
            None => self.since = Some((now, steps, time)),
        }
    }
}

/// The scene's particles on the GPU, with their initial velocities.
pub fn solver_for(ctx: &Arc<Context>, scene: &Scene, params: &Params) -> Result<GpuSolver, ViewError> {
    let points = init::lattice_points(scene);
    let mut s = GpuSolver::new(ctx.clone(), params.clone(), &points).map_err(ViewError::sim)?;
    s.set_velocities(&init::initial_velocities(scene)).map_err(ViewError::sim)?;
    Ok(s)
}

fn new_solver(ctx: &Arc<Context>, scene: &Scene, params: &Params) -> Result<Box<GpuSolver>, ViewError> {
    Ok(Box::new(solver_for(ctx, scene, params)?))
}

impl Controller {
    /// A live simulation of `scene` on `ctx`.
    pub fn new_live(ctx: Arc<Context>, scene: Scene) -> Result<Self, ViewError> {
        let params = Params::new(&scene);
        let source = Source::Live(new_solver(&ctx, &scene, &params)?);
        Ok(Self::with(ctx, scene, params, source))
    }

    /// A stored run played back (its scene gives the box and the timeline's angle).
    pub fn replay(ctx: Arc<Context>, scene: Scene, run: Run) -> Result<Self, ViewError> {
        let params = Params::new(&scene);
        let first = run.states.first().ok_or_else(|| ViewError::Run("the run holds no intact state".into()))?;
        let upload = UploadedState::new(&ctx.device, &ParticleLayout::new(&ctx.device), first);
        let clock = first.time;
        let source = Source::Replay(Box::new(Replay { run, index: 0, clock, upload }));
        Ok(Self::with(ctx, scene, params, source))
    }

    fn with(ctx: Arc<Context>, scene: Scene, params: Params, source: Source) -> Self {
        Self {
            ctx,
            scene,
            params,
            source,
            paused: false,
            substeps: None,
            auto: 1.0,
            target_ratio: 1.0,
            speed: 1.0,
            overrides: Overrides::default(),
            last_frame: None,
            rate: Rate::default(),
            generation: 0,
        }
    }

    /// Sets the simulated seconds per wall second the automatic pacing aims at (real
    /// time by default; less on a slow adapter, from the calibration).
    pub fn set_target_ratio(&mut self, r: f64) {
        self.target_ratio = r.clamp(1e-4, 1.0);
    }

    pub fn params(&self) -> &Params {
        &self.params
    }

    pub fn scene(&self) -> &Scene {
        &self.scene
    }

    pub fn context(&self) -> &Arc<Context> {
        &self.ctx
    }

    pub fn handle(&mut self, e: Event) -> Result<(), ViewError> {
        match e {
            Event::TogglePause => self.paused = !self.paused,
            Event::Step => {
                self.paused = true;
                match &mut self.source {
                    Source::Live(s) => {
                        let mut enc = self
                            .ctx
                            .device
                            .create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("single step") });
                        s.encode_steps(&mut enc, 1);
                        self.ctx.queue.submit([enc.finish()]);
                    }
                    Source::Replay(r) => {
                        r.index = (r.index + 1).min(r.run.states.len() - 1);
                        r.clock = r.run.states[r.index].time;
                    }
                }
            }
            Event::Restart => match &mut self.source {
                Source::Live(s) => {
                    *s = new_solver(&self.ctx, &self.scene, &self.params)?;
                    s.set_overrides(self.overrides);
                    self.rate = Rate::default();
                    self.generation += 1;
                }
                Source::Replay(r) => r.clock = r.run.states[0].time,
            },
            Event::Substeps(n) => self.substeps = n.map(|k| k.max(1)),
            Event::Gravity(on) => self.overrides.gravity = on,
            Event::Central(on) => self.overrides.central = on,
            Event::Turn(deg) => self.overrides.turn_deg = deg,
            Event::Seek(t) => {
                if let Source::Replay(r) = &mut self.source {
                    r.clock = t;
                }
            }
            Event::Speed(v) => self.speed = v.clamp(0.01, 100.0),
        }
        if let Source::Live(s) = &mut self.source {
            s.set_overrides(self.overrides);
        }
        Ok(())
    }

    /// Steps the simulation by this frame's share, submitting batches as it goes (the
    /// caller submits its own encoder for the drawing), or moves the replay's clock.
    pub fn advance(&mut self) {
        let now = Instant::now();
        let frame_dt = self.last_frame.map_or(0.0, |t| now.duration_since(t).as_secs_f64());
        self.last_frame = Some(now);
        let paused = self.paused;
        match &mut self.source {
            Source::Live(s) => {
                if !paused {
                    if frame_dt > 0.0 {
                        // More steps while the last frame simulated less than the target
                        // and stayed short; fewer when it overshot or took too long.
                        let ratio = self.auto * self.params.dt / frame_dt;
                        let grow = if frame_dt > MAX_FRAME || ratio > 1.1 * self.target_ratio {
                            0.9
                        } else if ratio < self.target_ratio {
                            1.1
                        } else {
                            1.0
                        };
                        self.auto = (self.auto * grow).clamp(1.0, 1e6);
                    }
                    let mut left = self.substeps.unwrap_or(self.auto.round() as u32);
                    while left > 0 {
                        let mut enc = self
                            .ctx
                            .device
                            .create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("frame steps") });
                        left -= s.encode_steps(&mut enc, left.min(BATCH));
                        self.ctx.queue.submit([enc.finish()]);
                    }
                }
                self.rate.update(s.steps(), s.time());
            }
            Source::Replay(r) => {
                if !paused {
                    r.clock += frame_dt * self.speed;
                }
                let states = &r.run.states;
                let last = states.len() - 1;
                r.clock = r.clock.clamp(states[0].time, states[last].time);
                let at = states.partition_point(|s| s.time <= r.clock + 1e-9).saturating_sub(1).min(last);
                if at != r.index {
                    r.index = at;
                    r.upload.write(&self.ctx.queue, &states[at]);
                }
                self.rate.update(states[r.index].step, r.clock);
            }
        }
    }

    /// The live solver (none in a replay) and its generation (bumped by a restart).
    pub fn live(&self) -> Option<(&GpuSolver, u64)> {
        match &self.source {
            Source::Live(s) => Some((s, self.generation)),
            Source::Replay(_) => None,
        }
    }

    pub fn particles(&self) -> &ParticleBinding {
        match &self.source {
            Source::Live(s) => s.particles(),
            Source::Replay(r) => r.upload.binding(),
        }
    }

    /// The box's angle now (the timeline's, plus the live turn), degrees.
    pub fn angle_deg(&self) -> f64 {
        self.params.timeline.at(self.time()).angle_deg + self.overrides.turn_deg
    }

    pub fn time(&self) -> f64 {
        match &self.source {
            Source::Live(s) => s.time(),
            Source::Replay(r) => r.run.states[r.index].time,
        }
    }

    pub fn status(&self) -> Status {
        let (steps, replay, span) = match &self.source {
            Source::Live(s) => (s.steps(), false, [0.0, self.params.duration]),
            Source::Replay(r) => {
                let st = &r.run.states;
                (st[r.index].step, true, [st[0].time, st[st.len() - 1].time])
            }
        };
        Status {
            target_ratio: self.target_ratio,
            time: self.time(),
            steps,
            steps_per_s: self.rate.steps_per_s,
            ratio: self.rate.ratio,
            particles: self.particles().count,
            paused: self.paused,
            substeps: self.substeps.unwrap_or(self.auto.round() as u32),
            auto_substeps: self.substeps.is_none(),
            replay,
            span,
            speed: self.speed,
            overrides: self.overrides,
            angle_deg: self.angle_deg(),
        }
    }
}
