//! Stages `time_step`, `predict` and `advect` of the incompressible solver (docs/model.md,
//! incompressible solver): the CFL time step from the largest predicted speed, the
//! non-pressure kick v* = v + dt a, and the move x += dt v with the speed cap, the central
//! force's friction and the exact collision with the container (as `integrate`).

use super::Consts;
use super::integrate::{Friction, limit};
use crate::sim::real::{Real, Vec3};
use crate::sim::timeline::Environment;
use rayon::prelude::*;

/// Stage `time_step`: dt = cfl · spacing / max |v_i + dt_max a_i| within [dt_min, dt_max],
/// then shortened to land on `until` when it is nearer than a step: the remaining time is
/// split into equal steps, so the last is never a sliver.
pub fn time_step<R: Real>(k: &Consts<R>, vel: &[Vec3<R>], accel: &[Vec3<R>], now: f64, until: Option<f64>) -> f64 {
    let d = k.dfsph.as_ref().expect("a DFSPH scene's constants");
    let reach = R::c(d.dt_max);
    // The maximum of squares: the same bits in any order.
    let v2 = vel.par_iter().zip(accel).map(|(&v, &a)| (v + a * reach).norm2().f64()).reduce(|| 0.0, f64::max);
    let cfl = if v2 > 0.0 { d.cfl * d.spacing / v2.sqrt() } else { f64::INFINITY };
    let dt = cfl.clamp(d.dt_min, d.dt_max);
    match until {
        Some(t) if t > now => {
            let left = t - now;
            // A rounding's worth over a whole number of steps is not one more step.
            left / (left / dt * (1.0 - 1e-9)).ceil().max(1.0)
        }
        _ => dt,
    }
}

/// Stage `predict`: v* = v + dt a (the non-pressure accelerations).
pub fn predict<R: Real>(accel: &[Vec3<R>], vel: &mut [Vec3<R>], dt: R) {
    vel.par_iter_mut().zip(accel).for_each(|(v, &a)| *v += a * dt);
}

/// How near a face (in spacings) a particle may come when the walls are images.
pub const GAP: f64 = 0.25;

/// What `advect` reads and writes.
pub struct Io<'a, R> {
    pub k: &'a Consts<R>,
    pub env: &'a Environment,
    pub pos: &'a mut [Vec3<R>],
    pub vel: &'a mut [Vec3<R>],
    pub dt: R,
}

/// Stage `advect`: the speed cap, friction, and x += dt v with collision.
pub fn advect<R: Real>(io: Io<R>) {
    let Io { k, env, pos, vel, dt } = io;
    let friction = Friction::of(env).map(|f| f.over(dt / k.dt));
    let gap = R::c(k.dfsph.as_ref().map_or(0.0, |d| d.spacing) * GAP);
    let (lo, hi) =
        ((k.container.centre - k.container.half).to_array(), (k.container.centre + k.container.half).to_array());
    pos.par_iter_mut().zip(vel.par_iter_mut()).for_each(|(x, v)| {
        let nv = limit(k, friction, *x, *v);
        (*x, *v) = k.container.advance(&k.wall, *x, nv, dt);
        if k.ghost_walls {
            // A particle on a face would coincide with its own image and feel no push
            // from it (docs/model.md, walls of the incompressible solver).
            let (mut p, mut u) = (x.to_array(), v.to_array());
            for a in 0..k.container.dim as usize {
                if p[a] < lo[a] + gap {
                    p[a] = lo[a] + gap;
                    u[a] = u[a].max(R::zero());
                } else if p[a] > hi[a] - gap {
                    p[a] = hi[a] - gap;
                    u[a] = u[a].min(R::zero());
                }
            }
            (*x, *v) = (Vec3::from_array(p), Vec3::from_array(u));
        }
    });
}
