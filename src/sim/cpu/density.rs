//! Stage `density`: ρ_i = Σ_j m W(r_ij) over the neighbour cells (the particle itself
//! included), plus the walls' share ρ0 Φ(d) when they count, then the pressure from the
//! equation of state (docs/model.md). While it scans the cells it also records each
//! particle's neighbours (within the support, itself excluded, in cell order) for the
//! `forces` stage, which then needs no second scan of the cells.

use super::simd::{Isa, LANES, total};
use super::{Consts, CpuEos};
use crate::scene::KernelSet;
use crate::sim::cpu::grid::Grid;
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
    /// The second list of a pair while both are found (see `scan_chunk`).
    second: Vec<u32>,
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

/// One particle's search: where it is, its sums, and its list so far.
struct Search<'a, R> {
    xi: Vec3<R>,
    i: u32,
    sum: [R; LANES],
    list: &'a mut Vec<u32>,
    len: usize,
}

/// One chunk of particles from sorted index `first`. Two consecutive particles in the
/// same (y, z) row of cells (most, as the sort orders cells along x first) search
/// together: one row set-up and one copy of the candidates (the union of their chords)
/// serve both.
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
    let at = |i: usize| Vec3::new(axes.x[i], axes.y[i], axes.z[i]);
    let mut l = 0;
    while l < rho_c.len() {
        let i = first + l;
        let row = |i: usize| {
            let c = grid.coords(at(i));
            (c[1], c[2])
        };
        let pair = l + 1 < rho_c.len() && row(i) == row(i + 1);
        let (xa, xb) = (at(i), at(i + usize::from(pair)));
        let (lo, hi) = (xa.zip(xb, |a, b| a.min(b)), xa.zip(xb, |a, b| a.max(b)));
        let sum = [R::zero(); LANES];
        let mut searches = [
            Search { xi: xa, i: i as u32, sum, list: &mut chunk.list, len },
            Search { xi: xb, i: i as u32 + 1, sum, list: &mut chunk.second, len: 0 },
        ];
        let s = &mut searches[..1 + usize::from(pair)];
        grid.for_each_run_near(
            lo,
            hi,
            #[inline(always)]
            |run| {
                // Whole groups of LANES, read past the run's end (the axes are padded): the
                // next run's copy overwrites what lies beyond, and the last is never counted.
                let mut j = run.start;
                while j < run.end {
                    if cand.n + LANES > BLOCK {
                        flush(&mut cand, s, k.support2, &w, isa);
                    }
                    let (a, b) = (cand.n, cand.n + LANES);
                    cand.x[a..b].copy_from_slice(&axes.x[j..j + LANES]);
                    cand.y[a..b].copy_from_slice(&axes.y[j..j + LANES]);
                    cand.z[a..b].copy_from_slice(&axes.z[j..j + LANES]);
                    for (t, c) in cand.j[a..b].iter_mut().enumerate() {
                        *c = (j + t) as u32;
                    }
                    let take = LANES.min(run.end - j);
                    cand.n += take;
                    j += take;
                }
            },
        );
        if cand.n > 0 {
            flush(&mut cand, s, k.support2, &w, isa);
        }
        let (sums, m) = ([searches[0].sum, searches[1].sum], searches[1].len);
        len = searches[0].len;
        chunk.offsets.push(len as u32);
        if pair {
            if chunk.list.len() < len + m {
                chunk.list.resize(2 * (len + m), 0);
            }
            chunk.list[len..len + m].copy_from_slice(&chunk.second[..m]);
            len += m;
            chunk.offsets.push(len as u32);
        }
        for (t, sum) in sums[..1 + usize::from(pair)].iter().enumerate() {
            let sum = total(sum);
            let rho = sum * k.mass + k.wall_density(at(i + t));
            (rho_c[l + t], p_c[l + t]) = (rho, k.pressure(rho));
        }
        l += 1 + usize::from(pair);
    }
}

/// Adds the kernel terms of the waiting candidates to each search's sums, appends
/// those within the support (other than the particle itself) to its list, and empties
/// `cand`. (A function, not a closure, so that it is always inlined into the
/// instruction set's build.)
#[inline(always)]
fn flush<R: Real>(cand: &mut Candidates<R>, searches: &mut [Search<R>], support2: R, w: &impl Fn(R) -> R, isa: Isa) {
    let n = cand.n;
    let used = n.div_ceil(LANES) * LANES;
    cand.x[n..used].fill(R::infinity());
    for Search { xi, i, sum, list, len } in searches {
        let (xi, i) = (*xi, *i);
        if list.len() < *len + BLOCK {
            list.resize(2 * (*len + BLOCK), 0);
        }
        let out: &mut [u32; BLOCK] = (&mut list[*len..*len + BLOCK]).try_into().expect("BLOCK entries");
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
        *len += m;
    }
    cand.n = 0;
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
            Some(CpuEos::Linear { k }) => k * (rho - self.rest_density),
            Some(CpuEos::Tait { b, gamma }) => b * ((rho / self.rest_density).powf(gamma) - R::one()),
            None => R::zero(),
        };
        if self.clamp_negative { p.max(R::zero()) } else { p }
    }
}
