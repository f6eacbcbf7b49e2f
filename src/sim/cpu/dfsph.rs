//! Stages `factor`, `divergence` and `pressure` of the incompressible solver, DFSPH
//! (Bender & Koschier 2015, 2017; docs/model.md, incompressible solver). Both solves
//! are relaxed Jacobi iterations over the neighbour lists the `density` stage recorded
//! and the walls' mirror images ([`ghosts`](super::ghosts)): a particle's stiffness κ_i
//! (p/ρ², m⁵/(kg s²)) comes from its own source term and factor α_i alone, and the
//! velocities change by Δv_i = −dt Σ_j (κ_i + κ_j) m∇W_ij over its neighbours and its
//! neighbours' images (an image has its original's stiffness). The source is the
//! compression ρ*_i − ρ0 ≥ 0 of the predicted density (density solve) or dρ_i/dt ≥ 0
//! (divergence solve). Every pass is per particle, every sum over a list runs in the
//! list's order (the factor's in fixed lanes of [`LANES`] neighbours, so that it
//! vectorises: the solves' lists of stored gradients ran slower so, see
//! docs/benchmarks.md) and the errors are summed chunk by chunk in a fixed order, so 1 or
//! N threads give the same bits.

use super::Consts;
use super::density::{CHUNK, Neighbours};
use super::ghosts::{self, Ghosts};
use super::simd::{Isa, LANES, Lanes, total, total3};
use crate::scene::KernelSet;
use crate::sim::kernels::{BsplineGrad, GradFactor, SpikyGrad};
use crate::sim::real::{Real, Vec3};
use rayon::prelude::*;

/// `f(t)` for the lanes of one group, in one array per axis.
#[inline(always)]
fn by_axis<R: Real>(f: impl Fn(usize) -> Vec3<R>) -> [Lanes<R>; 3] {
    let v: [Vec3<R>; LANES] = std::array::from_fn(f);
    [std::array::from_fn(|t| v[t].x), std::array::from_fn(|t| v[t].y), std::array::from_fn(|t| v[t].z)]
}

/// DFSPH's constants in precision R (from the scene's `sph.dfsph`).
#[derive(Clone, Debug)]
pub struct DfsphConsts<R> {
    /// Mean (ρ* − ρ0)/ρ0 at which the density solve stops.
    pub density_error: R,
    /// Mean dρ/dt · dt/ρ0 at which the divergence solve stops.
    pub divergence_error: R,
    pub max_iterations: u32,
    /// ω of κ += ω α s.
    pub relaxation: R,
    /// dt = cfl · spacing / max |v|, within [dt_min, dt_max].
    pub cfl: f64,
    pub dt_min: f64,
    pub dt_max: f64,
    pub spacing: f64,
    /// Particles with fewer neighbours (images included) have no divergence source: at
    /// the free surface the sum misses the fluid that is not there (as SPlisHSPlasH).
    pub min_neighbours: usize,
    /// Denominators of α below this give α = 0 (a particle with no neighbours).
    pub eps: R,
}

/// Which solve: what its source is and when it stops.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kind {
    Divergence,
    Density,
}

/// How one solve went.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Solve {
    /// Velocity updates made (the warm start not counted).
    pub iterations: u32,
    /// The mean relative error it stopped at: (ρ* − ρ0)/ρ0, or dρ/dt · dt/ρ0.
    pub error: f64,
    /// It reached the iteration cap above its tolerance.
    pub capped: bool,
}

/// The buffers the solves keep from step to step.
#[derive(Clone, Debug, Default)]
pub struct Work<R> {
    /// m∇W_ij for every neighbour in the lists' layout: chunk c, entry t of its list.
    grads: Vec<Vec<Vec3<R>>>,
    /// The walls' images near each particle, per chunk.
    ghosts: Vec<Ghosts<R>>,
    /// α_i = 1 / (|Σ_j m∇W_ij|² + Σ_j |m∇W_ij|²), images included.
    pub alpha: Vec<R>,
    /// This iteration's source term, then its stiffness κ_i.
    source: Vec<R>,
    kappa: Vec<R>,
    /// The stiffness the last solve applied in all (warm start and iterations): the
    /// pressure is κ ρ².
    pub applied: Vec<R>,
}

/// What the `factor` stage reads and writes.
pub struct FactorIo<'a, R> {
    pub nb: &'a Neighbours,
    pub pos: &'a [Vec3<R>],
    pub k: &'a Consts<R>,
    /// In: the fluid's kernel sum; out: with the images' share.
    pub density: &'a mut [R],
    pub work: &'a mut Work<R>,
    pub isa: Isa,
}

/// Stage `factor`: the gradients the solves reuse, the images of the walls (their share
/// of the density) and α.
pub fn factor<R: Real>(io: FactorIo<R>) {
    let FactorIo { nb, pos, k, density, work, isa } = io;
    let n = pos.len();
    let eps = k.dfsph.as_ref().map_or(R::zero(), |d| d.eps);
    work.grads.resize_with(nb.chunks.len(), Vec::new);
    work.ghosts.resize_with(nb.chunks.len(), Ghosts::default);
    work.alpha.resize(n, R::zero());
    work.source.resize(n, R::zero());
    work.kappa.resize(n, R::zero());
    work.grads
        .par_iter_mut()
        .zip(work.ghosts.par_iter_mut())
        .zip(work.alpha.par_chunks_mut(CHUNK).zip(density.par_chunks_mut(CHUNK)))
        .enumerate()
        .for_each(|(c, ((grads, images), (alpha, density)))| {
            let chunk = &nb.chunks[c];
            grads.resize(chunk.list.len(), Vec3::zero());
            images.clear();
            let kern = k.kernels;
            let io = ChunkIo { k, pos, first: c * CHUNK, chunk, grads, images, alpha, density, eps };
            match kern.set {
                KernelSet::Muller => isa.run(
                    #[inline(always)]
                    || factor_chunk(io, SpikyGrad(kern)),
                ),
                KernelSet::Bspline => isa.run(
                    #[inline(always)]
                    || factor_chunk(io, BsplineGrad(kern)),
                ),
            }
        });
}

/// One chunk's share of the `factor` stage: its particles from sorted index `first`.
struct ChunkIo<'a, R> {
    k: &'a Consts<R>,
    pos: &'a [Vec3<R>],
    first: usize,
    chunk: &'a super::density::Chunk,
    grads: &'a mut [Vec3<R>],
    images: &'a mut Ghosts<R>,
    alpha: &'a mut [R],
    density: &'a mut [R],
    eps: R,
}

/// The gradients, images and α of one chunk, with `grad_factor` the kernel set's g(r).
#[inline(always)]
fn factor_chunk<R: Real>(io: ChunkIo<R>, grad_factor: impl GradFactor<R>) {
    let ChunkIo { k, pos, first, chunk, grads, images, alpha, density, eps } = io;
    for (l, (alpha, rho)) in alpha.iter_mut().zip(density.iter_mut()).enumerate() {
        let i = first + l;
        let range = chunk.offsets[l] as usize..chunk.offsets[l + 1] as usize;
        let list = &chunk.list[range.clone()];
        let (mut sum, mut sum2) = gradients(k, pos, i, list, &mut grads[range], grad_factor);
        if k.ghost_walls {
            let share = images.gather(k, pos, i, list);
            *rho = *rho + share.density;
            sum += share.sum;
            sum2 = sum2 + share.sum2;
        }
        images.close();
        let denom = sum.norm2() + sum2;
        *alpha = if denom > eps { R::one() / denom } else { R::zero() };
    }
}

/// m∇W_ij of sorted particle `i` and each of its neighbours `list` into `out`, with
/// `grad_factor` the kernel set's g(r); returns Σ m∇W_ij and Σ |m∇W_ij|².
#[inline(always)]
fn gradients<R: Real>(
    k: &Consts<R>,
    pos: &[Vec3<R>],
    i: usize,
    list: &[u32],
    out: &mut [Vec3<R>],
    grad_factor: impl GradFactor<R>,
) -> (Vec3<R>, R) {
    let xi = pos[i];
    // Lanes past the last neighbour: twice the support away, where ∇W = 0.
    let far = xi + Vec3::new(R::c(2.0) * k.kernels.support, R::zero(), R::zero());
    let mut sum = [[R::zero(); LANES]; 3];
    let mut sum2 = [R::zero(); LANES];
    for (js, out) in list.chunks(LANES).zip(out.chunks_mut(LANES)) {
        let x = by_axis(|t| js.get(t).map_or(far, |&j| pos[j as usize]));
        let mut g = [[R::zero(); LANES]; 3];
        for t in 0..LANES {
            let d = Vec3::new(xi.x - x[0][t], xi.y - x[1][t], xi.z - x[2][t]);
            let gt = d * grad_factor.at(d.norm()) * k.mass;
            (g[0][t], g[1][t], g[2][t]) = (gt.x, gt.y, gt.z);
            for a in 0..3 {
                sum[a][t] = sum[a][t] + g[a][t];
            }
            sum2[t] = sum2[t] + gt.norm2();
        }
        for (t, o) in out.iter_mut().enumerate() {
            *o = Vec3::new(g[0][t], g[1][t], g[2][t]);
        }
    }
    (total3(&sum), total(&sum2))
}

/// Stage `forces`' share of the walls when they are images: the Laplacian viscosity
/// with each image, μ m (v_j' − v_i) ∇²W / (ρ_i ρ_j), so that a particle at a wall
/// feels the same friction from its images as inside (the fluid's own terms are the
/// `forces` stage's). Without it the rows at a wall lag the inside wherever the
/// velocity varies along the wall's normal.
pub fn wall_viscosity<R: Real>(k: &Consts<R>, vel: &[Vec3<R>], density: &[R], work: &Work<R>, accel: &mut [Vec3<R>]) {
    let super::Visc::Laplacian { mu } = k.visc else { return };
    if mu == R::zero() {
        return;
    }
    accel.par_chunks_mut(CHUNK).enumerate().for_each(|(c, out)| {
        for (l, a) in out.iter_mut().enumerate() {
            let i = c * CHUNK + l;
            let mut f = Vec3::zero();
            for g in work.ghosts[c].of(l) {
                let j = g.j as usize;
                let vj = ghosts::reflect_velocity(vel[j], g.mask);
                f += (vj - vel[i]) * (mu * k.mass * k.kernels.visc_laplacian(g.r) / density[j]);
            }
            *a += f / density[i];
        }
    });
}

/// What a solve reads and writes: the velocities it corrects, and the stiffness it
/// starts from (the previous step's, re-ordered with the particles) and leaves.
pub struct SolveIo<'a, R> {
    pub nb: &'a Neighbours,
    pub k: &'a Consts<R>,
    pub density: &'a [R],
    pub vel: &'a mut [Vec3<R>],
    /// In: the warm start; out: the stiffness the solve applied in all, with dt taken
    /// out (dt κ for the divergence, whose κ scales as 1/dt; dt² κ for the density).
    pub kappa: &'a mut [R],
    pub work: &'a mut Work<R>,
    pub dt: R,
    pub kind: Kind,
}

/// Stages `divergence` and `pressure`: warm start, then relaxed Jacobi iterations until
/// the mean source is within the tolerance (at least one iteration for the divergence,
/// two for the density, as Bender & Koschier) or the cap is reached. As in
/// SPlisHSPlasH, the warm start is half of what the last step applied, only where the
/// source is positive now; what is kept for the next step is the warm start plus this
/// step's iterations, so an unchanged load is carried half by the warm start and half
/// by the iterations.
pub fn solve<R: Real>(io: SolveIo<R>) -> Solve {
    let SolveIo { nb, k, density, vel, kappa, work, dt, kind } = io;
    let d = k.dfsph.as_ref().expect("a DFSPH scene's constants");
    let rho0 = k.rest_density;
    let (scale, tolerance, least, keep) = match kind {
        Kind::Divergence => (R::one() / dt, d.divergence_error * rho0 / dt, 1, dt),
        Kind::Density => (R::one() / (dt * dt), d.density_error * rho0, 2, dt * dt),
    };
    let tolerance = tolerance.f64();
    let step = d.relaxation * scale;
    sources(nb, k, density, vel, work, dt, kind);
    work.applied.resize(kappa.len(), R::zero());
    let half = R::c(0.5) / keep;
    work.applied.par_iter_mut().zip(kappa.par_iter_mut()).zip(work.source.par_iter()).for_each(|((a, k), &e)| {
        *a = if e > R::zero() { *k * half } else { R::zero() };
        *k = *a;
    });
    kick(nb, work, WhichKappa::Applied, vel, dt);
    let mut iterations = 0;
    let error = loop {
        let error = sources(nb, k, density, vel, work, dt, kind);
        if (iterations >= least && error <= tolerance) || iterations >= d.max_iterations {
            break error;
        }
        let Work { alpha, source, kappa: now, applied, .. } = &mut *work;
        let this = now.par_iter_mut().zip(kappa.par_iter_mut()).zip(applied.par_iter_mut());
        this.zip(source.par_iter().zip(alpha.par_iter())).for_each(|(((s, total), all), (&e, &a))| {
            *s = e * a * step;
            *total = *total + *s;
            *all = *all + *s;
        });
        kick(nb, work, WhichKappa::Step, vel, dt);
        iterations += 1;
    };
    kappa.par_iter_mut().for_each(|k| *k = *k * keep);
    let relative = match kind {
        Kind::Divergence => error * dt.f64() / rho0.f64(),
        Kind::Density => error / rho0.f64(),
    };
    Solve { iterations, error: relative, capped: iterations >= d.max_iterations && error > tolerance }
}

/// Each particle's source term into `work.source`; returns their mean.
fn sources<R: Real>(
    nb: &Neighbours,
    k: &Consts<R>,
    density: &[R],
    vel: &[Vec3<R>],
    work: &mut Work<R>,
    dt: R,
    kind: Kind,
) -> f64 {
    let n = vel.len();
    let d = k.dfsph.as_ref().expect("a DFSPH scene's constants");
    let Work { grads, ghosts, source, .. } = work;
    let partial: Vec<f64> = source
        .par_chunks_mut(CHUNK)
        .enumerate()
        .map(|(c, out)| {
            let chunk = &nb.chunks[c];
            let mut sum = 0.0;
            for (l, s) in out.iter_mut().enumerate() {
                let i = c * CHUNK + l;
                let range = chunk.offsets[l] as usize..chunk.offsets[l + 1] as usize;
                let vi = vel[i];
                let mut rate = R::zero();
                for (g, &j) in grads[c][range.clone()].iter().zip(&chunk.list[range.clone()]) {
                    rate = rate + (vi - vel[j as usize]).dot(*g);
                }
                let images = ghosts[c].of(l);
                for g in images {
                    rate = rate + (vi - ghosts::reflect_velocity(vel[g.j as usize], g.mask)).dot(g.grad);
                }
                *s = match kind {
                    Kind::Divergence if range.len() + images.len() < d.min_neighbours => R::zero(),
                    Kind::Divergence => rate.max(R::zero()),
                    Kind::Density => (density[i] + dt * rate - k.rest_density).max(R::zero()),
                };
                sum += s.f64();
            }
            sum
        })
        .collect();
    partial.iter().sum::<f64>() / n.max(1) as f64
}

/// Which stiffness a kick applies.
#[derive(Clone, Copy)]
enum WhichKappa {
    /// This iteration's.
    Step,
    /// The warm start (held in `applied` until the kick).
    Applied,
}

/// Δv_i = −dt Σ_j (κ_i + κ_j) m∇W_ij over the neighbours and the images.
fn kick<R: Real>(nb: &Neighbours, work: &Work<R>, which: WhichKappa, vel: &mut [Vec3<R>], dt: R) {
    let kappa = match which {
        WhichKappa::Step => &work.kappa,
        WhichKappa::Applied => &work.applied,
    };
    let (grads, ghosts) = (&work.grads, &work.ghosts);
    vel.par_chunks_mut(CHUNK).enumerate().for_each(|(c, out)| {
        let chunk = &nb.chunks[c];
        for (l, v) in out.iter_mut().enumerate() {
            let i = c * CHUNK + l;
            let range = chunk.offsets[l] as usize..chunk.offsets[l + 1] as usize;
            let ki = kappa[i];
            let mut push = Vec3::zero();
            for (g, &j) in grads[c][range.clone()].iter().zip(&chunk.list[range]) {
                push += *g * (ki + kappa[j as usize]);
            }
            for g in ghosts[c].of(l) {
                push += g.grad * (ki + kappa[g.j as usize]);
            }
            *v -= push * dt;
        }
    });
}
