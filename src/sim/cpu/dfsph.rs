//! Stages `factor`, `divergence` and `pressure` of the incompressible solver, DFSPH
//! (Bender & Koschier 2015, 2017; docs/model.md, incompressible solver). Both solves
//! are Jacobi iterations over the neighbour lists the `density` stage recorded: a
//! particle's stiffness κ_i (p/ρ², m⁵/(kg s²)) comes from its own source term and
//! factor α_i alone, and the velocities change by
//! Δv_i = −dt [Σ_j (κ_i + κ_j) m∇W_ij + κ_i ρ0 Γ_i] (ρ0 Γ_i: the walls' share of the
//! gradient sum, docs/model.md, walls). The source is the compression ρ*_i − ρ0 ≥ 0 of the
//! predicted density (density solve) or dρ_i/dt ≥ 0 (divergence solve). Every pass is
//! per particle and every sum runs in the neighbour lists' order, and the errors are
//! summed chunk by chunk in a fixed order, so 1 or N threads give the same bits.

use super::Consts;
use super::density::{CHUNK, Neighbours};
use crate::sim::real::{Real, Vec3};
use rayon::prelude::*;

/// DFSPH's constants in precision R (from the scene's `sph.dfsph`).
#[derive(Clone, Debug)]
pub struct DfsphConsts<R> {
    /// Mean (ρ* − ρ0)/ρ0 at which the density solve stops.
    pub density_error: R,
    /// Mean dρ/dt · dt/ρ0 at which the divergence solve stops.
    pub divergence_error: R,
    pub max_iterations: u32,
    /// dt = cfl · spacing / max |v|, within [dt_min, dt_max].
    pub cfl: f64,
    pub dt_min: f64,
    pub dt_max: f64,
    pub spacing: f64,
    /// Particles with fewer neighbours have no divergence source: at the free surface
    /// the sum misses the fluid that is not there (as SPlisHSPlasH does).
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
    /// ρ0 Γ_i: the walls' share of Σ m∇W_ij (outward; zero when walls do not count).
    wall: Vec<Vec3<R>>,
    /// α_i = 1 / (|Σ_j m∇W_ij + ρ0 Γ_i|² + Σ_j |m∇W_ij|²).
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
    pub work: &'a mut Work<R>,
}

/// Stage `factor`: the gradients the solves reuse, the walls' share and α.
pub fn factor<R: Real>(io: FactorIo<R>) {
    let FactorIo { nb, pos, k, work } = io;
    let n = pos.len();
    let eps = k.dfsph.as_ref().map_or(R::zero(), |d| d.eps);
    work.grads.resize_with(nb.chunks.len(), Vec::new);
    work.wall.resize(n, Vec3::zero());
    work.alpha.resize(n, R::zero());
    work.source.resize(n, R::zero());
    work.kappa.resize(n, R::zero());
    work.grads
        .par_iter_mut()
        .zip(work.alpha.par_chunks_mut(CHUNK).zip(work.wall.par_chunks_mut(CHUNK)))
        .enumerate()
        .for_each(|(c, (grads, (alpha, wall)))| {
            let chunk = &nb.chunks[c];
            grads.resize(chunk.list.len(), Vec3::zero());
            for (l, (alpha, wall)) in alpha.iter_mut().zip(wall.iter_mut()).enumerate() {
                let i = c * CHUNK + l;
                let xi = pos[i];
                let (mut sum, mut sum2) = (Vec3::zero(), R::zero());
                let range = chunk.offsets[l] as usize..chunk.offsets[l + 1] as usize;
                for (g, &j) in grads[range.clone()].iter_mut().zip(&chunk.list[range]) {
                    let d = xi - pos[j as usize];
                    *g = k.kernels.grad(d, d.norm()) * k.mass;
                    sum += *g;
                    sum2 = sum2 + g.norm2();
                }
                *wall = if std::env::var("FD").is_ok() { wall_gradient(k, xi) } else { match &k.wall_table {
                    Some(t) => t.share(&k.container, xi).1 * k.rest_density,
                    None => Vec3::zero(),
                }};
                let w2 = if std::env::var("MIRROR").is_ok() { *wall * R::c(2.0) } else { *wall };
                let denom = (sum + w2).dot(sum + *wall) + sum2;
                *alpha = if denom > eps { R::one() / denom } else { R::zero() };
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
    /// In: the warm start; out: the stiffness the solve applied in all (for the
    /// divergence solve times dt, which does not depend on dt).
    pub kappa: &'a mut [R],
    pub work: &'a mut Work<R>,
    pub dt: R,
    pub kind: Kind,
}

/// Stages `divergence` and `pressure`: warm start, then Jacobi iterations until the
/// mean source is within the tolerance (at least one iteration for the divergence, two
/// for the density, as Bender & Koschier) or the cap is reached. As in SPlisHSPlasH,
/// the warm start is the last step's iterations (half of them for the divergence),
/// applied only where the source is positive now, and what is kept for the next step
/// is this step's iterations alone, with dt taken out (dt κ for the divergence, whose
/// κ scales as 1/dt; dt² κ for the density): warm-starting with everything ever
/// applied would keep pushing particles that no longer need it.
pub fn solve<R: Real>(io: SolveIo<R>) -> Solve {
    let SolveIo { nb, k, density, vel, kappa, work, dt, kind } = io;
    let d = k.dfsph.as_ref().expect("a DFSPH scene's constants");
    let rho0 = k.rest_density;
    let (scale, tolerance, least, warm) = match kind {
        Kind::Divergence => (R::one() / dt, d.divergence_error * rho0 / dt, 1, R::c(0.5) / dt),
        Kind::Density => (R::one() / (dt * dt), d.density_error * rho0, 2, R::one() / (dt * dt)),
    };
    let tolerance = tolerance.f64();
    sources(nb, k, density, vel, work, dt, kind);
    work.applied.resize(kappa.len(), R::zero());
    work.applied.par_iter_mut().zip(kappa.par_iter_mut()).for_each(|(a, k)| {
        *a = *k * warm;
        *k = R::zero();
    });
    kick(nb, work, WhichKappa::Applied, vel, dt, true);
    work.applied.par_iter_mut().zip(work.source.par_iter()).for_each(|(a, &e)| {
        if e <= R::zero() {
            *a = R::zero();
        }
    });
    let mut iterations = 0;
    let error = loop {
        let error = sources(nb, k, density, vel, work, dt, kind);
        if (iterations >= least && error <= tolerance) || iterations >= d.max_iterations {
            break error;
        }
        let Work { alpha, source, kappa: step, applied, .. } = &mut *work;
        let this = step.par_iter_mut().zip(kappa.par_iter_mut()).zip(applied.par_iter_mut());
        this.zip(source.par_iter().zip(alpha.par_iter())).for_each(|(((s, total), all), (&e, &a))| {
            *s = e * a * scale * R::c(std::env::var("OMEGA").map_or(1.0, |v| v.parse().unwrap()));
            *total = *total + *s;
            *all = *all + *s;
        });
        kick(nb, work, WhichKappa::Step, vel, dt, false);
        iterations += 1;
    };
    let keep = match kind {
        Kind::Divergence => dt,
        Kind::Density => dt * dt,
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
    let Work { grads, wall, source, .. } = work;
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
                let mut rate = vi.dot(wall[i]);
                for (g, &j) in grads[c][range.clone()].iter().zip(&chunk.list[range.clone()]) {
                    rate = rate + (vi - vel[j as usize]).dot(*g);
                }
                *s = match kind {
                    Kind::Divergence if std::env::var("DIVRHO").map_or(range.len() < d.min_neighbours, |f| density[i] < k.rest_density * R::c(f.parse().unwrap())) => R::zero(),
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

/// Δv_i = −dt [Σ_j (κ_i + κ_j) m∇W_ij + κ_i ρ0 Γ_i]; `positive`: only for the
/// particles whose source is positive (the warm start).
fn kick<R: Real>(nb: &Neighbours, work: &Work<R>, which: WhichKappa, vel: &mut [Vec3<R>], dt: R, positive: bool) {
    let kappa = match which {
        WhichKappa::Step => &work.kappa,
        WhichKappa::Applied => &work.applied,
    };
    let (grads, wall, source) = (&work.grads, &work.wall, &work.source);
    vel.par_chunks_mut(CHUNK).enumerate().for_each(|(c, out)| {
        let chunk = &nb.chunks[c];
        for (l, v) in out.iter_mut().enumerate() {
            let i = c * CHUNK + l;
            if positive && source[i] <= R::zero() {
                continue;
            }
            let range = chunk.offsets[l] as usize..chunk.offsets[l + 1] as usize;
            let ki = kappa[i];
            let mirror = if std::env::var("MIRROR").is_ok() { R::c(2.0) } else { R::one() };
            let mut push = wall[i] * (ki * mirror);
            for (g, &j) in grads[c][range.clone()].iter().zip(&chunk.list[range]) {
                push += *g * (ki + kappa[j as usize]);
            }
            *v -= push * dt;
        }
    });
}

/// ρ0 ∇Φ at `x`: the gradient of the walls' share of the density, by central
/// differences of the share the `density` stage adds, so that the solves predict the
/// density it will compute (the tabulated Γ n is the nearest plane's alone, and the share
/// switches between the plane and the sharp box: docs/model.md, walls).
pub fn wall_gradient<R: Real>(k: &Consts<R>, x: Vec3<R>) -> Vec3<R> {
    let Some(t) = &k.wall_table else { return Vec3::zero() };
    let h = k.kernels.support * R::c(1e-3);
    let at = |d: Vec3<R>| t.share(&k.container, x + d).0;
    let axis = |a: Vec3<R>| (at(a * h) - at(a * -h)) / (h + h);
    let (ex, ey) = (Vec3::new(R::one(), R::zero(), R::zero()), Vec3::new(R::zero(), R::one(), R::zero()));
    let gz = if k.kernels.dim == 3 { axis(Vec3::new(R::zero(), R::zero(), R::one())) } else { R::zero() };
    Vec3::new(axis(ex), axis(ey), gz) * k.rest_density
}
