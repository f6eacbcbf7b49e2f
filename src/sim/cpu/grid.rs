//! Stage `grid`: the uniform grid of cells of side = kernel support, built by a
//! counting sort (count per cell, prefix sum, scatter) that reorders the particles
//! into cell order. No cap on particles per cell; O(N + cells).

use super::Particles;
use crate::sim::container::RoundedBox;
use crate::sim::params::Params;
use crate::sim::real::{Real, Vec3};
use rayon::prelude::*;

/// The grid geometry and, after `build`, where each cell's particles start.
#[derive(Clone, Debug)]
pub struct Grid {
    /// The container's lower corner.
    pub origin: [f64; 3],
    /// Cell side (the kernel support).
    pub cell: f64,
    /// Cells per axis (1 along z in 2D).
    pub dims: [u32; 3],
    /// `cell_start[c]..cell_start[c + 1]` are the sorted particles in cell c.
    pub cell_start: Vec<u32>,
}

impl Grid {
    pub fn new(p: &Params) -> Self {
        let (origin, dims) = geometry(p.dim, &p.container, p.support);
        let cells = dims.iter().map(|&d| d as usize).product::<usize>();
        Self { origin, cell: p.support, dims, cell_start: vec![0; cells + 1] }
    }

    pub fn cell_count(&self) -> usize {
        self.cell_start.len() - 1
    }

    /// Integer cell coordinates of a point, clamped to the grid.
    #[inline]
    pub fn coords<R: Real>(&self, p: Vec3<R>) -> [u32; 3] {
        let p = p.to_f64();
        let f = |k: usize| {
            let c = ((p[k] - self.origin[k]) / self.cell).floor();
            c.clamp(0.0, (self.dims[k] - 1) as f64) as u32
        };
        [f(0), f(1), f(2)]
    }

    #[inline]
    pub fn linear(&self, c: [u32; 3]) -> u32 {
        c[0] + self.dims[0] * (c[1] + self.dims[1] * c[2])
    }

    /// Calls `f` with each contiguous run of sorted particle indices that can hold a
    /// neighbour of a particle at `p` (within `support`): of the 3 × 3 (× 3) cells
    /// around it, along x the three cells are adjacent in memory, so each (y, z) row is
    /// one range; rows, and the end cells of rows, that lie wholly beyond the support
    /// are left out (about a quarter of the cells in 3D). What is left out holds only
    /// particles at distance ≥ support, whose kernel terms are exactly zero.
    #[inline]
    pub fn for_each_neighbour_run<R: Real>(&self, p: Vec3<R>, mut f: impl FnMut(std::ops::Range<usize>)) {
        let c = self.coords(p);
        let p = p.to_f64();
        // A hair over the support, so rounding in R never drops a true neighbour.
        let reach2 = self.cell * self.cell * (1.0 + 1e-6);
        let lo = |k: usize| c[k].saturating_sub(1);
        let hi = |k: usize| (c[k] + 1).min(self.dims[k] - 1);
        // Squared distance from p to cell n's slab along axis k.
        let gap2 = |k: usize, n: u32| {
            let a = self.origin[k] + n as f64 * self.cell;
            let g = (a - p[k]).max(p[k] - (a + self.cell)).max(0.0);
            g * g
        };
        for z in lo(2)..=hi(2) {
            let gz = gap2(2, z);
            for y in lo(1)..=hi(1) {
                let gyz = gz + gap2(1, y);
                if gyz >= reach2 {
                    continue;
                }
                let x0 = if gyz + gap2(0, lo(0)) < reach2 { lo(0) } else { c[0] };
                let x1 = if gyz + gap2(0, hi(0)) < reach2 { hi(0) } else { c[0] };
                let first = self.linear([x0, y, z]) as usize;
                let last = self.linear([x1, y, z]) as usize;
                f(self.cell_start[first] as usize..self.cell_start[last + 1] as usize);
            }
        }
    }
}

/// The grid over the container's bounding box with cells of side `cell`: its lower
/// corner and the cells per axis (1 along z in 2D). Validation keeps the total under
/// [`crate::scene::MAX_CELLS`], so the counts fit in u32 on the CPU and the GPU.
pub fn geometry(dim: u32, c: &RoundedBox<f64>, cell: f64) -> ([f64; 3], [u32; 3]) {
    let lo = (c.centre - c.half).to_f64();
    let ext = (c.half * 2.0).to_f64();
    let n = |k: usize| ((ext[k] / cell).ceil() as u32).max(1);
    (lo, [n(0), n(1), if dim == 3 { n(2) } else { 1 }])
}

/// Sorts the particles into cell order (stable, so deterministic) and fills the cell
/// ranges.
pub fn build<R: Real>(grid: &mut Grid, p: &mut Particles<R>) {
    let cells: Vec<u32> = p.pos.par_iter().map(|&x| grid.linear(grid.coords(x))).collect();
    let start = &mut grid.cell_start;
    start.iter_mut().for_each(|s| *s = 0);
    for &c in &cells {
        start[c as usize + 1] += 1;
    }
    for i in 1..start.len() {
        start[i] += start[i - 1];
    }
    let mut next = start.clone();
    let mut source = vec![0u32; cells.len()];
    for (i, &c) in cells.iter().enumerate() {
        let slot = &mut next[c as usize];
        source[*slot as usize] = i as u32;
        *slot += 1;
    }
    p.pos = source.par_iter().map(|&i| p.pos[i as usize]).collect();
    p.vel = source.par_iter().map(|&i| p.vel[i as usize]).collect();
    p.id = source.par_iter().map(|&i| p.id[i as usize]).collect();
}
