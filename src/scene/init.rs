//! The initial particles: fluid shapes filled on a regular lattice, optionally jittered.
//!
//! One lattice for the whole scene, anchored half a spacing inside the container's
//! lower corner, so a block that starts at a wall gets its first layer s/2 from it and
//! overlapping shapes never put two particles at one place. Each shape is filled over
//! its own box (shapes far apart cost their own sites, not their union's box) and a site
//! two shapes hold is counted once, for the first.
//!
//! The scene's own: validation counts these points and scaling aims at a count of them,
//! so they live below the solver, which starts from them.

use super::Scene;
use rand::{Rng, SeedableRng};
use std::ops::ControlFlow;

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

/// An upper bound on the particle count, cheap to compute before filling anything: the
/// lattice sites of every shape's own box (an overlap counts once per shape).
pub fn lattice_bound(s: &Scene) -> u64 {
    let lattice = Lattice::new(s);
    lattice.shapes.iter().map(|sh| lattice.sites(sh)).sum::<f64>().min(u64::MAX as f64) as u64
}

/// The number of particles the scene starts with, counted without making them.
pub fn particle_count(s: &Scene) -> usize {
    count_up_to(s, u64::MAX) as usize
}

/// The particle count, or the first count over `most` (the filling stops there).
pub fn count_up_to(s: &Scene, most: u64) -> u64 {
    let mut n = 0u64;
    Lattice::new(s).visit(|_, _, _| {
        n += 1;
        if n > most { ControlFlow::Break(()) } else { ControlFlow::Continue(()) }
    });
    n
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

/// The scene's one lattice, its shapes and its container.
struct Lattice {
    dim: u32,
    spacing: f64,
    anchor: [f64; 3],
    bounds: ([f64; 3], [f64; 3]),
    container: ContainerSdf,
    shapes: Vec<Shape>,
}

impl Lattice {
    fn new(s: &Scene) -> Self {
        let (dim, sp, c) = (s.dimension, s.fluid.spacing, &s.container);
        let (cmin, cmax) = (pad(&c.min), pad(&c.max));
        Self {
            dim,
            spacing: sp,
            anchor: [cmin[0] + 0.5 * sp, cmin[1] + 0.5 * sp, if dim == 3 { cmin[2] + 0.5 * sp } else { 0.0 }],
            bounds: (cmin, cmax),
            container: ContainerSdf::new(dim, cmin, cmax, c.corner_radius),
            shapes: shapes(s),
        }
    }

    /// The index ranges of a shape's box, within the container's.
    fn ranges(&self, sh: &Shape) -> [std::ops::RangeInclusive<i64>; 3] {
        let (a, b) = sh.bounds();
        let (cmin, cmax) = self.bounds;
        std::array::from_fn(|k| {
            if k == 2 && self.dim == 2 {
                0..=0
            } else {
                index_range(self.anchor[k], self.spacing, a[k].max(cmin[k]), b[k].min(cmax[k]))
            }
        })
    }

    /// The sites of a shape's box (what filling it costs).
    fn sites(&self, sh: &Shape) -> f64 {
        self.ranges(sh).iter().map(|r| (r.end() - r.start() + 1).max(0) as f64).product()
    }

    /// Calls `f(site, point, shape)` for each lattice point of the fluid, once, with the
    /// first shape holding it, walking each shape's own box (so the cost is the shapes'
    /// sites, not their union's bounding box): shape by shape, z, y, x within each.
    fn visit(&self, mut f: impl FnMut([i64; 3], [f64; 3], usize) -> ControlFlow<()>) {
        let sp = self.spacing;
        let tol = 1e-9 * sp;
        for (k, sh) in self.shapes.iter().enumerate() {
            let [rx, ry, rz] = self.ranges(sh);
            for iz in rz {
                for iy in ry.clone() {
                    for ix in rx.clone() {
                        let p = [
                            self.anchor[0] + ix as f64 * sp,
                            self.anchor[1] + iy as f64 * sp,
                            if self.dim == 3 { self.anchor[2] + iz as f64 * sp } else { 0.0 },
                        ];
                        // A site an earlier shape holds is that shape's particle.
                        if !sh.contains(p, tol) || self.shapes[..k].iter().any(|e| e.contains(p, tol)) {
                            continue;
                        }
                        if self.container.sdf(p) > -0.49 * sp {
                            continue;
                        }
                        if f([iz, iy, ix], p, k).is_break() {
                            return;
                        }
                    }
                }
            }
        }
    }
}

/// The lattice points with the index of the first shape holding each, in z, y, x order
/// over the whole lattice, jittered in that order.
fn fill(s: &Scene) -> Vec<([f64; 3], usize)> {
    let lattice = Lattice::new(s);
    let mut sites = Vec::new();
    lattice.visit(|site, p, k| {
        sites.push((site, p, k));
        ControlFlow::Continue(())
    });
    sites.sort_unstable_by_key(|&(site, _, _)| site);
    let mut rng = rand_pcg::Pcg64::seed_from_u64(s.fluid.seed);
    let jitter = s.fluid.jitter * s.fluid.spacing;
    sites
        .into_iter()
        .map(|(_, p, k)| {
            (if jitter > 0.0 { jittered(p, jitter, lattice.dim, &mut rng, &lattice.container) } else { p }, k)
        })
        .collect()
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
