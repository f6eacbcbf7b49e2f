//! Marching spheres (docs/surface.md): around every particle a template of k points at
//! a fixed distance; each point inside the container whose field value falls in the
//! window is refined and becomes a surfel oriented by the field's gradient. O(k N), no
//! connectivity. The GPU pass (src/gpu/spheres.rs) appends the same surfels.

use super::carriers;
use super::field::{Cloud, Rule};
use super::{FieldKind, SurfaceError, SurfaceParams, Surfel};
use crate::sim::real::{Real, Vec3};
use rayon::prelude::*;

/// Template points whose field values are summed together: their candidates are
/// gathered once (half a template group, `SurfaceParams::template`: the box around four
/// neighbouring points is little larger than one point).
const GROUP: usize = 4;

/// The template's indices in consecutive groups of [`GROUP`]; the last repeats its last.
fn groups(k: usize) -> Vec<[usize; GROUP]> {
    (0..k).step_by(GROUP).map(|a| std::array::from_fn(|t| (a + t).min(k - 1))).collect()
}

/// Whether each template point around sorted particle `i` is a surface point: within
/// its cap, inside the container, with its field value in the window.
fn in_window<R: Real>(
    cloud: &Cloud<R>,
    rule: &Rule<R>,
    i: usize,
    template: &[Vec3<R>],
    groups: &[[usize; GROUP]],
    cap: R,
) -> Vec<bool> {
    let mut ok = vec![false; template.len()];
    for g in groups {
        let qs = g.map(|e| cloud.pos[i] + template[e]);
        // Exact early rejection: c(q) is at least the particle's own neighbourhood's share.
        let maybe = std::array::from_fn::<_, GROUP, _>(|t| {
            let q = qs[t];
            carriers::in_cap(template[g[t]], cloud.lean[i], cap)
                && cloud.container.contains(q)
                && !(rule.kind == FieldKind::Colour && cloud.colour_from(i, q) > rule.hi)
        });
        if maybe.contains(&true) {
            // Most points fail the window: their gradient is not summed.
            let values = cloud.values(rule.kind, &qs);
            for ((&e, m), v) in g.iter().zip(maybe).zip(values) {
                ok[e] = m && rule.accepts(v);
            }
        }
    }
    ok
}

/// The surfel of the surface point `q`, if any: refined, and oriented by the gradient.
fn surfel_from<R: Real>(cloud: &Cloud<R>, rule: &Rule<R>, radius: f32, q: Vec3<R>) -> Option<Surfel> {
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
/// template point, from the particles that carry a template (`Cloud::carries`: the
/// rim's; spray particles are droplets, `spray`), each over the points of its cap.
pub fn extract<R: Real>(cloud: &Cloud<R>, sp: &SurfaceParams) -> Result<Vec<Surfel>, SurfaceError> {
    sp.validate()?;
    if cloud.dim != 3 {
        return Err(SurfaceError::Dimension(cloud.dim));
    }
    let support = cloud.consts.kernels.support.f64();
    let rule = Rule::<R>::new(sp, sp.window(support, None));
    let radius = sp.splat_radius(support) as f32;
    let template: Vec<Vec3<R>> = sp.template(support).iter().map(|e| Vec3::from_f64(e.map(f64::from))).collect();
    let groups = groups(template.len());
    let cap = R::c(sp.cap);
    Ok((0..cloud.pos.len())
        .into_par_iter()
        .filter(|&i| cloud.carries[i])
        .flat_map_iter(|i| {
            let ok = in_window(cloud, &rule, i, &template, &groups, cap);
            let points = template.iter().zip(ok).filter(|(_, ok)| *ok);
            points.filter_map(|(&e, _)| surfel_from(cloud, &rule, radius, cloud.pos[i] + e)).collect::<Vec<_>>()
        })
        .collect())
}
