//! Spray (docs/surface.md): particles with too few neighbours to carry a surface are
//! drawn as droplets of their own size, not wrapped in surfels. The fields leave them
//! out (`field::Cloud::spray`); this lists them. The GPU pass is src/gpu/spray.rs.

use super::Surfel;
use super::field::Cloud;
use crate::sim::real::Real;

/// One droplet per spray particle, in cell order: a `Surfel` at the particle with its
/// radius (half the spacing), no normal, and its neighbour count as the value.
pub fn extract<R: Real>(cloud: &Cloud<R>) -> Vec<Surfel> {
    (0..cloud.pos.len())
        .filter(|&i| cloud.spray[i])
        .map(|i| Surfel {
            pos: cloud.pos[i].to_f64().map(|x| x as f32),
            radius: cloud.droplet_radius,
            normal: [0.0; 3],
            value: cloud.neighbours.of(i).len() as f32,
        })
        .collect()
}
