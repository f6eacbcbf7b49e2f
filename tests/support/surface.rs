//! Shared by the surface tests (CPU and GPU): small scenes of fluid at rest, and the
//! measures they compare with.

use super::scenes::{SceneToml, laplacian, linear, resting};
use sphview::scene::Scene;
use sphview::scene::init;
use sphview::sim::params::Params;

/// A unit box, h = 0.1, spacing h/2, with its fluid shapes still to add.
fn scene(dim: u32) -> SceneToml {
    resting(dim)
        .set("title", "surface")
        .set("dt", 0.0005)
        .set("fluid.spacing", 0.05)
        .set("sph.h", 0.1)
        .set("sph.eos", linear(100.0))
        .set("sph.viscosity", laplacian(0.5))
}

/// A ball of radius `r` at the box's centre.
pub fn ball(r: f64) -> Scene {
    scene(3).ball(&[0.5, 0.5, 0.5], r).scene("surface test")
}

/// Issue 19's ball (docs/surface.md, "Which surface"): radius 0.5 m at spacing 0.025,
/// h = 0.0325 (1.3 spacings, cubic B-spline, as the dam break), 33 552 particles.
pub fn water_ball() -> Scene {
    resting(3)
        .set("title", "water ball")
        .set("dt", 0.0001)
        .set("container.max", [1.2, 1.2, 1.2])
        .set("container.corner_radius", 0.05)
        .set("fluid.spacing", 0.025)
        .set("sph.h", 0.0325)
        .set("sph.kernel", "bspline")
        .set("sph.eos", linear(100.0))
        .set("sph.viscosity", laplacian(0.5))
        .ball(&[0.6, 0.6, 0.6], 0.5)
        .scene("water ball")
}

/// A flat layer on the floor, `top` high.
pub fn layer(dim: u32, top: f64) -> Scene {
    let s = if dim == 3 {
        scene(3).block(&[0.1, 0.0, 0.1], &[0.9, top, 0.9])
    } else {
        scene(2).block(&[0.1, 0.0], &[0.9, top])
    };
    s.scene("surface test")
}

/// The scene's parameters and initial positions, as f32.
pub fn points(s: &Scene) -> (Params, Vec<[f32; 3]>) {
    let p = Params::new(s);
    let pts = init::lattice_points(s).iter().map(|q| q.map(|x| x as f32)).collect();
    (p, pts)
}

/// A ball of radius `r` at (0.5, 0.5, 0.5) built of concentric Fibonacci shells `dr`
/// apart (a smooth surface, unlike a lattice's steps), and `ball(r)`'s parameters.
pub fn shell_ball(r: f64, dr: f64) -> (Params, Vec<[f32; 3]>) {
    let p = Params::new(&ball(r));
    let mut pts = vec![[0.5f32; 3]];
    let golden = std::f64::consts::PI * (3.0 - 5f64.sqrt());
    let shells = (r / dr).round() as usize;
    for s in 1..=shells {
        let rs = r * s as f64 / shells as f64;
        let k = ((4.0 * std::f64::consts::PI * rs * rs / (dr * dr)).round() as usize).max(1);
        for i in 0..k {
            let z = 1.0 - (2.0 * i as f64 + 1.0) / k as f64;
            let t = (1.0 - z * z).sqrt();
            let a = golden * i as f64;
            pts.push([0.5 + rs * t * a.cos(), 0.5 + rs * t * a.sin(), 0.5 + rs * z].map(|x| x as f32));
        }
    }
    (p, pts)
}

/// `shell_ball(0.2, 0.05)` and, three supports off its surface (beyond the thesis's
/// surface, one support out), one particle on its own: the positions and its index.
pub fn ball_and_drop() -> (Params, Vec<[f32; 3]>, usize) {
    let (p, mut pts) = shell_ball(0.2, 0.05);
    let off = (0.2 + 3.0 * p.support) / 2f64.sqrt();
    pts.push([(0.5 + off) as f32, (0.5 + off) as f32, 0.5]);
    let lone = pts.len() - 1;
    (p, pts, lone)
}

/// `layer(2, 0.3)` and one particle three supports above it.
pub fn layer_and_drop() -> (Params, Vec<[f32; 3]>, usize) {
    let (p, mut pts) = points(&layer(2, 0.3));
    let top = pts.iter().map(|q| q[1]).fold(0.0f32, f32::max);
    pts.push([0.5, top + (3.0 * p.support) as f32, 0.0]);
    let lone = pts.len() - 1;
    (p, pts, lone)
}

/// How many of `surf` lie within `r` of `q`.
pub fn within(surf: &[sphview::surface::Surfel], q: [f32; 3], r: f64) -> usize {
    surf.iter().filter(|s| (0..3).map(|a| f64::from(s.pos[a] - q[a]).powi(2)).sum::<f64>() < r * r).count()
}

/// A 2D column of water 0.4 wide and 0.4 deep in a 0.4 × 0.6 box (1 600 particles).
pub fn column() -> Scene {
    resting(2)
        .set("title", "column")
        .set("dt", 0.0002)
        .set("container.max", [0.4, 0.6])
        .set("container.corner_radius", 0.02)
        .set("fluid.spacing", 0.01)
        .block(&[0.0, 0.0], &[0.4, 0.4])
        .set("sph.h", 0.02)
        .set("sph.eos", linear(100.0))
        .set("sph.viscosity", laplacian(0.5))
        .scene("column")
}

/// For each point of `a`, the distance to the nearest point of `b`.
pub fn nearest_distances(a: &[[f32; 3]], b: &[[f32; 3]], cell: f64) -> Vec<f64> {
    use sphview::surface::reference::Buckets;
    let pts: Vec<[f64; 3]> = b.iter().map(|p| p.map(f64::from)).collect();
    let buckets = Buckets::of_points(cell, &pts);
    a.iter()
        .map(|p| {
            let p = p.map(f64::from);
            buckets
                .nearest(p, 64, |i| {
                    let q = pts[i as usize];
                    ((p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2) + (p[2] - q[2]).powi(2)).sqrt()
                })
                .map_or(f64::INFINITY, |(_, d)| d)
        })
        .collect()
}

/// Least-squares slope of y on x and the coefficient of determination R².
pub fn fit(x: &[f64], y: &[f64]) -> (f64, f64) {
    let n = x.len() as f64;
    let (mx, my) = (x.iter().sum::<f64>() / n, y.iter().sum::<f64>() / n);
    let sxy: f64 = x.iter().zip(y).map(|(a, b)| (a - mx) * (b - my)).sum();
    let sxx: f64 = x.iter().map(|a| (a - mx) * (a - mx)).sum();
    let syy: f64 = y.iter().map(|b| (b - my) * (b - my)).sum();
    (sxy / sxx, sxy * sxy / (sxx * syy))
}
