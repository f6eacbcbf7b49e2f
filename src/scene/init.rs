//! The initial particles: fluid shapes filled on a regular lattice, optionally jittered.
//!
//! One lattice for the whole scene, anchored half a spacing inside the container's
//! lower corner, so a block that starts at a wall gets its first layer s/2 from it and
//! overlapping shapes never put two particles at one place.
//!
//! The scene's own: validation counts these points and scaling aims at a count of them,
//! so they live below the solver, which starts from them.

use super::Scene;
use rand::{Rng, SeedableRng};

/// A shape of fluid, resolved to 3-vectors (z = 0 in 2D).
#[derive(Clone, Copy, Debug)]
enum Shape {
    Ball { centre: [f64; 3], radius: f64, velocity: [f64; 3] },
    Block { min: [f64; 3], max: [f64; 3], velocity: [f64; 3] },
}

fn pad(v: &[f64]) -> [f64; 3] {
    [v[0], v[1], v.get(2).copied().unwrap_or(0.0)]
}

fn shapes(s: &Scene) -> Vec<Shape> {
    let v = |v: &Option<Vec<f64>>| v.as_deref().map_or([0.0; 3], pad);
    let balls =
        s.fluid.ball.iter().map(|b| Shape::Ball { centre: pad(&b.centre), radius: b.radius, velocity: v(&b.velocity) });
    let blocks =
        s.fluid.block.iter().map(|b| Shape::Block { min: pad(&b.min), max: pad(&b.max), velocity: v(&b.velocity) });
    balls.chain(blocks).collect()
}

impl Shape {
    fn bounds(&self) -> ([f64; 3], [f64; 3]) {
        match *self {
            Shape::Ball { centre: c, radius: r, .. } => {
                ([c[0] - r, c[1] - r, c[2] - r], [c[0] + r, c[1] + r, c[2] + r])
            }
            Shape::Block { min, max, .. } => (min, max),
        }
    }
    fn velocity(&self) -> [f64; 3] {
        match *self {
            Shape::Ball { velocity, .. } | Shape::Block { velocity, .. } => velocity,
        }
    }
    fn contains(&self, p: [f64; 3], tol: f64) -> bool {
        match *self {
            Shape::Ball { centre: c, radius: r, .. } => {
                let d2: f64 = (0..3).map(|k| (p[k] - c[k]) * (p[k] - c[k])).sum();
                d2 <= (r + tol) * (r + tol)
            }
            Shape::Block { min, max, .. } => (0..3).all(|k| p[k] >= min[k] - tol && p[k] <= max[k] + tol),
        }
    }
}

/// The range of lattice indices along `axis` covering [lo, hi].
fn index_range(anchor: f64, s: f64, lo: f64, hi: f64) -> std::ops::RangeInclusive<i64> {
    let tol = 1e-9;
    ((lo - anchor) / s - tol).ceil() as i64..=((hi - anchor) / s + tol).floor() as i64
}

/// An upper bound on the particle count, cheap to compute before filling anything.
pub fn lattice_bound(s: &Scene) -> u64 {
    let sp = s.fluid.spacing;
    let axes = s.dimension as usize;
    shapes(s)
        .iter()
        .map(|sh| {
            let (lo, hi) = sh.bounds();
            (0..axes).map(|k| ((hi[k] - lo[k]) / sp).floor() + 1.0).product::<f64>()
        })
        .sum::<f64>()
        .min(u64::MAX as f64) as u64
}

/// The number of particles the scene starts with.
pub fn particle_count(s: &Scene) -> usize {
    lattice_points(s).len()
}

/// Lattice points inside the union of the shapes and at least half a spacing inside
/// the container, in z, y, x order; jittered by `jitter · spacing` per axis when asked.
pub fn lattice_points(s: &Scene) -> Vec<[f64; 3]> {
    fill(s).into_iter().map(|(p, _)| p).collect()
}

/// The initial velocity of each lattice point (in `lattice_points` order): that of the
/// first shape holding it, balls before blocks, as listed.
pub fn initial_velocities(s: &Scene) -> Vec<[f64; 3]> {
    let shapes = shapes(s);
    fill(s).into_iter().map(|(_, k)| shapes[k].velocity()).collect()
}

/// Whether any shape starts in motion.
pub fn starts_moving(s: &Scene) -> bool {
    shapes(s).iter().any(|sh| sh.velocity() != [0.0; 3])
}

/// The lattice points with the index of the first shape holding each.
fn fill(s: &Scene) -> Vec<([f64; 3], usize)> {
    let dim = s.dimension;
    let sp = s.fluid.spacing;
    let c = &s.container;
    let (cmin, cmax) = (pad(&c.min), pad(&c.max));
    let container = ContainerSdf::new(dim, cmin, cmax, c.corner_radius);
    let shapes = shapes(s);
    let anchor = [cmin[0] + 0.5 * sp, cmin[1] + 0.5 * sp, if dim == 3 { cmin[2] + 0.5 * sp } else { 0.0 }];
    let mut lo = [f64::INFINITY; 3];
    let mut hi = [f64::NEG_INFINITY; 3];
    for sh in &shapes {
        let (a, b) = sh.bounds();
        for k in 0..3 {
            lo[k] = lo[k].min(a[k]).max(cmin[k]);
            hi[k] = hi[k].max(b[k]).min(cmax[k]);
        }
    }
    let range = |k: usize| {
        if k == 2 && dim == 2 { 0..=0 } else { index_range(anchor[k], sp, lo[k], hi[k]) }
    };
    let tol = 1e-9 * sp;
    let mut rng = rand_pcg::Pcg64::seed_from_u64(s.fluid.seed);
    let jitter = s.fluid.jitter * sp;
    let mut out = Vec::new();
    for iz in range(2) {
        for iy in range(1) {
            for ix in range(0) {
                let p = [
                    anchor[0] + ix as f64 * sp,
                    anchor[1] + iy as f64 * sp,
                    if dim == 3 { anchor[2] + iz as f64 * sp } else { 0.0 },
                ];
                let Some(k) = shapes.iter().position(|sh| sh.contains(p, tol)) else { continue };
                if container.sdf(p) > -0.49 * sp {
                    continue;
                }
                out.push((if jitter > 0.0 { jittered(p, jitter, dim, &mut rng, &container) } else { p }, k));
            }
        }
    }
    out
}

/// `p` moved by a random offset in [−j, j] per axis, unless that would put it within a
/// hundredth of `j` of the wall.
fn jittered(p: [f64; 3], j: f64, dim: u32, rng: &mut impl Rng, container: &ContainerSdf) -> [f64; 3] {
    let mut q = p;
    for x in q.iter_mut().take(dim as usize) {
        *x += rng.random_range(-j..=j);
    }
    if container.sdf(q) > -0.01 * j { p } else { q }
}

/// The container's signed distance in f64, negative inside: the arithmetic of the
/// solver's `RoundedBox::<f64>::sdf` (docs/model.md, walls), op for op so the lattice
/// keeps the same points, written here so that the scene needs nothing from the solver
/// (tests/cpu/container.rs holds the two equal).
#[derive(Clone, Copy, Debug)]
pub struct ContainerSdf {
    dim: u32,
    centre: [f64; 3],
    /// Half extents of the inner (sharp) box, half − r.
    inner: [f64; 3],
    radius: f64,
}

impl ContainerSdf {
    /// The rounded box with outer corners `min`, `max` and edge radius `radius` (z
    /// ignored in 2D).
    pub fn new(dim: u32, min: [f64; 3], max: [f64; 3], radius: f64) -> Self {
        let centre = std::array::from_fn(|k| 0.5 * (min[k] + max[k]));
        let inner = std::array::from_fn(|k| (0.5 * (max[k] - min[k]) - radius).max(0.0));
        Self { dim, centre, inner, radius }
    }

    /// ‖max(q, 0)‖ + min(max_k q_k, 0) − r with q = |p − c| − inner.
    pub fn sdf(&self, p: [f64; 3]) -> f64 {
        let mut outside = 0.0;
        let mut max_q = f64::NEG_INFINITY;
        for ((x, c), e) in p.iter().zip(self.centre).zip(self.inner).take(self.dim as usize) {
            let qk = (x - c).abs() - e;
            let o = qk.max(0.0);
            outside += o * o;
            max_q = max_q.max(qk);
        }
        outside.sqrt() + max_q.min(0.0) - self.radius
    }
}
