//! Stage `carriers` (docs/surface.md, "Which particles"): which particles test their
//! marching-spheres template. A particle on the rim — fewer neighbours than `rim` × a
//! resting particle's — or within the template radius of one carries a template; spray
//! particles never do (they are droplets). The interior is skipped: on the lattice ball
//! at support 2.6 spacings no particle beyond the template radius of the rim has a
//! surfel. The GPU pass is src/gpu/carriers.rs.

use super::SurfaceParams;
use crate::sim::cpu::density::Neighbours;
use crate::sim::params::Params;
use crate::sim::real::{Real, Vec3};
use rayon::prelude::*;

/// One flag per sorted particle (`pos`, with its `neighbours` and `spray` flags).
pub fn flag<R: Real>(
    params: &Params,
    sp: &SurfaceParams,
    pos: &[Vec3<R>],
    neighbours: &Neighbours,
    spray: &[bool],
) -> Vec<bool> {
    let below = sp.rim_neighbours(params.dim, params.support, params.spacing) as usize;
    let rim: Vec<bool> = (0..pos.len()).into_par_iter().map(|i| !spray[i] && neighbours.of(i).len() < below).collect();
    let reach2 = R::c(sp.reach2(params.support));
    let near_rim =
        |i: usize| neighbours.of(i).iter().any(|&j| rim[j as usize] && (pos[i] - pos[j as usize]).norm2() < reach2);
    (0..pos.len()).into_par_iter().map(|i| !spray[i] && (rim[i] || near_rim(i))).collect()
}

/// The particles that carry a template (`Cloud::carries`, the flags of [`flag`]), in
/// cell order.
pub fn extract(carries: &[bool]) -> Vec<usize> {
    (0..carries.len()).filter(|&i| carries[i]).collect()
}
