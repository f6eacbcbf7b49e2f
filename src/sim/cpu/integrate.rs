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
    let friction = env.central.and_then(|c| {
        (c.friction > 0.0).then(|| (Vec3::<R>::from_f64(c.centre), R::c(c.radius), R::one() - R::c(c.friction)))
    });
    pos.par_iter_mut().zip(vel.par_iter_mut()).zip(accel.par_iter()).for_each(|((x, v), a)| {
        let mut nv = *v + *a * kick;
        if let Some(vmax) = k.v_max {
            let s2 = nv.norm2();
            if s2 > vmax * vmax {
                nv = nv * (vmax / s2.sqrt());
            }
        }
        if let Some((c, radius, keep)) = friction
            && (*x - c).norm2() <= radius * radius
        {
            nv = nv * keep;
        }
        let (nx, nv) = k.container.advance(&k.wall, *x, nv, k.dt);
        *x = nx;
        *v = nv;
    });
}
