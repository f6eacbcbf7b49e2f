//! Stage `density`: ρ_i = Σ_j m W(r_ij) over the neighbour cells (the particle itself
//! included), plus the walls' share ρ0 Φ(d) when they count, then the pressure from the
//! equation of state (docs/model.md). While it scans the cells it also records each
//! particle's neighbours (within the support, itself excluded, in cell order) for the
//! `forces` stage, which then needs no second scan of the cells.

use super::simd::Isa;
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
    /// `list[offsets[l]..offsets[l + 1]]` are the neighbours of particle c · CHUNK + l;
    /// `list` may be longer (room kept from step to step).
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

/// Positions by axis, so that consecutive candidates load as one vector.
#[derive(Clone, Debug, Default)]
pub struct Axes<R> {
    x: Vec<R>,
    y: Vec<R>,
    z: Vec<R>,
}

/// Partial sums per particle, in fixed lanes: one running sum would make every
/// candidate wait for the previous addition, and fixed lanes make the vectorised and
/// the portable builds add in the same order.
const LANES: usize = 8;
/// Candidates gathered before their distances are computed in one go.
const BLOCK: usize = 64;

/// ρ, p and the neighbour lists (fresh buffers; the solver reuses its own).
pub fn compute<R: Real>(
    grid: &Grid,
    pos: &[Vec3<R>],
    k: &Consts<R>,
    density: &mut [R],
    pressure: &mut [R],
) -> Neighbours {
    let mut nb = Neighbours::default();
    let axes = &mut Axes::default();
    compute_into(Io { grid, pos, k, density, pressure, axes, nb: &mut nb, isa: Isa::detect() });
    nb
}

/// What the stage reads (grid, positions, constants) and writes (density, pressure,
/// the neighbour lists), with the buffers kept from the previous step.
pub struct Io<'a, R> {
    pub grid: &'a Grid,
    pub pos: &'a [Vec3<R>],
    pub k: &'a Consts<R>,
    pub density: &'a mut [R],
    pub pressure: &'a mut [R],
    pub axes: &'a mut Axes<R>,
    pub nb: &'a mut Neighbours,
    pub isa: Isa,
}

/// [`compute`] into buffers kept from the previous step.
pub fn compute_into<R: Real>(io: Io<R>) {
    let kern = io.k.kernels;
    match kern.set {
        KernelSet::Muller => scan(io, |r2| kern.poly6(r2)),
        KernelSet::Bspline => scan(io, |r2| kern.bspline(r2.sqrt())),
    }
}

/// The density sum and neighbour lists with the kernel `w(r²)` fixed at compile time.
fn scan<R: Real>(io: Io<R>, w: impl Fn(R) -> R + Sync + Copy) {
    let Io { grid, pos, k, density, pressure, axes, nb, isa } = io;
    let n = pos.len();
    // LANES of padding, for the candidates' whole-group copies.
    for v in [&mut axes.x, &mut axes.y, &mut axes.z] {
        v.resize(n + LANES, R::infinity());
    }
    (&mut axes.x[..n], &mut axes.y[..n], &mut axes.z[..n]).into_par_iter().zip(pos).for_each(|((x, y, z), p)| {
        (*x, *y, *z) = (p.x, p.y, p.z);
    });
    nb.chunks.resize_with(n.div_ceil(CHUNK), Chunk::default);
    let axes = &*axes;
    density
        .par_chunks_mut(CHUNK)
        .zip(pressure.par_chunks_mut(CHUNK))
        .zip(nb.chunks.par_iter_mut())
        .enumerate()
        .for_each(|(c, ((rho, p), chunk))| {
            isa.run(
                #[inline(always)]
                || scan_chunk(grid, axes, k, c * CHUNK, rho, p, chunk, w, isa),
            )
        });
}

/// Candidates waiting for their distances: positions by axis and sorted indices.
struct Candidates<R> {
    x: [R; BLOCK],
    y: [R; BLOCK],
    z: [R; BLOCK],
    j: [u32; BLOCK],
    n: usize,
}

/// One chunk of particles from sorted index `first`.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn scan_chunk<R: Real>(
    grid: &Grid,
    axes: &Axes<R>,
    k: &Consts<R>,
    first: usize,
    rho_c: &mut [R],
    p_c: &mut [R],
    chunk: &mut Chunk,
    w: impl Fn(R) -> R,
    isa: Isa,
) {
    chunk.offsets.clear();
    chunk.offsets.push(0);
    let mut len = 0;
    // Padding beyond `n` sits at x = +∞: r² = ∞, beyond the support, W = 0.
    let mut cand =
        Candidates { x: [R::infinity(); BLOCK], y: [R::zero(); BLOCK], z: [R::zero(); BLOCK], j: [0; BLOCK], n: 0 };
    for (l, (rho, p)) in rho_c.iter_mut().zip(p_c.iter_mut()).enumerate() {
        let i = first + l;
        let xi = Vec3::new(axes.x[i], axes.y[i], axes.z[i]);
        let mut sum = [R::zero(); LANES];
        grid.for_each_neighbour_run(
            xi,
            #[inline(always)]
            |run| {
                // Whole groups of LANES, read past the run's end (the axes are padded): the
                // next run's copy overwrites what lies beyond, and the last is never counted.
                let mut s = run.start;
                while s < run.end {
                    if cand.n + LANES > BLOCK {
                        len = flush(&mut cand, xi, i as u32, k.support2, &w, &mut sum, &mut chunk.list, len, isa);
                    }
                    let (a, b) = (cand.n, cand.n + LANES);
                    cand.x[a..b].copy_from_slice(&axes.x[s..s + LANES]);
                    cand.y[a..b].copy_from_slice(&axes.y[s..s + LANES]);
                    cand.z[a..b].copy_from_slice(&axes.z[s..s + LANES]);
                    for (t, j) in cand.j[a..b].iter_mut().enumerate() {
                        *j = (s + t) as u32;
                    }
                    let take = LANES.min(run.end - s);
                    cand.n += take;
                    s += take;
                }
            },
        );
        if cand.n > 0 {
            len = flush(&mut cand, xi, i as u32, k.support2, &w, &mut sum, &mut chunk.list, len, isa);
        }
        chunk.offsets.push(len as u32);
        let sum = ((sum[0] + sum[1]) + (sum[2] + sum[3])) + ((sum[4] + sum[5]) + (sum[6] + sum[7]));
        *rho = sum * k.mass + k.wall_density(xi);
        *p = k.pressure(*rho);
    }
}

/// Adds the kernel terms of the waiting candidates to `sum`, appends those within the
/// support (other than `i`) to `list` after its first `len` entries, returns the new
/// length and empties `cand`. (A function, not a closure, so that it is always inlined
/// into the instruction set's build.)
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn flush<R: Real>(
    cand: &mut Candidates<R>,
    xi: Vec3<R>,
    i: u32,
    support2: R,
    w: &impl Fn(R) -> R,
    sum: &mut [R; LANES],
    list: &mut Vec<u32>,
    len: usize,
    isa: Isa,
) -> usize {
    if list.len() < len + BLOCK {
        list.resize(2 * (len + BLOCK), 0);
    }
    let out: &mut [u32; BLOCK] = (&mut list[len..len + BLOCK]).try_into().expect("BLOCK entries");
    let n = cand.n;
    let used = n.div_ceil(LANES) * LANES;
    cand.x[n..used].fill(R::infinity());
    // Which candidates are neighbours (all ones) or not (0): the padding's r² is ∞.
    let mut keep = [0u32; BLOCK];
    for ((((k, x), y), z), (j, _)) in keep
        .chunks_exact_mut(LANES)
        .zip(cand.x.chunks_exact(LANES))
        .zip(cand.y.chunks_exact(LANES))
        .zip(cand.z.chunks_exact(LANES))
        .zip(cand.j.chunks_exact(LANES).zip(0..used / LANES))
    {
        for t in 0..LANES {
            let (dx, dy, dz) = (xi.x - x[t], xi.y - y[t], xi.z - z[t]);
            let r2 = dx * dx + dy * dy + dz * dz;
            sum[t] = sum[t] + w(r2);
            k[t] = 0u32.wrapping_sub(u32::from((r2 < support2) & (j[t] != i)));
        }
    }
    // Neighbours are a small, unpredictable fraction: appended a vector at a time
    // without branches. m ≤ g · LANES, so each group's LANES entries fit in `out`.
    const _: () = assert!(BLOCK.is_multiple_of(LANES));
    let mut m = 0;
    for (k, j) in keep.chunks_exact(LANES).zip(cand.j.chunks_exact(LANES)).take(used / LANES) {
        let out = (&mut out[m..m + LANES]).try_into().expect("LANES entries");
        m += isa.compress(j.try_into().expect("LANES entries"), k.try_into().expect("LANES entries"), out);
    }
    cand.n = 0;
    len + m
}

impl<R: Real> Consts<R> {
    /// The walls' share of the density at `x`, ρ0 Φ(d) (docs/model.md, walls); zero
    /// when walls do not count.
    #[inline]
    pub fn wall_density(&self, x: Vec3<R>) -> R {
        match &self.wall_table {
            Some(t) => self.rest_density * t.share(&self.container, x).0,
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
