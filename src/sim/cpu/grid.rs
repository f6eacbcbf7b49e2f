//! Stage `grid`: a uniform grid of cubic cells, built by sorting the particles into
//! cell order (a parallel sort of (cell, index) keys), then each cell's first index.
//! No cap on particles per cell; O(N log N + cells).
//!
//! The cell side is the caller's choice. The GPU and the surface code use cells of side
//! = support ([`Grid::new`]); the CPU solver uses half that ([`Grid::fine`]): with the
//! rows cut to the support sphere, a particle of the bench block then scans ≈ 76
//! candidates in ≈ 21 rows for ≈ 33 neighbours instead of ≈ 164 in 8 (docs/benchmarks.md,
//! CPU step).

use super::Particles;
use crate::scene::MAX_CELLS;
use crate::sim::container::RoundedBox;
use crate::sim::params::Params;
use crate::sim::real::{Real, Vec3};
use rayon::prelude::*;
use std::ops::Range;

/// The grid geometry and, after `build`, where each cell's particles start.
#[derive(Clone, Debug)]
pub struct Grid {
    /// The container's lower corner.
    pub origin: [f64; 3],
    /// Cell side.
    pub cell: f64,
    inv_cell: f64,
    /// The radius of the neighbour search (the kernel support).
    pub support: f64,
    /// Cells per axis (1 along z in 2D).
    pub dims: [u32; 3],
    /// `cell_start[c]..cell_start[c + 1]` are the sorted particles in cell c.
    pub cell_start: Vec<u32>,
}

/// Cells per support in the CPU solver's grid.
pub const FINE: f64 = 2.0;

impl Grid {
    /// Cells of side = support: the GPU's geometry.
    pub fn new(p: &Params) -> Self {
        Self::with_cell(p, p.support)
    }

    /// The CPU solver's grid: cells of side support / [`FINE`], or of side = support
    /// where the finer grid would exceed [`MAX_CELLS`].
    pub fn fine(p: &Params) -> Self {
        let fine = Self::with_cell(p, p.support / FINE);
        if fine.cell_count() as u64 <= MAX_CELLS { fine } else { Self::new(p) }
    }

    fn with_cell(p: &Params, cell: f64) -> Self {
        let (origin, dims) = geometry(p.dim, &p.container, cell);
        let cells = dims.iter().map(|&d| d as usize).product::<usize>();
        Self { origin, cell, inv_cell: 1.0 / cell, support: p.support, dims, cell_start: vec![0; cells + 1] }
    }

    /// The widest box [lo, hi] along y and z that [`Grid::for_each_run_near`] takes:
    /// its span of cells, (width + 2 · support) / cell + 2, fits in [`SPAN`].
    pub fn widest_box(&self) -> f64 {
        (SPAN - 2) as f64 * self.cell - 2.0 * self.support
    }

    pub fn cell_count(&self) -> usize {
        self.cell_start.len() - 1
    }

    /// Integer cell coordinate of `x` along axis `k`, clamped to the grid. A product
    /// with the inverse side, not a division: this runs twice per row of every search;
    /// the sort and the search use the same rounding, which is all they need.
    #[inline(always)]
    fn coord(&self, k: usize, x: f64) -> u32 {
        // After max(0), `as` truncates like floor; it also saturates.
        ((x - self.origin[k]) * self.inv_cell).max(0.0).min((self.dims[k] - 1) as f64) as u32
    }

    /// Integer cell coordinates of a point, clamped to the grid.
    #[inline]
    pub fn coords<R: Real>(&self, p: Vec3<R>) -> [u32; 3] {
        let p = p.to_f64();
        [self.coord(0, p[0]), self.coord(1, p[1]), self.coord(2, p[2])]
    }

    #[inline]
    pub fn linear(&self, c: [u32; 3]) -> u32 {
        c[0] + self.dims[0] * (c[1] + self.dims[1] * c[2])
    }

    /// Squared distance from [lo, hi] to the slab of each cell of `span` along axis `k`
    /// (at most [`SPAN`] cells: the side is at least support / [`FINE`]); the end cells
    /// reach to infinity, as they hold the particles that `coords` clamps into them.
    #[inline(always)]
    fn gaps2(&self, k: usize, span: Range<u32>, lo: f64, hi: f64) -> [f64; SPAN] {
        let mut g2 = [0.0; SPAN];
        for (g2, n) in g2.iter_mut().zip(span) {
            let a = self.origin[k] + n as f64 * self.cell;
            let below = if n == 0 { 0.0 } else { a - hi };
            let above = if n + 1 == self.dims[k] { 0.0 } else { lo - (a + self.cell) };
            let g = below.max(above).max(0.0);
            *g2 = g * g;
        }
        g2
    }

    /// Calls `f` with each contiguous run of sorted particle indices that can hold a
    /// neighbour of a particle at `p` (within the support): one run per (y, z) row of
    /// cells that meets the support sphere, the row's cells along x (adjacent in memory)
    /// cut to those that meet the sphere's chord at the row's nearest point. What is
    /// left out holds only particles at distance ≥ support, whose kernel terms are
    /// exactly zero.
    #[inline(always)]
    pub fn for_each_neighbour_run<R: Real>(&self, p: Vec3<R>, f: impl FnMut(Range<usize>)) {
        self.for_each_run_near(p, p, f);
    }

    /// [`Grid::for_each_neighbour_run`] for every point of the box [lo, hi] at once (at
    /// most [`Grid::widest_box`] wide in y and z, so that the spans fit): the rows that
    /// meet the support of any of its points, each cut to the union of their chords.
    #[inline(always)]
    pub fn for_each_run_near<R: Real>(&self, lo: Vec3<R>, hi: Vec3<R>, mut f: impl FnMut(Range<usize>)) {
        let (lo, hi) = (lo.to_f64(), hi.to_f64());
        // A hair over the support, so rounding in R never drops a true neighbour.
        let reach2 = self.support * self.support * (1.0 + 1e-6);
        let s = self.support;
        let span = |k: usize| self.coord(k, lo[k] - s)..self.coord(k, hi[k] + s) + 1;
        let (zs, ys) = (span(2), span(1));
        debug_assert!(zs.len() <= SPAN && ys.len() <= SPAN);
        let (gz, gy) = (self.gaps2(2, zs.clone(), lo[2], hi[2]), self.gaps2(1, ys.clone(), lo[1], hi[1]));
        for (z, &gz) in zs.zip(&gz) {
            for (y, &gy) in ys.clone().zip(&gy) {
                let gyz = gz + gy;
                if gyz >= reach2 {
                    continue;
                }
                let r = (reach2 - gyz).sqrt();
                let x = self.coord(0, lo[0] - r)..self.coord(0, hi[0] + r) + 1;
                let row = self.linear([0, y, z]) as usize;
                f(self.cell_start[row + x.start as usize] as usize..self.cell_start[row + x.end as usize] as usize);
            }
        }
    }
}

/// The most cells a search spans along one axis: 2 · [`FINE`] + 1, one more where the
/// span's ends fall on cell faces, one more for a pair's box (`for_each_run_near`).
const SPAN: usize = 8;

/// The grid over the container's bounding box with cells of side `cell`: its lower
/// corner and the cells per axis (1 along z in 2D). Validation keeps the total for
/// cells of side = support under [`MAX_CELLS`], so the counts fit in u32 on the CPU and
/// the GPU.
pub fn geometry(dim: u32, c: &RoundedBox<f64>, cell: f64) -> ([f64; 3], [u32; 3]) {
    let lo = (c.centre - c.half).to_f64();
    let ext = (c.half * 2.0).to_f64();
    let n = |k: usize| ((ext[k] / cell).ceil() as u32).max(1);
    (lo, [n(0), n(1), if dim == 3 { n(2) } else { 1 }])
}

/// The sort's buffers, kept between steps so that a step allocates nothing.
#[derive(Clone, Debug, Default)]
pub struct SortBuffers<R> {
    /// Cell · 2³² + index: unique keys, so their order is that of a stable sort by cell.
    keys: Vec<u64>,
    pos: Vec<Vec3<R>>,
    vel: Vec<Vec3<R>>,
    id: Vec<u32>,
    warm: Vec<[R; 2]>,
}

/// Sorts the particles into cell order (stable, so deterministic) and fills the cell
/// ranges.
pub fn build<R: Real>(grid: &mut Grid, p: &mut Particles<R>) {
    build_with(grid, p, &mut SortBuffers::default());
}

/// Cells per unit of parallel work when filling the cell ranges.
const CELLS_PER_TASK: usize = 4096;

/// [`build`] with buffers reused from the previous step. A parallel sort of the keys
/// rather than a counting sort, whose count and scatter are serial; the particles are
/// nearly in order from the previous step.
pub fn build_with<R: Real>(grid: &mut Grid, p: &mut Particles<R>, b: &mut SortBuffers<R>) {
    let n = p.pos.len();
    b.keys.resize(n, 0);
    b.keys.par_iter_mut().zip(p.pos.par_iter()).enumerate().for_each(|(i, (key, &x))| {
        *key = u64::from(grid.linear(grid.coords(x))) << 32 | i as u64;
    });
    b.keys.par_sort_unstable();
    let keys = &b.keys;
    let cell = |i: usize| (keys[i] >> 32) as usize;
    // cell_start[c] = how many particles lie in cells before c.
    grid.cell_start.par_chunks_mut(CELLS_PER_TASK).enumerate().for_each(|(t, starts)| {
        let first = t * CELLS_PER_TASK;
        let mut i = keys.partition_point(|&k| ((k >> 32) as usize) < first);
        for (c, start) in (first..).zip(starts) {
            while i < n && cell(i) < c {
                i += 1;
            }
            *start = i as u32;
        }
    });
    // One parallel pass for the three arrays: each pass ends in a join.
    b.pos.resize(n, Vec3::zero());
    b.vel.resize(n, Vec3::zero());
    b.id.resize(n, 0);
    (&mut b.pos, &mut b.vel, &mut b.id).into_par_iter().zip(keys).for_each(|((x, v, id), &key)| {
        let s = key as u32 as usize;
        (*x, *v, *id) = (p.pos[s], p.vel[s], p.id[s]);
    });
    std::mem::swap(&mut p.pos, &mut b.pos);
    std::mem::swap(&mut p.vel, &mut b.vel);
    std::mem::swap(&mut p.id, &mut b.id);
    if !p.warm.is_empty() {
        b.warm.resize(n, [R::zero(); 2]);
        b.warm.par_iter_mut().zip(keys).for_each(|(w, &key)| *w = p.warm[key as u32 as usize]);
        std::mem::swap(&mut p.warm, &mut b.warm);
    }
}
