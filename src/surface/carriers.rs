//! Stage `carriers` (docs/surface.md, "Which particles"): which particles test their
//! marching-spheres template, and which of its points. A particle on the rim — fewer
//! neighbours than `rim` × a resting particle's — carries a template; spray particles
//! never do (they are droplets), nor does the interior. A carrier that leans out of its
//! neighbourhood tests only the points within the cap around its lean; the lean counts
//! the container's mirror images of the particle and its neighbours, so that a wall is
//! not where the fluid leans out. The GPU pass is src/gpu/carriers.rs.

use super::SurfaceParams;
use crate::sim::cpu::density::Neighbours;
use crate::sim::params::Params;
use crate::sim::real::{Real, Vec3};
use rayon::prelude::*;

/// Who carries a template, and each carrier's lean: its offset from the centre of its
/// neighbours and their images, weighted by (1 − r²/s²)³, where that is longer than
/// `lean` spacings (zero elsewhere: no cap).
pub struct Carriers<R> {
    /// One flag per sorted particle.
    pub carries: Vec<bool>,
    pub lean: Vec<Vec3<R>>,
}

/// The faces of the container's box (`(lo, hi)`: `RoundedBox::bounds`, as the GPU gets
/// them, `Surf::lo`, `Surf::hi`) within the support of `x`, lower then upper, axis by
/// axis: (axis, the face's coordinate).
fn near_faces<R: Real>(
    params: &Params,
    (lo, hi): ([f64; 3], [f64; 3]),
    x: Vec3<R>,
) -> impl Iterator<Item = (usize, R)> {
    let (x, s) = (x.to_f64(), params.support);
    (0..params.dim as usize).flat_map(move |a| {
        [(x[a] - lo[a] < s).then(|| (a, R::c(lo[a]))), (hi[a] - x[a] < s).then(|| (a, R::c(hi[a])))]
            .into_iter()
            .flatten()
    })
}

/// Mirrors `x` across the face (axis, coordinate), in R as the GPU does in f32.
fn mirror<R: Real>(x: Vec3<R>, (a, at): (usize, R)) -> Vec3<R> {
    let c = |k: usize, v: R| if k == a { at + at - v } else { v };
    Vec3::new(c(0, x.x), c(1, x.y), c(2, x.z))
}

/// The carriers of the sorted particles `pos` (with their `neighbours` and `spray` flags).
pub fn find<R: Real>(
    params: &Params,
    sp: &SurfaceParams,
    pos: &[Vec3<R>],
    neighbours: &Neighbours,
    spray: &[bool],
) -> Carriers<R> {
    let below = sp.rim_neighbours(params.dim, params.support, params.spacing) as usize;
    let (s2, least2) = (R::c(params.support * params.support), R::c(sp.lean2(params.spacing)));
    let box_faces = params.container.bounds();
    let (carries, lean) = (0..pos.len())
        .into_par_iter()
        .map(|i| {
            if spray[i] {
                return (false, Vec3::zero());
            }
            let xi = pos[i];
            let list = neighbours.of(i);
            if list.len() >= below {
                return (false, Vec3::zero());
            }
            let (mut w, mut wd) = (R::zero(), Vec3::zero());
            let mut add = |d: Vec3<R>| {
                let r2 = d.norm2();
                if r2 < s2 {
                    let u = R::one() - r2 / s2;
                    w = w + u * u * u;
                    wd += d * (u * u * u);
                }
            };
            list.iter().for_each(|&j| add(xi - pos[j as usize]));
            for face in near_faces(params, box_faces, xi) {
                add(xi - mirror(xi, face));
                list.iter().for_each(|&j| add(xi - mirror(pos[j as usize], face)));
            }
            let off = if w > R::zero() { wd / w } else { Vec3::zero() };
            (true, if off.norm2() > least2 { off } else { Vec3::zero() })
        })
        .unzip();
    Carriers { carries, lean }
}

/// Whether template point `e` of a carrier with lean `off` is within the cap (cosine
/// `cap`): every point is when the carrier does not lean.
pub fn in_cap<R: Real>(e: Vec3<R>, off: Vec3<R>, cap: R) -> bool {
    let n2 = off.norm2();
    n2 <= R::zero() || e.dot(off) >= cap * (n2 * e.norm2()).sqrt()
}

/// The particles that carry a template (`Cloud::carries`), in cell order.
pub fn extract(carries: &[bool]) -> Vec<usize> {
    (0..carries.len()).filter(|&i| carries[i]).collect()
}
