//! Stage `forces`: the acceleration of each particle (docs/model.md): the symmetric or
//! Müller pressure force, the wall pressure force when walls count, Laplacian or
//! Monaghan viscosity, gravity, and the central force. It walks the neighbour lists the
//! `density` stage recorded (same cell order).

use super::simd::{Isa, LANES, total3};
use super::{Consts, Visc};
use crate::scene::KernelSet;
use crate::sim::cpu::density::{CHUNK, Neighbours};
use crate::sim::kernels::{BsplineGrad, GradFactor, Kernels, SpikyGrad};
use crate::sim::real::{Real, Vec3};
use crate::sim::timeline::Environment;
use crate::sim::wall::wall_accel;
use rayon::prelude::*;
use std::any::TypeId;

/// Inputs of the forces stage, all in sorted order.
pub struct Inputs<'a, R> {
    pub pos: &'a [Vec3<R>],
    pub vel: &'a [Vec3<R>],
    pub density: &'a [R],
    pub pressure: &'a [R],
}

/// What a particle contributes to its neighbours' sums, packed so that one read (one
/// cache line) brings it all.
#[derive(Clone, Copy, Debug, Default)]
#[repr(C)]
pub struct Packed<R> {
    pos: Vec3<R>,
    /// p/ρ² for the symmetric pressure force, p for Müller's.
    pterm: R,
    vel: Vec3<R>,
    rho: R,
}

/// The packed inputs, kept between steps.
#[derive(Clone, Debug, Default)]
pub struct Packing<R> {
    packed: Vec<Packed<R>>,
}

/// What the stage reads (the density stage's neighbour lists, the particles, the
/// constants and the timeline's values) and writes (the accelerations), with the
/// packing kept from the previous step.
pub struct Io<'a, R> {
    pub nb: &'a Neighbours,
    pub inputs: &'a Inputs<'a, R>,
    pub k: &'a Consts<R>,
    pub env: &'a Environment,
    pub accel: &'a mut [Vec3<R>],
    pub packing: &'a mut Packing<R>,
    pub isa: Isa,
}

pub fn compute<R: Real>(nb: &Neighbours, inputs: &Inputs<R>, k: &Consts<R>, env: &Environment, accel: &mut [Vec3<R>]) {
    compute_into(Io { nb, inputs, k, env, accel, packing: &mut Packing::default(), isa: Isa::detect() });
}

/// [`compute`] with the packing kept from the previous step.
pub fn compute_into<R: Real>(io: Io<R>) {
    let Io { nb, inputs: inp, k, env, accel, packing: b, isa } = io;
    b.packed.resize(inp.pos.len(), Packed::default());
    b.packed.par_iter_mut().enumerate().for_each(|(j, q)| {
        let (rho, p) = (inp.density[j], inp.pressure[j]);
        let pterm = if k.symmetric { p / (rho * rho) } else { p };
        *q = Packed { pos: inp.pos[j], pterm, vel: inp.vel[j], rho };
    });
    let packed = &b.packed[..];
    let gravity = Vec3::<R>::from_f64(env.gravity);
    let central = env.central.map(|c| (Vec3::<R>::from_f64(c.centre), R::c(c.accel), R::c(c.radius)));
    let cx = Shared { packed, pressure: inp.pressure, k, gravity, central, isa };
    // Every kernel set and viscosity runs in lanes, the set's gradient factor and the
    // viscosity chosen here, outside the loops.
    accel.par_chunks_mut(CHUNK).enumerate().for_each(|(c, out)| {
        let (kern, at) = (k.kernels, (&cx, nb, c));
        let (spiky, bspline) = (SpikyGrad(kern), BsplineGrad(kern));
        let lap = |mu| Laplacian { mu, mass: k.mass, kern };
        let mon = |alpha, beta, eta2| Monaghan { alpha, beta, eta2, mass: k.mass, h: kern.h, cs: k.speed_of_sound };
        match (kern.set, k.visc) {
            (KernelSet::Muller, Visc::Laplacian { mu }) => chunk_accel(at, out, spiky, lap(mu)),
            (KernelSet::Bspline, Visc::Laplacian { mu }) => chunk_accel(at, out, bspline, lap(mu)),
            (KernelSet::Muller, Visc::Monaghan { alpha, beta, eta2 }) => {
                chunk_accel(at, out, spiky, mon(alpha, beta, eta2))
            }
            (KernelSet::Bspline, Visc::Monaghan { alpha, beta, eta2 }) => {
                chunk_accel(at, out, bspline, mon(alpha, beta, eta2))
            }
        }
    });
}

/// The viscosity's share of one pair's (f, a), chosen outside the neighbour loops.
trait PairViscosity<R>: Copy {
    fn add(&self, p: Pair<R>);
}

/// Laplacian viscosity: f += m μ (v_j − v_i) ∇²W / ρ_j.
#[derive(Clone, Copy)]
struct Laplacian<R: Real> {
    mu: R,
    mass: R,
    kern: Kernels<R>,
}

impl<R: Real> PairViscosity<R> for Laplacian<R> {
    #[inline(always)]
    fn add(&self, p: Pair<R>) {
        *p.f += (p.vj - p.vi) * (self.mu * self.mass * self.kern.visc_laplacian(p.r) / p.rhoj);
    }
}

/// Monaghan's artificial viscosity, on approaching pairs only (a select, so that the
/// lanes vectorise).
#[derive(Clone, Copy)]
struct Monaghan<R> {
    alpha: R,
    beta: R,
    eta2: R,
    mass: R,
    h: R,
    cs: R,
}

impl<R: Real> PairViscosity<R> for Monaghan<R> {
    #[inline(always)]
    fn add(&self, p: Pair<R>) {
        let vr = (p.vi - p.vj).dot(p.d);
        let mu = self.h * vr / (p.r2 + self.eta2);
        let rho_bar = R::c(0.5) * (p.rhoi + p.rhoj);
        let pi_ij = (-self.alpha * self.cs * mu + self.beta * mu * mu) / rho_bar;
        let pi_ij = if vr < R::zero() { pi_ij } else { R::zero() };
        *p.a -= p.grad * (self.mass * pi_ij);
    }
}

/// One neighbour pair as the viscosity sees it: offset d = x_i − x_j, r², r, ∇W_ij,
/// the velocities and densities, and the lane's (f, a) it adds to.
struct Pair<'a, R> {
    d: Vec3<R>,
    r2: R,
    r: R,
    grad: Vec3<R>,
    vi: Vec3<R>,
    vj: Vec3<R>,
    rhoi: R,
    rhoj: R,
    f: &'a mut Vec3<R>,
    a: &'a mut Vec3<R>,
}

/// The accelerations of chunk `c`, with `grad_factor` the kernel set's g(r) and `visc` the
/// viscosity.
#[inline(always)]
fn chunk_accel<R: Real>(
    (cx, nb, c): (&Shared<R>, &Neighbours, usize),
    out: &mut [Vec3<R>],
    grad_factor: impl GradFactor<R>,
    visc: impl PairViscosity<R>,
) {
    cx.isa.run(
        #[inline(always)]
        || {
            for (l, a) in out.iter_mut().enumerate() {
                let i = c * CHUNK + l;
                *a = accel_of(
                    cx,
                    i,
                    #[inline(always)]
                    |pi, pi_rho2| sums_in_lanes(cx, i, nb.of(i), pi, pi_rho2, grad_factor, visc),
                );
            }
        },
    )
}

/// What every particle's acceleration reads.
struct Shared<'a, R> {
    packed: &'a [Packed<R>],
    pressure: &'a [R],
    k: &'a Consts<R>,
    gravity: Vec3<R>,
    /// Centre, acceleration and radius of the central force, when it acts.
    central: Option<(Vec3<R>, R, R)>,
    isa: Isa,
}

/// Σ over the neighbours of (f, a): forces per volume (divided by ρ_i later) and
/// accelerations, LANES neighbours at a time, each lane's terms added in a fixed order;
/// `visc` adds the viscosity's share to the lane's (f, a).
#[inline(always)]
fn sums_in_lanes<R: Real>(
    cx: &Shared<R>,
    i: usize,
    neighbours: &[u32],
    pi: R,
    pi_rho2: R,
    grad_factor: impl GradFactor<R>,
    visc: impl PairViscosity<R>,
) -> (Vec3<R>, Vec3<R>) {
    let k = cx.k;
    let me = cx.packed[i];
    let (two, zero) = (R::c(2.0), R::zero());
    // Lanes past the last neighbour: twice the support away at the same velocity, so
    // every term is zero.
    let far = Packed {
        pos: me.pos + Vec3::new(two * k.kernels.support, zero, zero),
        pterm: zero,
        vel: me.vel,
        rho: R::one(),
    };
    let mut f = [[zero; LANES]; 3];
    let mut a = [[zero; LANES]; 3];
    for group in neighbours.chunks(LANES) {
        let q = gather(std::array::from_fn(|t| group.get(t).map_or(&far, |&j| &cx.packed[j as usize])), cx.isa);
        for t in 0..LANES {
            let d = me.pos - Vec3::new(q[0][t], q[1][t], q[2][t]);
            let r2 = d.norm2();
            let r = r2.sqrt();
            let grad = d * grad_factor.at(r);
            let rhoj = q[7][t];
            let vj = Vec3::new(q[4][t], q[5][t], q[6][t]);
            let (mut ft, mut at) = (Vec3::new(f[0][t], f[1][t], f[2][t]), Vec3::new(a[0][t], a[1][t], a[2][t]));
            if k.symmetric {
                at -= grad * (k.mass * (pi_rho2 + q[3][t]));
            } else {
                ft -= grad * (k.mass * (pi + q[3][t]) / (two * rhoj));
            }
            visc.add(Pair { d, r2, r, grad, vi: me.vel, vj, rhoi: me.rho, rhoj, f: &mut ft, a: &mut at });
            (f[0][t], f[1][t], f[2][t]) = (ft.x, ft.y, ft.z);
            (a[0][t], a[1][t], a[2][t]) = (at.x, at.y, at.z);
        }
    }
    (total3(&f), total3(&a))
}

/// The records transposed into one array per quantity, so that the lane loop reads
/// vectors.
#[inline(always)]
fn gather<R: Real>(rows: [&Packed<R>; LANES], isa: Isa) -> [[R; LANES]; 8] {
    if TypeId::of::<R>() == TypeId::of::<f32>() {
        // SAFETY: R is f32, so each `Packed<R>` (repr(C), 8 fields of R) is 8 f32; the
        // array of references keeps its size.
        let rows: [&[f32; 8]; LANES] = unsafe { std::mem::transmute(rows) };
        if let Some(q) = isa.transpose8(rows) {
            // SAFETY: R is f32, so both types are 64 f32.
            return unsafe { std::mem::transmute_copy(&q) };
        }
    }
    let mut q = [[R::zero(); LANES]; 8];
    for (t, p) in rows.iter().enumerate() {
        for (q, v) in q.iter_mut().zip([p.pos.x, p.pos.y, p.pos.z, p.pterm, p.vel.x, p.vel.y, p.vel.z, p.rho]) {
            q[t] = v;
        }
    }
    q
}

/// The acceleration of sorted particle `i`, with `sums(p_i, p_i/ρ_i²)` the neighbours'
/// (f, a). (Functions, not closures, so that they are always inlined into the
/// instruction set's build.)
#[inline(always)]
fn accel_of<R: Real>(cx: &Shared<R>, i: usize, sums: impl FnOnce(R, R) -> (Vec3<R>, Vec3<R>)) -> Vec3<R> {
    let k = cx.k;
    let Packed { pos: xi, rho: rhoi, .. } = cx.packed[i];
    let pi = cx.pressure[i];
    let pi_rho2 = pi / (rhoi * rhoi);
    let (f, a) = sums(pi, pi_rho2);
    let mut acc = f / rhoi + a + cx.gravity;
    if let Some(t) = &k.wall_table {
        let c = if k.symmetric { R::c(2.0) } else { R::one() };
        acc += wall_accel(c, pi, rhoi, k.rest_density, t.share(&k.container, xi).1);
    }
    if let Some((c, fm, radius)) = cx.central {
        let eps = k.kernels.h * R::c(1e-3);
        let to = c - xi;
        let dist = to.norm();
        if dist > eps && dist <= radius {
            acc += to * (fm / dist);
        }
    }
    acc
}
