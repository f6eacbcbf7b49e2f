//! Stage `density`: ρ_i = Σ_j m W(r_ij) over the neighbour cells (the particle itself
//! included), plus the walls' share ρ0 Φ(d) when they count, then the pressure from the
//! equation of state (docs/model.md). While it scans the cells it also records each
//! particle's neighbours (within the support, itself excluded, in cell order) for the
//! `forces` stage, which then needs no second scan of the cells.

use super::{Consts, Eos};
use crate::sim::cpu::grid::Grid;
use crate::sim::kernels::KernelSet;
use crate::sim::real::{Real, Vec3};
use rayon::prelude::*;

/// Particles per unit of parallel work; each unit keeps its own neighbour lists.
pub const CHUNK: usize = 256;

/// The neighbour lists of one chunk of sorted particles.
#[derive(Clone, Debug, Default)]
pub struct Chunk {
    /// `list[offsets[l]..offsets[l + 1]]` are the neighbours of particle c · CHUNK + l.
    pub offsets: Vec<u32>,
    pub list: Vec<u32>,
}

/// Every particle's neighbours, chunk by chunk (chunk c starts at particle c · CHUNK).
#[derive(Clone, Debug, Default)]
pub struct Neighbours {
    pub chunks: Vec<Chunk>,
}

impl Neighbours {
    /// The neighbours of sorted particle `i`.
    pub fn of(&self, i: usize) -> &[u32] {
        let c = &self.chunks[i / CHUNK];
        let l = i % CHUNK;
        &c.list[c.offsets[l] as usize..c.offsets[l + 1] as usize]
    }
}

/// Partial sums per particle: one running sum would make every candidate wait for the
/// previous addition; four keep the adder busy, in a fixed order.
const LANES: usize = 4;
/// Candidates whose distances are computed in one go.
const BLOCK: usize = 64;

pub fn compute<R: Real>(
    grid: &Grid,
    pos: &[Vec3<R>],
    k: &Consts<R>,
    density: &mut [R],
    pressure: &mut [R],
) -> Neighbours {
    let kern = k.kernels;
    match kern.set {
        KernelSet::Muller => scan(grid, pos, k, density, pressure, |r2| kern.poly6(r2)),
        KernelSet::Bspline => scan(grid, pos, k, density, pressure, |r2| kern.bspline(r2.sqrt())),
    }
}

/// The density sum and neighbour lists with the kernel `w(r²)` fixed at compile time.
fn scan<R: Real>(
    grid: &Grid,
    pos: &[Vec3<R>],
    k: &Consts<R>,
    density: &mut [R],
    pressure: &mut [R],
    w: impl Fn(R) -> R + Sync,
) -> Neighbours {
    // Coordinates by axis, so that consecutive candidates load as one vector.
    let axis = |a: fn(&Vec3<R>) -> R| pos.par_iter().map(a).collect::<Vec<R>>();
    let (xs, ys, zs) = (axis(|p| p.x), axis(|p| p.y), axis(|p| p.z));
    let support2 = k.support2;
    let chunks = density
        .par_chunks_mut(CHUNK)
        .zip(pressure.par_chunks_mut(CHUNK))
        .enumerate()
        .map(|(c, (rho_c, p_c))| {
            let mut chunk = Chunk { offsets: Vec::with_capacity(rho_c.len() + 1), list: Vec::new() };
            chunk.offsets.push(0);
            for (l, (rho, p)) in rho_c.iter_mut().zip(p_c.iter_mut()).enumerate() {
                let i = c * CHUNK + l;
                let xi = pos[i];
                let mut sum = [R::zero(); LANES];
                let mut len = chunk.list.len();
                let mut r2 = [R::zero(); BLOCK];
                grid.for_each_neighbour_run(xi, |run| {
                    // Room for the whole run, then a branch-free append: neighbours are a
                    // small, unpredictable fraction of the candidates.
                    chunk.list.resize(len + run.len(), 0);
                    for start in run.clone().step_by(BLOCK) {
                        let n = BLOCK.min(run.end - start);
                        let r2 = &mut r2[..n];
                        // Distances, then kernel sums, then the append: three plain loops
                        // the compiler can vectorise, instead of one that it cannot.
                        let (x, y, z) = (&xs[start..start + n], &ys[start..start + n], &zs[start..start + n]);
                        for (((r, &xj), &yj), &zj) in r2.iter_mut().zip(x).zip(y).zip(z) {
                            let (dx, dy, dz) = (xi.x - xj, xi.y - yj, xi.z - zj);
                            *r = dx * dx + dy * dy + dz * dz;
                        }
                        let mut lanes = r2.chunks_exact(LANES);
                        for quad in &mut lanes {
                            for t in 0..LANES {
                                sum[t] = sum[t] + w(quad[t]);
                            }
                        }
                        for (t, &r) in lanes.remainder().iter().enumerate() {
                            sum[t] = sum[t] + w(r);
                        }
                        for (t, &r) in r2.iter().enumerate() {
                            let j = start + t;
                            chunk.list[len] = j as u32;
                            len += usize::from((r < support2) & (j != i));
                        }
                    }
                });
                chunk.list.truncate(len);
                chunk.offsets.push(len as u32);
                let sum = (sum[0] + sum[1]) + (sum[2] + sum[3]);
                *rho = sum * k.mass + k.wall_density(xi);
                *p = k.pressure(*rho);
            }
            chunk
        })
        .collect();
    Neighbours { chunks }
}

impl<R: Real> Consts<R> {
    /// The walls' share of the density at `x`, ρ0 Φ(d) (docs/model.md, walls); zero
    /// when walls do not count.
    #[inline]
    pub fn wall_density(&self, x: Vec3<R>) -> R {
        match &self.wall_table {
            Some(t) => self.rest_density * t.phi(-self.container.sdf(x)),
            None => R::zero(),
        }
    }

    /// The equation of state.
    #[inline]
    pub fn pressure(&self, rho: R) -> R {
        let p = match self.eos {
            Eos::Linear { k } => k * (rho - self.rest_density),
            Eos::Tait { b, gamma } => b * ((rho / self.rest_density).powf(gamma) - R::one()),
        };
        if self.clamp_negative { p.max(R::zero()) } else { p }
    }
}
