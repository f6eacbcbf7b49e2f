//! Stage `forces`: the acceleration of each particle (docs/model.md): the symmetric or
//! Müller pressure force, the wall pressure force when walls count, Laplacian or
//! Monaghan viscosity, gravity, and the central force. It walks the neighbour lists the
//! `density` stage recorded (same cell order).

use super::{Consts, Visc};
use crate::sim::cpu::density::Neighbours;
use crate::sim::real::{Real, Vec3};
use crate::sim::timeline::Environment;
use crate::sim::wall::wall_accel;
use rayon::prelude::*;

/// Inputs of the forces stage, all in sorted order.
pub struct Inputs<'a, R> {
    pub pos: &'a [Vec3<R>],
    pub vel: &'a [Vec3<R>],
    pub density: &'a [R],
    pub pressure: &'a [R],
}

pub fn compute<R: Real>(nb: &Neighbours, inp: &Inputs<R>, k: &Consts<R>, env: &Environment, accel: &mut [Vec3<R>]) {
    let gravity = Vec3::<R>::from_f64(env.gravity);
    let central = env.central.map(|c| (Vec3::<R>::from_f64(c.centre), R::c(c.accel), R::c(c.radius)));
    let eps = k.kernels.h * R::c(1e-3);
    let accel_of = |i: usize, neighbours: &[u32]| {
        let (xi, vi, rhoi, pi) = (inp.pos[i], inp.vel[i], inp.density[i], inp.pressure[i]);
        let pi_rho2 = pi / (rhoi * rhoi);
        // f: forces per volume (divided by ρ_i at the end); a: accelerations.
        let mut f = Vec3::zero();
        let mut a = Vec3::zero();
        for &j in neighbours {
            let j = j as usize;
            let d = xi - inp.pos[j];
            let r2 = d.norm2();
            let r = r2.sqrt();
            let grad = k.kernels.grad(d, r);
            let (rhoj, pj) = (inp.density[j], inp.pressure[j]);
            if k.symmetric {
                a -= grad * (k.mass * (pi_rho2 + pj / (rhoj * rhoj)));
            } else {
                f -= grad * (k.mass * (pi + pj) / (R::c(2.0) * rhoj));
            }
            match k.visc {
                Visc::Laplacian { mu } => {
                    f += (inp.vel[j] - vi) * (mu * k.mass * k.kernels.visc_laplacian(r) / rhoj);
                }
                Visc::Monaghan { alpha, beta, eta2 } => {
                    let vr = (vi - inp.vel[j]).dot(d);
                    if vr < R::zero() {
                        let mu = k.kernels.h * vr / (r2 + eta2);
                        let rho_bar = R::c(0.5) * (rhoi + rhoj);
                        let pi_ij = (-alpha * k.speed_of_sound * mu + beta * mu * mu) / rho_bar;
                        a -= grad * (k.mass * pi_ij);
                    }
                }
            }
        }
        let mut acc = f / rhoi + a + gravity;
        if let Some(t) = &k.wall_table {
            let c = if k.symmetric { R::c(2.0) } else { R::one() };
            let d = -k.container.sdf(xi);
            acc += wall_accel(t, c, pi, rhoi, k.rest_density, d, k.container.normal(xi));
        }
        if let Some((c, fm, radius)) = central {
            let to = c - xi;
            let dist = to.norm();
            if dist > eps && dist <= radius {
                acc += to * (fm / dist);
            }
        }
        acc
    };
    accel.par_iter_mut().enumerate().for_each(|(i, a)| *a = accel_of(i, nb.of(i)));
}
