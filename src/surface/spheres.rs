//! Marching spheres (docs/surface.md): around every particle a template of k points at
//! a fixed distance; each point inside the container whose field value falls in the
//! window is refined and becomes a surfel oriented by the field's gradient. O(k N), no
//! connectivity. The GPU pass (src/gpu/spheres.rs) appends the same surfels.

use super::field::{Cloud, Rule};
use super::{FieldKind, SurfaceError, SurfaceParams, Surfel};
use crate::sim::real::{Real, Vec3};
use rayon::prelude::*;

/// The surfel of template point `e` around sorted particle `i`, if any.
pub fn surfel_at<R: Real>(cloud: &Cloud<R>, rule: &Rule<R>, radius: f32, i: usize, e: Vec3<R>) -> Option<Surfel> {
    let q = cloud.pos[i] + e;
    if !cloud.container.contains(q) {
        return None;
    }
    // Exact early rejection: c(q) is at least the particle's own neighbourhood's share.
    if rule.kind == FieldKind::Colour && cloud.colour_from(i, q) > rule.hi {
        return None;
    }
    // Most points fail the window: their gradient is not summed.
    if !rule.accepts(cloud.value(rule.kind, q)) {
        return None;
    }
    let (q, s) = rule.refine(cloud, q, cloud.field(rule.kind, q));
    // Refinement may carry a point through a wall, where the fluid meets the container.
    if !cloud.container.contains(q) {
        return None;
    }
    let n = rule.normal(&s)?;
    let f = |v: Vec3<R>| v.to_f64().map(|x| x as f32);
    Some(Surfel { pos: f(q), radius, normal: f(n), value: s.value.f64() as f32 })
}

/// Every surfel of the cloud, particle by particle in cell order, template point by
/// template point, from the particles that carry a template (`Cloud::carries`: none of
/// the interior's, and spray particles are droplets, `spray`).
pub fn extract<R: Real>(cloud: &Cloud<R>, sp: &SurfaceParams) -> Result<Vec<Surfel>, SurfaceError> {
    sp.validate()?;
    if cloud.dim != 3 {
        return Err(SurfaceError::Dimension(cloud.dim));
    }
    let support = cloud.consts.kernels.support.f64();
    let rule = Rule::<R>::new(sp, sp.window(support, None));
    let radius = sp.splat_radius(support) as f32;
    let template: Vec<Vec3<R>> = sp.template(support).iter().map(|e| Vec3::from_f64(e.map(f64::from))).collect();
    Ok((0..cloud.pos.len())
        .into_par_iter()
        .filter(|&i| cloud.carries[i])
        .flat_map_iter(|i| template.iter().filter_map(move |&e| surfel_at(cloud, &rule, radius, i, e)))
        .collect())
}
