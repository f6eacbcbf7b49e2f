//! The resolved simulation parameters of a scene: everything the solvers need, derived
//! once, with the derivations documented.

use crate::scene::{Dfsph, Eos, KernelSet, NegativePressure, PressureForce, Scene, SolverKind, VMax, Viscosity};
use crate::sim::container::{RoundedBox, restitution};
use crate::sim::kernels::{Kernels, lattice_kernel_sum};
use crate::sim::timeline::Schedule;

/// Parameters in `f64`; each solver converts them to its own precision.
#[derive(Clone, Debug)]
pub struct Params {
    pub dim: u32,
    pub kernel: KernelSet,
    /// Smoothing length h.
    pub h: f64,
    /// Kernel support (h or 2h) and grid cell side.
    pub support: f64,
    /// Particle mass m, kg.
    pub mass: f64,
    /// Rest density ρ0.
    pub rest_density: f64,
    /// The equation of state (WCSPH); `None` with DFSPH.
    pub eos: Option<Eos>,
    /// DFSPH's settings, with `dt_min` resolved; `None` with WCSPH.
    pub dfsph: Option<Dfsph>,
    pub negative_pressure: NegativePressure,
    /// Speed of sound c: √k (linear) or √(Bγ/ρ0) (Tait, at rest); 0 with DFSPH (the
    /// fluid is incompressible).
    pub speed_of_sound: f64,
    pub viscosity: Viscosity,
    pub pressure_force: PressureForce,
    /// The walls' share of the density and the wall pressure force (docs/model.md, walls).
    pub wall_density: bool,
    pub dt: f64,
    pub duration: f64,
    pub output_rate: f64,
    pub v_max: Option<f64>,
    pub container: RoundedBox<f64>,
    pub wall_stiffness: f64,
    pub wall_damping_ratio: f64,
    /// e^(−πξ/√(1−ξ²)), the fraction of normal speed a wall gives back.
    pub wall_factor: f64,
    pub timeline: Schedule,
    /// Initial lattice spacing.
    pub spacing: f64,
    /// The fastest initial velocity of the scene's shapes, m/s.
    pub initial_speed: f64,
}

impl Params {
    /// Resolves a validated scene. ρ0 and m: when only the mass is given, ρ0 is the SPH
    /// density of a particle deep inside the initial lattice, so the fluid starts at
    /// rest density; when only ρ0 is given, m is chosen so that it does; both may be
    /// given explicitly.
    pub fn new(s: &Scene) -> Self {
        let dim = s.dimension;
        let kernels = Kernels::<f64>::new(s.sph.kernel, dim, s.sph.h);
        let lattice = lattice_kernel_sum(&kernels, s.fluid.spacing);
        let (mass, rest_density) = match (s.fluid.particle_mass, s.fluid.rest_density) {
            (Some(m), Some(rho)) => (m, rho),
            (Some(m), None) => (m, m * lattice),
            (None, Some(rho)) => (rho / lattice, rho),
            (None, None) => unreachable!("validation requires particle_mass or rest_density"),
        };
        let speed_of_sound = match s.sph.eos {
            Some(Eos::Linear { k }) => k.sqrt(),
            Some(Eos::Tait { b, gamma }) => (b * gamma / rest_density).sqrt(),
            None => 0.0,
        };
        let dfsph = (s.sph.solver == SolverKind::Dfsph).then(|| {
            let d = s.sph.dfsph.clone().unwrap_or_default();
            Dfsph { dt_min: Some(d.dt_min.unwrap_or(s.dt / 100.0)), ..d }
        });
        let c = &s.container;
        let pad = |v: &[f64]| [v[0], v[1], v.get(2).copied().unwrap_or(0.0)];
        Self {
            dim,
            kernel: s.sph.kernel,
            h: s.sph.h,
            support: kernels.support,
            mass,
            rest_density,
            eos: s.sph.eos.clone(),
            dfsph,
            negative_pressure: s.sph.negative_pressure,
            speed_of_sound,
            viscosity: s.sph.viscosity.clone(),
            pressure_force: s.sph.pressure_force,
            wall_density: s.wall.density,
            dt: s.dt,
            duration: s.duration,
            output_rate: s.output_rate,
            v_max: match s.v_max {
                VMax::Off => None,
                VMax::Limit(v) => Some(v),
            },
            container: RoundedBox::new(dim, pad(&c.min), pad(&c.max), c.corner_radius),
            wall_stiffness: s.wall.stiffness,
            wall_damping_ratio: s.wall.damping_ratio,
            wall_factor: restitution(s.wall.damping_ratio),
            timeline: Schedule::new(&s.timeline, mass),
            spacing: s.fluid.spacing,
            initial_speed: initial_speed(s),
        }
    }

    /// The whole steps at or before `t` (within 1e-9 s): the step of "the state at t"
    /// (README, "Runs and states"). Fixed-dt solvers only.
    pub fn steps_at(&self, t: f64) -> u64 {
        ((t + 1e-9) / self.dt).floor().max(0.0) as u64
    }

    /// Number of steps to cover `seconds` of simulated time. Fixed-dt solvers only.
    pub fn steps_for(&self, seconds: f64) -> u64 {
        (seconds / self.dt - 1e-9).ceil().max(0.0) as u64
    }

    /// The time of the state at `t`: the latest time at or before `t` (within 1e-9 s)
    /// that [`Solver::advance_to`](crate::sim::solver::Solver::advance_to) lands on — the
    /// whole step [`Self::steps_at`].
    pub fn state_time(&self, t: f64) -> f64 {
        self.steps_at(t) as f64 * self.dt
    }

    /// The time a run asked to go on until `t` ends at: the first whole step at or after
    /// `t` (what a scene's duration and `run --until` have always meant).
    pub fn end_time(&self, t: f64) -> f64 {
        self.steps_for(t) as f64 * self.dt
    }

    /// A period of simulated time as the solver can keep it: `seconds` rounded up to
    /// whole steps, at least one.
    pub fn period(&self, seconds: f64) -> f64 {
        self.steps_for(seconds).max(1) as f64 * self.dt
    }

    /// Steps between stored states: the output period rounded up to whole steps.
    pub fn output_interval(&self) -> u64 {
        self.steps_for(1.0 / self.output_rate).max(1)
    }

    /// Simulated seconds between stored states: 1 / output rate, rounded up to whole
    /// steps (interval · dt).
    pub fn output_period(&self) -> f64 {
        self.period(1.0 / self.output_rate)
    }

    /// The `k`-th output time (the initial state's is 0), on a whole step.
    pub fn output_time(&self, k: u64) -> f64 {
        k.saturating_mul(self.output_interval()) as f64 * self.dt
    }

    /// The output times at or before `t` (within 1e-9 s), the initial one included:
    /// the index of the first output time after `t`.
    pub fn outputs_until(&self, t: f64) -> u64 {
        self.steps_at(t) / self.output_interval() + 1
    }

    /// The rate the stored states really have, 1 / output period per s: the scene's
    /// output rate rounded down to whole steps (a video plays them at this rate).
    pub fn stored_rate(&self) -> f64 {
        1.0 / self.output_period()
    }
}

/// The fastest initial velocity of the scene's shapes, m/s.
fn initial_speed(scene: &Scene) -> f64 {
    let norm = |v: &[f64]| v.iter().map(|x| x * x).sum::<f64>().sqrt();
    let balls = scene.fluid.ball.iter().map(|b| b.velocity.as_deref().map_or(0.0, norm));
    balls.chain(scene.fluid.block.iter().map(|b| b.velocity.as_deref().map_or(0.0, norm))).fold(0.0, f64::max)
}
