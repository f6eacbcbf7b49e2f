//! The uniform structs shared with WGSL (shaders/common.wgsl, prefix_sum.wgsl,
//! field.wgsl, sensor.wgsl), laid out by encase (`ShaderType`; written with
//! src/gpu/shareable.rs's `uniform_bytes`); tests/gpu/shaders.rs checks each against
//! naga's layout member by member.

use super::shareable::Vec4;
use crate::scene::{self, Eos};
use crate::sim::params::Params;
use crate::sim::timeline::{Environment, Overrides, Schedule};
use encase::ShaderType;

/// `struct Sim` in common.wgsl: the constants of every pass.
#[derive(Clone, Copy, Debug, Default, PartialEq, ShaderType)]
pub struct Sim {
    pub origin: Vec4<f32>,
    pub dims: Vec4<u32>,
    pub box_centre: Vec4<f32>,
    pub box_inner: Vec4<f32>,
    pub n: u32,
    pub clamp_negative: u32,
    pub h: f32,
    pub support: f32,
    pub support2: f32,
    pub mass: f32,
    pub poly6_c: f32,
    pub spiky_c: f32,
    pub visc_lap_c: f32,
    pub bspline_c: f32,
    pub rest_density: f32,
    pub eos_k: f32,
    pub eos_gamma: f32,
    pub speed_of_sound: f32,
    pub mu: f32,
    pub alpha: f32,
    pub beta: f32,
    pub eta2: f32,
    pub dt: f32,
    pub v_max: f32,
    pub wall_factor: f32,
    pub central_eps: f32,
    /// DFSPH (zeros otherwise): the density and divergence tolerances, ω, α's floor.
    pub dfsph_error: Vec4<f32>,
    /// DFSPH: cfl · spacing, dt_min, dt_max, the closest a particle comes to a face.
    pub dfsph_step: Vec4<f32>,
    pub max_iterations: u32,
    pub min_neighbours: u32,
}

/// `struct Step` in common.wgsl: the timeline's values for one step.
#[derive(Clone, Copy, Debug, Default, PartialEq, ShaderType)]
pub struct Step {
    pub gravity: Vec4<f32>,
    pub central: Vec4<f32>,
    pub central_accel: f32,
    pub friction_keep: f32,
    pub central_on: u32,
    pub friction_on: u32,
    pub slot: u32,
    /// DFSPH: the time a step lands on when it is near (hi + lo, f32 each); hi < 0: none.
    pub until_hi: f32,
    pub until_lo: f32,
}

/// `struct TimelineHead` in shaders/timeline.wgsl: how many keyframes of each kind the
/// frames hold, and the viewer's overrides (src/gpu/timeline.rs).
#[derive(Clone, Copy, Debug, Default, PartialEq, ShaderType)]
pub struct TimelineHead {
    pub gravity_n: u32,
    pub angle_n: u32,
    pub central_n: u32,
    pub gravity_on: u32,
    pub central_on: u32,
    pub turn_deg: f32,
}

impl TimelineHead {
    pub fn new(schedule: &Schedule, o: &Overrides) -> Self {
        let (gravity, angle) = schedule.keyframes();
        Self {
            gravity_n: gravity.len() as u32,
            angle_n: angle.len() as u32,
            central_n: schedule.central_forces().len() as u32,
            gravity_on: u32::from(o.gravity),
            central_on: u32::from(o.central),
            turn_deg: o.turn_deg as f32,
        }
    }
}

/// The frames `TimelineHead` counts, as shaders/timeline.wgsl reads them: gravity's
/// keyframes (t, g), the box angle's (t, degrees), two per central force (start, end,
/// F/m, radius) and (centre, friction); one zero frame when there are none.
pub fn timeline_frames(schedule: &Schedule) -> Vec<[f32; 4]> {
    let (gravity, angle) = schedule.keyframes();
    let key = |k: &[f64; 2]| [k[0] as f32, k[1] as f32, 0.0, 0.0];
    let mut frames: Vec<[f32; 4]> = gravity.iter().chain(angle).map(key).collect();
    for c in schedule.central_forces() {
        frames.push([c.start as f32, c.end as f32, c.accel as f32, c.radius as f32]);
        frames.push([c.centre[0] as f32, c.centre[1] as f32, c.centre[2] as f32, c.friction as f32]);
    }
    if frames.is_empty() {
        frames.push([0.0; 4]);
    }
    frames
}

/// `struct Control` in common.wgsl: the incompressible solver's clock and the state of
/// its running solve, kept on the GPU (written by dfsph.wgsl and advect.wgsl).
#[derive(Clone, Copy, Debug, Default, PartialEq, ShaderType)]
pub struct Control {
    /// The rounds' indirect dispatch arguments while a solve runs.
    pub full: Vec4<u32>,
    pub dt: f32,
    pub dt_last: f32,
    pub time_hi: f32,
    pub time_lo: f32,
    /// The step lands on `until`.
    pub land: u32,
    pub iterations: u32,
    pub done: u32,
    pub div_iterations: u32,
    pub div_error: f32,
    pub dens_iterations: u32,
    pub dens_error: f32,
    /// Bit 0: the divergence solve reached its cap; bit 1: the density solve; bit 2:
    /// a solve ran out of the rounds encoded (the batch is taken again).
    pub capped: u32,
}

/// `struct ScanLevel` in prefix_sum.wgsl.
#[derive(Clone, Copy, Debug, Default, PartialEq, ShaderType)]
pub struct ScanLevel {
    pub n: u32,
}

impl Sim {
    /// The constants of a scene with `n` particles, rounded to f32 as `Consts<f32>` does.
    pub fn new(p: &Params, n: u32) -> Self {
        let [poly6_c, spiky_c, _, visc_lap_c] = crate::sim::kernels::muller_constants(p.dim, p.support);
        let (origin, dims) = crate::sim::cpu::grid::geometry(p.dim, &p.container, p.support);
        let c = p.container.cast::<f32>();
        let inner = c.inner();
        let (eos_k, eos_gamma) = match p.eos {
            Some(Eos::Linear { k }) => (k, 1.0),
            Some(Eos::Tait { b, gamma }) => (b, gamma),
            // The GPU refuses DFSPH scenes (gpu::solver); no pressure from an EOS.
            None => (0.0, 1.0),
        };
        let (mu, alpha, beta, eta2) = match p.viscosity {
            scene::Viscosity::Laplacian { mu } => (mu, 0.0, 0.0, 0.0),
            scene::Viscosity::Monaghan { alpha, beta, eta2 } => (0.0, alpha, beta, eta2 * p.h * p.h),
        };
        let cells = dims.iter().product::<u32>();
        Self {
            origin: Vec4([origin[0] as f32, origin[1] as f32, origin[2] as f32, p.support as f32]),
            dims: Vec4([dims[0], dims[1], dims[2], cells]),
            box_centre: Vec4([c.centre.x, c.centre.y, c.centre.z, c.radius]),
            box_inner: Vec4([inner.x, inner.y, inner.z, c.pushback()]),
            n,
            clamp_negative: u32::from(p.negative_pressure == scene::NegativePressure::Clamp),
            h: p.h as f32,
            support: p.support as f32,
            support2: (p.support * p.support) as f32,
            mass: p.mass as f32,
            poly6_c: poly6_c as f32,
            spiky_c: spiky_c as f32,
            visc_lap_c: visc_lap_c as f32,
            bspline_c: crate::sim::kernels::bspline_constant(p.dim, p.h) as f32,
            rest_density: p.rest_density as f32,
            eos_k: eos_k as f32,
            eos_gamma: eos_gamma as f32,
            speed_of_sound: p.speed_of_sound as f32,
            mu: mu as f32,
            alpha: alpha as f32,
            beta: beta as f32,
            eta2: eta2 as f32,
            dt: p.dt as f32,
            v_max: p.v_max.map_or(-1.0, |v| v as f32),
            wall_factor: p.wall_factor as f32,
            central_eps: (p.h as f32) * 1e-3,
            ..Self::dfsph(p)
        }
    }
}

impl Sim {
    /// The DFSPH members, as `Consts<f32>` has them.
    fn dfsph(p: &Params) -> Self {
        let Some(d) = crate::sim::cpu::Consts::<f32>::new(p).dfsph else { return Self::default() };
        Self {
            dfsph_error: Vec4([d.density_error, d.divergence_error, d.relaxation, d.eps]),
            dfsph_step: Vec4([
                (d.cfl * d.spacing) as f32,
                d.dt_min as f32,
                d.dt_max as f32,
                (d.spacing * crate::sim::cpu::advect::GAP) as f32,
            ]),
            max_iterations: d.max_iterations,
            min_neighbours: d.min_neighbours as u32,
            ..Self::default()
        }
    }
}

impl Control {
    /// Before the first step: no time, the scene's dt for the first divergence solve,
    /// and the particles' workgroups for the iteration passes.
    pub fn start(p: &Params, n: u32) -> Self {
        let (x, y) = super::pipeline::groups(n);
        Self { full: Vec4([x, y, 1, 0]), dt_last: p.dt as f32, ..Self::default() }
    }
}

impl Step {
    /// The timeline at one step; `first` gives the half kick of the leapfrog's start;
    /// `slot` is the step's place in the health log.
    pub fn new(p: &Params, env: &Environment, first: bool, slot: u32) -> Self {
        let g = env.gravity;
        let kick = if first { p.dt * 0.5 } else { p.dt };
        let mut s = Step {
            gravity: Vec4([g[0] as f32, g[1] as f32, g[2] as f32, kick as f32]),
            slot,
            until_hi: -1.0,
            ..Default::default()
        };
        if let Some(c) = env.central {
            s.central = Vec4([c.centre[0] as f32, c.centre[1] as f32, c.centre[2] as f32, c.radius as f32]);
            s.central_accel = c.accel as f32;
            s.central_on = 1;
            s.friction_on = u32::from(c.friction > 0.0);
            s.friction_keep = 1.0 - c.friction as f32;
        }
        s
    }

    /// The same step landing on `until` (s) when it is near (DFSPH).
    pub fn until(self, until: f64) -> Self {
        let hi = until as f32;
        Self { until_hi: hi, until_lo: (until - f64::from(hi)) as f32, ..self }
    }
}

/// `struct HealthRecord` in shaders/health.wgsl: the health summary's sums over some
/// particles (a chunk's, or a step's in the health log).
#[derive(Clone, Copy, Debug, Default, PartialEq, ShaderType)]
pub struct HealthRecord {
    pub nf: u32,
    pub nf_id: u32,
    pub out: u32,
    pub out_id: u32,
    pub fast: u32,
    pub v2: f32,
    pub ke: f32,
    pub cap: u32,
    pub pe: f32,
    pub u: f32,
    /// DFSPH (zeros otherwise): the clock after the step and its solves (as `Control`).
    pub time_hi: f32,
    pub time_lo: f32,
    pub dt: f32,
    pub div_iterations: u32,
    pub dens_iterations: u32,
    pub dens_error: f32,
    pub capped: u32,
}

/// `struct Surf` in shaders/field.wgsl: the marching-spheres and level-curve constants.
#[derive(Clone, Copy, Debug, Default, PartialEq, ShaderType)]
pub struct Surf {
    pub window: Vec4<f32>,
    pub grid: Vec4<f32>,
    pub k: u32,
    pub steps: u32,
    pub field: u32,
    pub refine: u32,
    pub radius: f32,
    pub zb_radius: f32,
    pub res: u32,
    pub halvings: u32,
    pub spray: u32,
    pub droplet_radius: f32,
    pub rim: u32,
    pub cap: f32,
    pub lean2: f32,
    pub lo: Vec4<f32>,
    pub hi: Vec4<f32>,
}

/// `struct Sensor` in shaders/sensor.wgsl: the slice's frame and quantity.
#[derive(Clone, Copy, Debug, Default, PartialEq, ShaderType)]
pub struct Sensor {
    pub origin: Vec4<f32>,
    pub du: Vec4<f32>,
    pub dv: Vec4<f32>,
    pub k: u32,
    pub quantity: u32,
}
