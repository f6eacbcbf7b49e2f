//! The health check of a run: the same rules for `run` (CPU and GPU), `replay`, the
//! viewer and a stability study. A [`Summary`] of the particles (computed on the CPU by
//! [`Summary::of`], on the GPU by the `health` reduction pass, its twin) is checked
//! against [`Health`]'s bounds, derived from the scene; the first violation is an error
//! that names the step, the time, the particle and the limit; [`rules`] then judges
//! whether the run is still physics. See docs/health.md.

pub mod energy;
pub mod log;
pub mod rules;

use crate::scene::{Eos, KernelSet};
use crate::sim::kernels::{bspline_constant, muller_constants};
use crate::sim::params::Params;
use crate::sim::real::{Real, Vec3};
use crate::sim::state::State;
use rules::{ALLOW_FLAG, Rule};
use thiserror::Error;

/// A state's speed bound is this many times the largest speed the scene can expect.
pub const SPEED_FACTOR: f64 = 10.0;
/// The kinetic energy bound is this many times the work the scene's body forces can do
/// across the box (plus the energy of the fluid moving at the speed of sound).
pub const ENERGY_FACTOR: f64 = 100.0;

/// What the check needs of a state: counts, the first offending particle by id, the
/// fastest particle and the kinetic energy (over the finite particles).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Summary {
    pub step: u64,
    pub time: f64,
    pub particles: u32,
    /// Particles with a non-finite position or velocity, and the lowest such id.
    pub non_finite: u32,
    pub first_non_finite: u32,
    /// Finite particles outside the container, and the lowest such id.
    pub outside: u32,
    pub first_outside: u32,
    /// The largest speed, m/s, and the lowest id that has it.
    pub max_speed: f64,
    pub fastest: u32,
    /// ½ m Σ |v|², J.
    pub kinetic_energy: f64,
    /// Finite particles at the v_max cap, |v| ≥ [`rules::AT_CAP`] v_max (0 without v_max).
    pub at_cap: u32,
    /// −m Σ g·(x − c) over the finite particles, c the container's centre, J.
    pub potential_energy: f64,
    /// Σ m e(ρ) over the finite particles ([`energy::EosEnergy`]) with the densities
    /// of the last density pass (0 before the first), J.
    pub internal_energy: f64,
    /// DFSPH: the step's density solve ended at its iteration cap above tolerance.
    pub density_capped: bool,
}

/// The particles a [`Summary`] is made of, in the solver's order: `id[i]` is the id of
/// the particle at `i`; `density` is the last density pass's (empty before the first).
pub struct Sample<'a, R> {
    pub pos: &'a [Vec3<R>],
    pub vel: &'a [Vec3<R>],
    pub density: &'a [R],
    pub id: &'a [u32],
}

impl Summary {
    /// The CPU twin of the GPU `health` pass, under `gravity` (m/s², the box's frame):
    /// "outside" is sdf > `tolerance` (m), computed in precision R like the solver.
    /// Summed in fixed chunks of [`CHUNK`] particles on the thread pool and the chunks
    /// merged in order, so the sums do not depend on the number of threads.
    pub fn of<R: Real>(p: &Params, step: u64, time: f64, gravity: [f64; 3], at: Sample<'_, R>, tolerance: f64) -> Self {
        use rayon::prelude::*;
        let n = at.pos.len();
        let chunk = |c: usize| {
            let r = c * CHUNK..((c + 1) * CHUNK).min(n);
            let d = if at.density.is_empty() { &[][..] } else { &at.density[r.clone()] };
            let part = Sample { pos: &at.pos[r.clone()], vel: &at.vel[r.clone()], density: d, id: &at.id[r] };
            Partial::of(p, gravity, part, tolerance)
        };
        let parts: Vec<Partial<R>> = (0..n.div_ceil(CHUNK)).into_par_iter().map(chunk).collect();
        let all = parts.into_iter().fold(Partial::default(), Partial::merge);
        Summary {
            step,
            time,
            particles: n as u32,
            non_finite: all.non_finite,
            first_non_finite: all.nf_id,
            outside: all.outside,
            first_outside: all.out_id,
            max_speed: all.max2.f64().sqrt(),
            fastest: if all.fast_id == u32::MAX { 0 } else { all.fast_id },
            kinetic_energy: 0.5 * p.mass * all.ke2,
            at_cap: all.at_cap,
            potential_energy: p.mass * all.height,
            internal_energy: p.mass * all.e,
            density_capped: false,
        }
    }

    /// A stored state (f32, id order), under the timeline's gravity at its time.
    /// Positions rounded from an f64 run may lie just outside the wall, so "outside"
    /// allows for the rounding of f32 coordinates.
    pub fn of_state(p: &Params, s: &State) -> Self {
        let v = |a: &[[f32; 3]]| -> Vec<Vec3<f64>> { a.iter().map(|x| Vec3::from_array(x.map(f64::from))).collect() };
        let ids: Vec<u32> = (0..s.len() as u32).collect();
        let density: Vec<f64> = s.density.iter().map(|&r| f64::from(r)).collect();
        let at = Sample { pos: &v(&s.pos), vel: &v(&s.vel), density: &density, id: &ids };
        Self::of(p, s.step, s.time, p.timeline.at(s.time).gravity, at, f32_rounding(p))
    }
}

/// Particles per chunk of [`Summary::of`]'s sums.
pub const CHUNK: usize = 4096;

/// The sums of one chunk of particles.
#[derive(Clone, Copy, Debug)]
struct Partial<R> {
    non_finite: u32,
    nf_id: u32,
    outside: u32,
    out_id: u32,
    max2: R,
    fast_id: u32,
    at_cap: u32,
    ke2: f64,
    height: f64,
    e: f64,
}

impl<R: Real> Default for Partial<R> {
    fn default() -> Self {
        Self {
            non_finite: 0,
            nf_id: u32::MAX,
            outside: 0,
            out_id: u32::MAX,
            max2: R::zero(),
            fast_id: u32::MAX,
            at_cap: 0,
            ke2: 0.0,
            height: 0.0,
            e: 0.0,
        }
    }
}

impl<R: Real> Partial<R> {
    fn of(p: &Params, gravity: [f64; 3], at: Sample<'_, R>, tolerance: f64) -> Self {
        let Sample { pos, vel, density, id } = at;
        let container = p.container.cast::<R>();
        let centre = p.container.centre.to_f64();
        let tol = R::c(tolerance);
        let cap2 = p.v_max.map(|v| R::c(rules::AT_CAP * v)).map(|c| c * c);
        let energy = energy::EosEnergy::of(p);
        let mut s = Self::default();
        for (i, ((x, v), &k)) in pos.iter().zip(vel).zip(id).enumerate() {
            if !x.is_finite() || !v.is_finite() {
                s.non_finite += 1;
                s.nf_id = s.nf_id.min(k);
                continue;
            }
            let xf = x.to_f64();
            s.height -= (0..3).map(|c| gravity[c] * (xf[c] - centre[c])).sum::<f64>();
            s.e += density.get(i).map_or(0.0, |r| energy.at(r.f64()));
            if container.sdf(*x) > tol {
                s.outside += 1;
                s.out_id = s.out_id.min(k);
            }
            let v2 = v.dot(*v);
            s.at_cap += u32::from(cap2.is_some_and(|c| v2 >= c));
            if v2 > s.max2 || (v2 == s.max2 && k < s.fast_id) {
                s.max2 = v2;
                s.fast_id = k;
            }
            // In f64 from the components, as a stored state's summary adds them, so the
            // two differ only by the order of the sum (not by R's rounding of v · v).
            let [vx, vy, vz] = v.to_f64();
            s.ke2 += vx * vx + vy * vy + vz * vz;
        }
        s
    }

    /// `self` then `b`: the lower id wins a tie.
    fn merge(self, b: Self) -> Self {
        let faster = b.max2 > self.max2 || (b.max2 == self.max2 && b.fast_id < self.fast_id);
        let (max2, fast_id) = if faster { (b.max2, b.fast_id) } else { (self.max2, self.fast_id) };
        Self {
            non_finite: self.non_finite + b.non_finite,
            nf_id: self.nf_id.min(b.nf_id),
            outside: self.outside + b.outside,
            out_id: self.out_id.min(b.out_id),
            max2,
            fast_id,
            at_cap: self.at_cap + b.at_cap,
            ke2: self.ke2 + b.ke2,
            height: self.height + b.height,
            e: self.e + b.e,
        }
    }
}

/// The largest rounding error of an f32 coordinate inside the container (two ulps of
/// its largest coordinate), m.
pub fn f32_rounding(p: &Params) -> f64 {
    let c = &p.container;
    let extent = (0..3).map(|k| c.centre.to_f64()[k].abs() + c.half.to_f64()[k]).fold(0.0, f64::max);
    2.0 * f64::from(f32::EPSILON) * extent
}

/// The first violated rule.
#[derive(Clone, Debug, Error, PartialEq)]
pub enum HealthError {
    #[error("step {step}, t = {time:.6} s: particle {particle} is not finite ({count} non-finite particles)")]
    NonFinite { step: u64, time: f64, particle: u32, count: u32 },
    #[error("step {step}, t = {time:.6} s: particle {particle} is outside the container ({count} outside)")]
    Outside { step: u64, time: f64, particle: u32, count: u32 },
    #[error(
        "step {step}, t = {time:.6} s: particle {particle} moves at {speed:.4e} m/s, over the limit {limit:.4e} m/s \
         ({SPEED_FACTOR} × the largest expected speed)"
    )]
    Speed { step: u64, time: f64, particle: u32, speed: f64, limit: f64 },
    #[error(
        "step {step}, t = {time:.6} s: kinetic energy {energy:.4e} J, over the limit {limit:.4e} J \
         ({ENERGY_FACTOR} × the work of the body forces across the box + ½ M c₀²; fastest particle {particle})"
    )]
    Energy { step: u64, time: f64, particle: u32, energy: f64, limit: f64 },
    /// A physics rule ([`rules`]) broken beyond its threshold, from `step` on.
    #[error(
        "step {step}, t = {time:.6} s: rule `{rule}` broken ({threshold}): {value}; the run has stopped being \
         physics ({ALLOW_FLAG} goes on)",
        threshold = .rule.threshold()
    )]
    Unphysical { rule: Rule, step: u64, time: f64, value: String },
}

/// The bounds of a scene.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Health {
    /// m/s: `SPEED_FACTOR` × max(c₀, v_max, √(2 a L), v₀), with a the strongest body
    /// force per mass of the timeline, L the container's largest extent and v₀ the
    /// fastest initial velocity of the shapes.
    pub max_speed: f64,
    /// J: `ENERGY_FACTOR` × M (a L + ½ v₀²), the work of the strongest body force across
    /// the box and the initial motion, plus ½ M c₀², every particle at the speed of
    /// sound (which a weakly compressible fluid stays far below).
    pub max_kinetic_energy: f64,
}

impl Health {
    /// The bounds for `particles` particles of `scene`, resolved as `p`.
    pub fn new(p: &Params, particles: usize) -> Self {
        let l = 2.0 * p.container.half.to_f64().iter().fold(0.0f64, |a, &b| a.max(b));
        let a = strongest_force(p);
        let c0 = p.speed_of_sound;
        let v0 = p.initial_speed;
        let expected = c0.max(p.v_max.unwrap_or(0.0)).max((2.0 * a * l).sqrt()).max(v0);
        let total_mass = p.mass * particles as f64;
        Self {
            max_speed: SPEED_FACTOR * expected,
            max_kinetic_energy: total_mass * (ENERGY_FACTOR * (a * l + 0.5 * v0 * v0) + 0.5 * c0 * c0),
        }
    }

    /// `Ok` for a healthy state; else the first rule it breaks, in this order:
    /// non-finite, outside, speed, kinetic energy.
    pub fn check(&self, s: &Summary) -> Result<(), HealthError> {
        let (step, time) = (s.step, s.time);
        if s.non_finite > 0 {
            return Err(HealthError::NonFinite { step, time, particle: s.first_non_finite, count: s.non_finite });
        }
        if s.outside > 0 {
            return Err(HealthError::Outside { step, time, particle: s.first_outside, count: s.outside });
        }
        if !within(s.max_speed, self.max_speed) {
            return Err(HealthError::Speed {
                step,
                time,
                particle: s.fastest,
                speed: s.max_speed,
                limit: self.max_speed,
            });
        }
        if !within(s.kinetic_energy, self.max_kinetic_energy) {
            let limit = self.max_kinetic_energy;
            return Err(HealthError::Energy { step, time, particle: s.fastest, energy: s.kinetic_energy, limit });
        }
        Ok(())
    }
}

/// `x ≤ limit`; false for NaN.
fn within(x: f64, limit: f64) -> bool {
    x <= limit
}

/// The strongest gravity or central force per mass over the timeline, m/s².
fn strongest_force(p: &Params) -> f64 {
    let g = (0..=100)
        .map(|i| p.timeline.at(p.duration * i as f64 / 100.0).gravity.iter().map(|g| g * g).sum::<f64>().sqrt())
        .fold(0.0, f64::max);
    p.timeline.central_forces().iter().map(|c| c.accel.abs()).fold(g, f64::max)
}

/// Magnitudes a step computes with, for [`f32_warnings`]: (what, value).
fn magnitudes(p: &Params) -> Vec<(&'static str, f64)> {
    let s = p.support;
    // The largest kernel constant, and the kernel's value at r = 0.
    let (kernel, w0) = match p.kernel {
        KernelSet::Muller => {
            let c = muller_constants(p.dim, s);
            (c.into_iter().fold(0.0, f64::max), c[0] * s.powi(6))
        }
        KernelSet::Bspline => (bspline_constant(p.dim, p.h), bspline_constant(p.dim, p.h)),
    };
    let extent = p.container.half.to_f64().iter().fold(0.0f64, |a, &b| a.max(b));
    let pressure = match p.eos {
        Some(Eos::Linear { k }) => k * p.rest_density,
        Some(Eos::Tait { b, .. }) => b,
        // DFSPH: the hydrostatic pressure of a column as tall as the box.
        None => p.rest_density * strongest_force(p) * 2.0 * extent,
    };
    vec![
        ("particle mass", p.mass),
        ("rest density", p.rest_density),
        ("smoothing length", p.h),
        ("lattice spacing", p.spacing),
        ("container size", extent),
        ("squared support", s * s),
        ("support to the sixth (poly6 kernel)", s.powi(6)),
        ("kernel constant", kernel),
        ("density of one particle (m W(0))", p.mass * w0),
        ("squared speed of sound", p.speed_of_sound * p.speed_of_sound),
        ("pressure scale", pressure),
        ("pressure acceleration scale (p / (ρ0 h))", pressure / (p.rest_density * p.h)),
        ("time step", p.dt),
    ]
}

/// The scene's magnitudes that f32 (the GPU, `--precision f32`) cannot hold with room
/// for the products a step forms: beyond 1e30 or below 1e-30 (f32 overflows past
/// 3.4e38 and loses precision below 1.2e-38). Empty for scenes in ordinary SI ranges.
pub fn f32_warnings(p: &Params) -> Vec<String> {
    magnitudes(p)
        .into_iter()
        .filter(|&(_, v)| v != 0.0 && !(1e-30..=1e30).contains(&v.abs()))
        .map(|(what, v)| {
            format!("{what} {v:.3e} is out of f32's safe range (1e-30 … 1e30): f32 runs will not be finite")
        })
        .collect()
}
