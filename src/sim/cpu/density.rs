//! Stage `density`: ρ_i = Σ_j m W(r_ij) over the neighbour cells (the particle itself
//! included), then the pressure from the equation of state.

use super::{Consts, Eos};
use crate::sim::cpu::grid::Grid;
use crate::sim::real::{Real, Vec3};
use rayon::prelude::*;

pub fn compute<R: Real>(grid: &Grid, pos: &[Vec3<R>], k: &Consts<R>, density: &mut [R], pressure: &mut [R]) {
    density
        .par_iter_mut()
        .zip(pressure.par_iter_mut())
        .enumerate()
        .for_each(|(i, (rho, p))| {
            let xi = pos[i];
            let mut sum = R::zero();
            grid.for_each_neighbour_run(grid.coords(xi), |run| {
                for xj in &pos[run] {
                    sum = sum + k.kernels.density((xi - *xj).norm2());
                }
            });
            *rho = sum * k.mass;
            *p = k.pressure(*rho);
        });
}

impl<R: Real> Consts<R> {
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
