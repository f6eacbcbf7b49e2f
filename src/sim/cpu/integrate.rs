//! Stage `integrate`: the leapfrog update, the terminal-velocity cap, the central
//! force's friction, and the move with exact collision against the container and the
//! damped-spring response (docs/model.md: time integration, central force, walls).

use super::Consts;
use crate::sim::real::{Real, Vec3};
use crate::sim::timeline::Environment;
use rayon::prelude::*;

/// What the stage reads (constants, the timeline's values, the accelerations) and
/// writes (positions and velocities). `first`: this is the first step, so v(−dt/2) is
/// not known yet and the velocity gets a half Euler step v(dt/2) = v(0) + a dt/2
/// (docs/model.md, time integration).
pub struct Io<'a, R> {
    pub k: &'a Consts<R>,
    pub env: &'a Environment,
    pub accel: &'a [Vec3<R>],
    pub pos: &'a mut [Vec3<R>],
    pub vel: &'a mut [Vec3<R>],
    pub first: bool,
}

pub fn run<R: Real>(io: Io<R>) {
    let Io { k, env, accel, pos, vel, first } = io;
    let kick = if first { k.dt * R::c(0.5) } else { k.dt };
    let friction = Friction::of(env);
    pos.par_iter_mut().zip(vel.par_iter_mut()).zip(accel.par_iter()).for_each(|((x, v), a)| {
        let nv = limit(k, friction, *x, *v + *a * kick);
        (*x, *v) = k.container.advance(&k.wall, *x, nv, k.dt);
    });
}

/// The central force's friction while it acts: centre, radius and the share of the
/// velocity kept.
#[derive(Clone, Copy, Debug)]
pub struct Friction<R> {
    centre: Vec3<R>,
    radius: R,
    keep: R,
}

impl<R: Real> Friction<R> {
    pub fn of(env: &Environment) -> Option<Self> {
        env.central.and_then(|c| {
            (c.friction > 0.0).then(|| Self {
                centre: Vec3::from_f64(c.centre),
                radius: R::c(c.radius),
                keep: R::one() - R::c(c.friction),
            })
        })
    }

    /// The friction over a step of `steps` of the scene's dt: μ_f is a damping per step
    /// of the scene's dt (docs/model.md), so an incompressible step of another length
    /// keeps (1 − μ_f)^steps.
    pub fn over(self, steps: R) -> Self {
        Self { keep: self.keep.powf(steps), ..self }
    }
}

/// A new velocity at `x` after the terminal-velocity cap and the friction.
#[inline]
pub fn limit<R: Real>(k: &Consts<R>, friction: Option<Friction<R>>, x: Vec3<R>, mut v: Vec3<R>) -> Vec3<R> {
    if let Some(vmax) = k.v_max {
        let s2 = v.norm2();
        if s2 > vmax * vmax {
            v = v * (vmax / s2.sqrt());
        }
    }
    if let Some(f) = friction
        && (x - f.centre).norm2() <= f.radius * f.radius
    {
        v = v * f.keep;
    }
    v
}
