//! The one place that owns the simulation (or a replayed run) and its pacing: the
//! window's panel and keys, and the headless loop, send it [`Event`]s; each frame it
//! encodes that frame's steps into the frame's encoder and reports a [`Status`]
//! (docs/viewer.md).

use super::ViewError;
use crate::drive::{Started, start_gpu};
use crate::gpu::particles::ParticleBinding;
use crate::gpu::{Context, GpuSolver, solver::BATCH};
use crate::scene::Scene;
use crate::sim::params::Params;
use crate::sim::solver::Solver;
use crate::sim::timeline::Overrides;
use std::sync::Arc;
use web_time::Instant;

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
    /// The health check's verdict that stopped the live simulation (docs/health.md):
    /// it stays paused until a restart.
    pub stopped: Option<String>,
    /// The last physics rule broken and let pass (the scene's `allow_unphysical`).
    pub waived: Option<String>,
    /// A live DFSPH run's last step read back: (divergence, density) iterations, the
    /// mean density error, and the time step.
    pub solves: Option<(u32, u32, f64, f64)>,
}

/// What the frames show: a live simulation or stored states.
enum Feed {
    Live(Box<Started<GpuSolver>>),
    Replay(Box<dyn Playback>),
}

/// Stored states played back on a clock (the desktop's stored runs, src/view/replay.rs;
/// a browser has none).
pub trait Playback {
    /// The next state's time.
    fn step(&mut self);
    /// Back to the first state.
    fn restart(&mut self);
    /// The clock to `t`, s.
    fn seek(&mut self, t: f64);
    /// The clock moved by `dt` (0 when paused, clamped to the run's span), and the state
    /// it has reached uploaded.
    fn advance(&mut self, queue: &wgpu::Queue, dt: f64) -> Result<(), ViewError>;
    fn binding(&self) -> &ParticleBinding;
    /// The state shown: its time and step.
    fn shown(&self) -> (f64, u64);
    /// The run's first and last states' times.
    fn span(&self) -> [f64; 2];
    /// The playback clock, s.
    fn clock(&self) -> f64;
    /// A solver holding the state shown, for the surface and sensor passes.
    fn holder(&mut self) -> Result<&GpuSolver, ViewError>;
    /// Which stored state is shown.
    fn shown_index(&self) -> u64;
}

/// The longest frame the automatic pacing allows, s: beyond it steps per frame shrink
/// even when the simulation is slower than its target. On a slow adapter the story
/// comes first: a few frames per second, the simulation at its target (docs/viewer.md).
const MAX_FRAME: f64 = 0.5;

pub struct Controller {
    ctx: Arc<Context>,
    scene: Scene,
    params: Params,
    feed: Feed,
    paused: bool,
    /// Why the health check stopped the live simulation.
    stopped: Option<String>,
    /// The last physics rule it let pass.
    waived: Option<String>,
    /// The output times at or before the last health check (none yet: the first frame
    /// checks the start).
    checked: Option<u64>,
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

/// A live run whose health log (and, for DFSPH, the GPU clock) is read a frame late.
fn new_solver(ctx: &Arc<Context>, scene: &Scene) -> Result<Box<Started<GpuSolver>>, ViewError> {
    let mut run = Box::new(start_gpu(scene, ctx)?);
    run.solver.read_frame_late();
    Ok(run)
}

/// Submits `enc` (steps of `run`) with the copy of the health log at its end.
fn submit_steps(ctx: &Context, run: &mut Started<GpuSolver>, mut enc: wgpu::CommandEncoder) {
    run.solver.encode_late_read(&mut enc);
    ctx.queue.submit([enc.finish()]);
    run.solver.submitted();
}

impl Controller {
    /// A live simulation of `scene` on `ctx`.
    pub fn new_live(ctx: Arc<Context>, scene: Scene) -> Result<Self, ViewError> {
        let params = Params::new(&scene);
        let feed = Feed::Live(new_solver(&ctx, &scene)?);
        Ok(Self::with(ctx, scene, params, feed))
    }

    /// States played back (their run's scene gives the box and the timeline's angle).
    pub fn playing(ctx: Arc<Context>, scene: Scene, playback: Box<dyn Playback>) -> Self {
        let params = Params::new(&scene);
        Self::with(ctx, scene, params, Feed::Replay(playback))
    }

    fn with(ctx: Arc<Context>, scene: Scene, params: Params, feed: Feed) -> Self {
        Self {
            ctx,
            scene,
            params,
            feed,
            paused: false,
            stopped: None,
            waived: None,
            checked: None,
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
            // A simulation the health check stopped runs on only from a restart.
            Event::TogglePause => self.paused = !self.paused || self.stopped.is_some(),
            Event::Step => {
                self.paused = true;
                match &mut self.feed {
                    Feed::Live(_) if self.stopped.is_some() => {}
                    Feed::Live(run) => {
                        let mut enc = self
                            .ctx
                            .device
                            .create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("single step") });
                        run.solver.encode_steps(&mut enc, 1)?;
                        submit_steps(&self.ctx, run, enc);
                        self.check()?;
                    }
                    Feed::Replay(r) => r.step(),
                }
            }
            Event::Restart => match &mut self.feed {
                Feed::Live(run) => {
                    *run = new_solver(&self.ctx, &self.scene)?;
                    self.rate = Rate::default();
                    self.generation += 1;
                    // A run the health check had stopped runs again from the start.
                    self.paused &= self.stopped.take().is_none();
                    self.waived = None;
                    self.checked = None;
                }
                Feed::Replay(r) => r.restart(),
            },
            Event::Substeps(n) => self.substeps = n.map(|k| k.max(1)),
            Event::Gravity(on) => self.overrides.gravity = on,
            Event::Central(on) => self.overrides.central = on,
            Event::Turn(deg) => self.overrides.turn_deg = deg,
            Event::Seek(t) => {
                if let Feed::Replay(r) = &mut self.feed {
                    r.seek(t);
                }
            }
            Event::Speed(v) => self.speed = v.clamp(0.01, 100.0),
        }
        if let Feed::Live(run) = &mut self.feed {
            run.solver.set_overrides(self.overrides);
            // A turned box or a switched force does work on the fluid.
            if self.overrides != Overrides::default() {
                run.rules.unsettle();
            }
        }
        Ok(())
    }

    /// The health check of a live simulation once it has passed an output time since
    /// the last, on the steps' summaries that have arrived (read a frame late): the
    /// first rule broken pauses it for good and is kept for the panel and the exit
    /// status.
    fn check(&mut self) -> Result<(), ViewError> {
        let Feed::Live(run) = &mut self.feed else { return Ok(()) };
        run.solver.poll(false)?;
        let outputs = run.params.outputs_until(run.solver.time());
        if self.stopped.is_some() || self.checked == Some(outputs) || !run.solver.has_arrived() {
            return Ok(());
        }
        self.checked = Some(outputs);
        if let Err(rule) = run.check()? {
            self.stopped = Some(rule.to_string());
            self.paused = true;
        }
        if let Some(e) = run.waived.drain(..).next_back() {
            self.waived = Some(e.to_string());
        }
        Ok(())
    }

    /// Steps the simulation by this frame's share, submitting batches as it goes (the
    /// caller submits its own encoder for the drawing), then checks its health; or
    /// moves the replay's clock.
    pub fn advance(&mut self) -> Result<(), ViewError> {
        let now = Instant::now();
        let frame_dt = self.last_frame.map_or(0.0, |t| now.duration_since(t).as_secs_f64());
        self.last_frame = Some(now);
        let paused = self.paused;
        match &mut self.feed {
            Feed::Live(run) => {
                if !paused {
                    if frame_dt > 0.0 {
                        // More steps while the last frame simulated less than the target
                        // and stayed short, by the square root of the shortfall (at most
                        // twice as many: a slow adapter's few frames a second reach the
                        // target in a few frames, not dozens); fewer when it overshot or
                        // took too long.
                        let ratio = self.auto * run.solver.step_dt() / frame_dt;
                        let grow = if frame_dt > MAX_FRAME || ratio > 1.1 * self.target_ratio {
                            0.9
                        } else if ratio < self.target_ratio {
                            (self.target_ratio / ratio).sqrt().clamp(1.0, 2.0)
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
                        left -= run.solver.encode_steps(&mut enc, left.min(BATCH))?;
                        submit_steps(&self.ctx, run, enc);
                    }
                }
                self.rate.update(run.solver.steps(), run.solver.time());
                self.check()?;
            }
            Feed::Replay(r) => {
                r.advance(&self.ctx.queue, if paused { 0.0 } else { frame_dt * self.speed })?;
                self.rate.update(r.shown().1, r.clock());
            }
        }
        Ok(())
    }

    /// The live solver (none in a replay) and its generation (bumped by a restart).
    pub fn live(&self) -> Option<(&GpuSolver, u64)> {
        match &self.feed {
            Feed::Live(run) => Some((&run.solver, self.generation)),
            Feed::Replay(_) => None,
        }
    }

    /// What the surface and sensor passes extract from when `wanted`: the live solver,
    /// or a replay's solver holding the state shown (its generation stays 0: the passes
    /// are built once and read the state it is given); with the version of the state
    /// (the live solver's steps, the replay's index).
    pub fn extraction(&mut self, wanted: bool) -> Result<Option<(&GpuSolver, u64, u64)>, ViewError> {
        match &mut self.feed {
            Feed::Live(run) => Ok(Some((&run.solver, self.generation, run.solver.steps()))),
            Feed::Replay(r) if wanted => {
                let index = r.shown_index();
                Ok(Some((r.holder()?, 0, index)))
            }
            Feed::Replay(_) => Ok(None),
        }
    }

    pub fn particles(&self) -> &ParticleBinding {
        match &self.feed {
            Feed::Live(run) => run.solver.particles(),
            Feed::Replay(r) => r.binding(),
        }
    }

    /// The box's angle now (the timeline's, plus the live turn), degrees.
    pub fn angle_deg(&self) -> f64 {
        self.params.timeline.at(self.time()).angle_deg + self.overrides.turn_deg
    }

    pub fn time(&self) -> f64 {
        match &self.feed {
            Feed::Live(run) => run.solver.time(),
            Feed::Replay(r) => r.shown().0,
        }
    }

    /// Why the health check stopped the live simulation, if it did.
    pub fn stopped(&self) -> Option<&str> {
        self.stopped.as_deref()
    }

    pub fn status(&self) -> Status {
        let (steps, replay, span) = match &self.feed {
            Feed::Live(run) => (run.solver.steps(), false, [0.0, self.params.duration]),
            Feed::Replay(r) => (r.shown().1, true, r.span()),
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
            stopped: self.stopped.clone(),
            waived: self.waived.clone(),
            solves: match &self.feed {
                Feed::Live(run) => run.solver.last_solves().map(|(d, p, e)| (d, p, e, run.solver.step_dt())),
                Feed::Replay(_) => None,
            },
        }
    }
}
