//! The engines a run can step on, and [`start`]: a scene made into a ready solver.

use super::DriveError;
use crate::gpu::{Context, GpuSolver};
use crate::scene::Scene;
use crate::scene::init;
use crate::sim::cpu::CpuSolver;
use crate::sim::health::rules::Rules;
use crate::sim::health::{self, Health, HealthError};
use crate::sim::params::Params;
use crate::sim::real::Real;
use crate::sim::solver::Solver;
use std::sync::Arc;

/// The solver a run steps on.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Engine {
    CpuF32,
    CpuF64,
    Gpu,
}

impl Engine {
    pub fn name(self) -> &'static str {
        match self {
            Engine::CpuF32 => "cpu f32",
            Engine::CpuF64 => "cpu f64",
            Engine::Gpu => "gpu f32",
        }
    }
}

/// The engine a command asks for.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Choice {
    /// This engine; an error when it cannot run the scene.
    Only(Engine),
    /// The GPU when an adapter opens and the scene fits it, else the CPU in f32, with
    /// a note saying why.
    Auto,
}

/// A run ready to step: the solver at its initial state (velocities set), the
/// resolved parameters, the health check's bounds for it and its physics rules.
pub struct Started<S: Solver + ?Sized = dyn Solver> {
    pub solver: Box<S>,
    pub params: Params,
    pub health: Health,
    pub rules: Rules,
    /// The scene's `allow_unphysical`: a broken physics rule goes into `waived`, not
    /// into the check's result.
    pub allow_unphysical: bool,
    /// Physics rules broken and let pass, not yet told to the user.
    pub waived: Vec<HealthError>,
    pub engine: Engine,
    pub particles: usize,
    /// What the caller should tell the user before the first step: why the engine is
    /// not the one asked for, magnitudes f32 cannot hold.
    pub notes: Vec<String>,
}

impl<S: Solver + ?Sized> Started<S> {
    /// The health check of every step since the last check (the solver's health log;
    /// the current state when no step was taken), its bounds then its physics rules:
    /// `Ok(Err(rule))` for the first rule a step breaks (a physics rule the scene allows
    /// is kept in `waived` instead).
    pub fn check(&mut self) -> Result<Result<(), HealthError>, DriveError> {
        let (mut log, full) = self.solver.health_log()?;
        if log.is_empty() || full {
            log.push(self.solver.health()?);
        }
        for s in &log {
            if let Err(e) = self.health.check(s) {
                return Ok(Err(e));
            }
            match self.rules.observe(s) {
                Some(e) if self.allow_unphysical => self.waived.push(e),
                Some(e) => return Ok(Err(e)),
                None => {}
            }
        }
        Ok(Ok(()))
    }
}

/// The particles a run starts from: the scene's lattice and initial velocities, or
/// given ones (the stability study's perturbed starts).
pub struct Initial {
    pub points: Vec<[f64; 3]>,
    pub velocities: Vec<[f64; 3]>,
}

impl Initial {
    pub fn of(scene: &Scene) -> Self {
        let points = init::lattice_points(scene);
        let velocities =
            if init::starts_moving(scene) { init::initial_velocities(scene) } else { vec![[0.0; 3]; points.len()] };
        Self { points, velocities }
    }
}

/// `scene` ready to step on the chosen engine; `gpu` is the device to use for the GPU
/// engine (one is opened when it is `None`).
pub fn start(scene: &Scene, choice: Choice, gpu: Option<&Arc<Context>>) -> Result<Started, DriveError> {
    start_from(scene, Initial::of(scene), choice, gpu)
}

/// [`start`] from given particles.
pub fn start_from(
    scene: &Scene,
    initial: Initial,
    choice: Choice,
    gpu: Option<&Arc<Context>>,
) -> Result<Started, DriveError> {
    let params = Params::new(scene);
    let mut notes = Vec::new();
    let (solver, engine): (Box<dyn Solver>, Engine) = match choice {
        Choice::Only(Engine::CpuF32) => {
            (Box::new(CpuSolver::<f32>::new(params.clone(), &initial.points)), Engine::CpuF32)
        }
        Choice::Only(Engine::CpuF64) => {
            (Box::new(CpuSolver::<f64>::new(params.clone(), &initial.points)), Engine::CpuF64)
        }
        Choice::Only(Engine::Gpu) => (Box::new(gpu_solver(&params, &initial.points, gpu)?), Engine::Gpu),
        Choice::Auto => match gpu_solver(&params, &initial.points, gpu) {
            Ok(g) => (Box::new(g), Engine::Gpu),
            Err(e) => {
                notes.push(format!("note: running on the CPU: {e}"));
                (Box::new(CpuSolver::<f32>::new(params.clone(), &initial.points)), Engine::CpuF32)
            }
        },
    };
    let mut started = ready(scene, solver, params, engine, &initial)?;
    notes.append(&mut started.notes);
    started.notes = notes;
    Ok(started)
}

/// `scene` ready to step on the GPU solver itself (the viewer draws from its buffers).
pub fn start_gpu(scene: &Scene, ctx: &Arc<Context>) -> Result<Started<GpuSolver>, DriveError> {
    let params = Params::new(scene);
    let initial = Initial::of(scene);
    let solver = Box::new(GpuSolver::new(ctx.clone(), params.clone(), &initial.points)?);
    ready(scene, solver, params, Engine::Gpu, &initial)
}

/// `scene` ready to step on the CPU reference itself, in precision `R` (the studies
/// that read its particles directly).
pub fn start_cpu<R: Real>(scene: &Scene) -> Result<Started<CpuSolver<R>>, DriveError> {
    let params = Params::new(scene);
    let initial = Initial::of(scene);
    let solver = Box::new(CpuSolver::<R>::new(params.clone(), &initial.points));
    let engine = if R::NAME == f64::NAME { Engine::CpuF64 } else { Engine::CpuF32 };
    ready(scene, solver, params, engine, &initial)
}

fn gpu_solver(params: &Params, points: &[[f64; 3]], gpu: Option<&Arc<Context>>) -> Result<GpuSolver, DriveError> {
    let ctx = match gpu {
        Some(c) => c.clone(),
        None => Arc::new(Context::new()?),
    };
    Ok(GpuSolver::new(ctx, params.clone(), points)?)
}

/// Sets the initial velocities and arms the health check.
fn ready<S: Solver + ?Sized>(
    scene: &Scene,
    mut solver: Box<S>,
    params: Params,
    engine: Engine,
    initial: &Initial,
) -> Result<Started<S>, DriveError> {
    if initial.velocities.iter().any(|v| *v != [0.0; 3]) {
        solver.set_velocities(&initial.velocities)?;
    }
    let health = Health::new(&params, initial.points.len());
    let notes = if engine == Engine::CpuF64 {
        Vec::new()
    } else {
        health::f32_warnings(&params).into_iter().map(|w| format!("warning: {w}")).collect()
    };
    let (rules, allow_unphysical, waived) = (Rules::new(&params), scene.allow_unphysical, Vec::new());
    let particles = initial.points.len();
    Ok(Started { solver, params, health, rules, allow_unphysical, waived, engine, particles, notes })
}
