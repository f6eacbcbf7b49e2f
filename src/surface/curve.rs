//! The 2D level curve (docs/surface.md): the field on the (N_res + 1)² corners of an
//! N_res × N_res grid over the container's bounding box; each corner inside the
//! container whose value is in the window gets a segment two cells long, perpendicular
//! to the gradient, as a `Surfel` (z = 0); Zhu–Bridson's corners are first refined onto
//! φ = 0. The GPU pass is src/gpu/curve.rs.

use super::field::{Cloud, Rule};
use super::{FieldKind, SurfaceError, SurfaceParams, Surfel};
use crate::sim::container::RoundedBox;
use crate::sim::real::{Real, Vec3};
use rayon::prelude::*;

/// The corner grid: lower corner, cell sides, cells per side.
#[derive(Clone, Copy, Debug)]
pub struct Corners {
    pub min: [f32; 2],
    pub cell: [f32; 2],
    pub res: u32,
}

impl Corners {
    pub fn new(c: &RoundedBox<f64>, res: u32) -> Self {
        let lo = (c.centre - c.half).to_f64();
        let ext = (c.half * 2.0).to_f64();
        let n = f64::from(res);
        Self { min: [lo[0] as f32, lo[1] as f32], cell: [(ext[0] / n) as f32, (ext[1] / n) as f32], res }
    }

    /// Corner (i, j), computed as the GPU does: min + cell · i in f32.
    pub fn at(&self, i: u32, j: u32) -> [f32; 3] {
        [self.min[0] + self.cell[0] * i as f32, self.min[1] + self.cell[1] * j as f32, 0.0]
    }

    /// Half a segment's length: one cell (the longer side when cells are not square).
    pub fn half_length(&self) -> f32 {
        self.cell[0].max(self.cell[1])
    }
}

/// Every segment of the curve, corner by corner (row-major, x fastest).
pub fn extract<R: Real>(cloud: &Cloud<R>, sp: &SurfaceParams) -> Result<Vec<Surfel>, SurfaceError> {
    sp.validate()?;
    if cloud.dim != 2 {
        return Err(SurfaceError::Dimension(cloud.dim));
    }
    let g = Corners::new(&cloud.container.cast(), sp.resolution);
    let rule = Rule::<R>::new(sp, sp.window(cloud.consts.kernels.support.f64(), Some(g.cell)));
    let side = g.res + 1;
    Ok((0..side * side)
        .into_par_iter()
        .filter_map(|t| {
            let q = Vec3::<R>::from_f64(g.at(t % side, t / side).map(f64::from));
            if !cloud.container.contains(q) {
                return None;
            }
            if !rule.accepts(cloud.value(rule.kind, q)) {
                return None;
            }
            let s = cloud.field(rule.kind, q);
            // Zhu–Bridson's corners are refined onto φ = 0; the thesis's curve is the band.
            let (q, s) = if rule.kind == FieldKind::ZhuBridson { rule.refine(cloud, q, s) } else { (q, s) };
            if !cloud.container.contains(q) {
                return None;
            }
            let n = rule.normal(&s)?;
            let f = |v: Vec3<R>| v.to_f64().map(|x| x as f32);
            Some(Surfel { pos: f(q), radius: g.half_length(), normal: f(n), value: s.value.f64() as f32 })
        })
        .collect())
}
