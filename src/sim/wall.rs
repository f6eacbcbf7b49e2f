//! Walls that count in the density (docs/model.md, walls): the container's share of a
//! particle's density and the matching wall pressure force, as functions of the
//! distance d to the wall only (the idea of Koschier & Bender's density maps, 2017, and
//! Bender et al.'s volume maps, 2019). The wall is taken locally as the plane through
//! the nearest surface point, and beyond it lies the initial lattice's mirror image: rows
//! at d + (k + ½) spacing, in-plane on the lattice. Per unit of rest density,
//!
//! - Φ(d) = (m/ρ0) Σ W over that mirror lattice, and
//! - Γ(d) = (m/ρ0) Σ |∇W| x/r over it (x along the wall normal),
//!
//! tabulated once per scene over d ∈ [0, support]. So a particle of the initial lattice
//! resting on a flat wall reads its lattice neighbours' sum plus the missing half, ρ0
//! (the continuum integral ∫ W dV over the half-space is the limit of fine lattices, and
//! reads 1–2 % high at 1.3 spacings per h). The wall adds ρ0 Φ(d) to the density and
//! −2 (p/ρ²) ρ0 Γ(d) n to the acceleration (n the outward normal): the symmetric pair
//! force with mirror particles of the same pressure and density; Müller's form gives
//! factor 1.
//!
//! Along an edge the fluid misses the lattice beyond either wall, and at a corner beyond
//! any of three; the nearest wall alone under-reads there and the fluid sinks into the
//! edges. So the walls' share is also taken as the sharp box's, by inclusion–exclusion
//! over the face planes at distances d_k (k = x, y, z): Σ Φ(d_k) − Σ Φ₂(d_k, d_l) +
//! Φ₃(d_x, d_y, d_z), where Φ₂ sums the mirror lattice beyond two perpendicular walls
//! and Φ₃ beyond three (tabulated the same way, Γ₂ and Γ₃ likewise along each wall's
//! normal). For the rounded box both the nearest plane and the sharp box leave out
//! part of what lies beyond its wall (its outside holds both), so the larger of the
//! two shares is taken, with its force: the nearest plane where the rounding is wide
//! against the support, the sharp box where it is narrow (docs/model.md, walls).

use crate::sim::container::RoundedBox;
use crate::sim::kernels::Kernels;
use crate::sim::params::Params;
use crate::sim::real::{Real, Vec3};
use std::sync::Arc;

/// Intervals of the tables over [0, support] (WALL_N in shaders/common.wgsl).
pub const WALL_N: usize = 64;
/// Intervals per axis of the edge tables Φ₂, Γ₂ (EDGE_N in shaders/common.wgsl).
pub const EDGE_N: usize = 32;
/// Intervals per axis of the corner tables Φ₃, Γ₃ (CORNER_N in shaders/common.wgsl).
pub const CORNER_N: usize = 16;

/// Φ and Γ at d = k · support / WALL_N, k = 0..=WALL_N (both zero at the support), and
/// the edge and corner tables.
#[derive(Clone, Debug)]
pub struct WallTable<R> {
    pub phi: [R; WALL_N + 1],
    pub gamma: [R; WALL_N + 1],
    /// (Φ₂, Γ₂)(a, b) at index a · (EDGE_N + 1) + b: the mirror lattice beyond two
    /// perpendicular walls at distances a and b; Γ₂ along the first wall's normal.
    pub edge: Arc<[[R; 2]]>,
    /// (Φ₃, Γ₃)(a, b, c) at index (a · (CORNER_N + 1) + b) · (CORNER_N + 1) + c; Γ₃
    /// along the first wall's normal. Empty in 2D.
    pub corner: Arc<[[R; 2]]>,
    support: R,
    dim: u32,
}

impl WallTable<f64> {
    /// The tables of a scene: its kernels, lattice spacing and m/ρ0.
    pub fn of(p: &Params) -> Self {
        Self::new(&Kernels::<f64>::new(p.kernel, p.dim, p.h), p.spacing, p.mass / p.rest_density)
    }

    /// The tables of a kernel set over the mirror lattice of `spacing`, each particle
    /// standing for `volume` = m/ρ0.
    pub fn new(k: &Kernels<f64>, spacing: f64, volume: f64) -> Self {
        let s = k.support;
        let (mut phi, mut gamma) = ([0.0; WALL_N + 1], [0.0; WALL_N + 1]);
        for (idx, (phi, gamma)) in phi.iter_mut().zip(gamma.iter_mut()).enumerate() {
            [*phi, *gamma] = mirror_sum(k, spacing, volume, &[idx as f64 * s / WALL_N as f64]);
        }
        let at = |i: usize, n: usize| i as f64 * s / n as f64;
        let (e, c) = (EDGE_N + 1, CORNER_N + 1);
        let edge = (0..e * e).map(|i| mirror_sum(k, spacing, volume, &[at(i / e, EDGE_N), at(i % e, EDGE_N)]));
        let corner = (0..if k.dim == 3 { c * c * c } else { 0 }).map(|i| {
            mirror_sum(k, spacing, volume, &[at(i / (c * c), CORNER_N), at(i / c % c, CORNER_N), at(i % c, CORNER_N)])
        });
        Self { phi, gamma, edge: edge.collect(), corner: corner.collect(), support: s, dim: k.dim }
    }
}

/// (Φ, Γ) of the mirror lattice beyond the walls at distances `walls` (one to three,
/// along the first axes, Γ along the first): rows at d + (k + ½) spacing beyond each,
/// in-plane on the lattice along the axes without a wall.
fn mirror_sum(k: &Kernels<f64>, spacing: f64, volume: f64, walls: &[f64]) -> [f64; 2] {
    let s = k.support;
    let reach = (s / spacing).floor() as i64;
    // Offsets along an axis: beyond its wall, or either way along the lattice.
    let offsets = |axis: usize| -> Vec<f64> {
        match walls.get(axis) {
            Some(&d) => (0..).map(|row| d + (row as f64 + 0.5) * spacing).take_while(|&x| x < s).collect(),
            None if axis < k.dim as usize => (-reach..=reach).map(|a| a as f64 * spacing).collect(),
            None => vec![0.0],
        }
    };
    let (ox, oy, oz) = (offsets(0), offsets(1), offsets(2));
    let [mut phi, mut gamma] = [0.0; 2];
    for &x in &ox {
        for &y in &oy {
            for &z in &oz {
                let r2 = x * x + y * y + z * z;
                let r = r2.sqrt();
                phi += k.density(r2);
                gamma += k.grad(Vec3::new(r, 0.0, 0.0), r).x.abs() * x / r;
            }
        }
    }
    [phi * volume, gamma * volume]
}

impl<R: Real> WallTable<R> {
    pub fn cast<S: Real>(&self) -> WallTable<S> {
        let pairs = |t: &[[R; 2]]| t.iter().map(|p| p.map(|v| S::c(v.f64()))).collect();
        WallTable {
            phi: self.phi.map(|v| S::c(v.f64())),
            gamma: self.gamma.map(|v| S::c(v.f64())),
            edge: pairs(&self.edge),
            corner: pairs(&self.corner),
            support: S::c(self.support.f64()),
            dim: self.dim,
        }
    }

    /// All tables as f32 vec4s for the GPU (shaders/wall.wgsl), one after the other,
    /// each entry holding what one lookup needs, so that a lookup is one load per
    /// corner of its cell: (Φ, Γ, 0, 0); then the edges' (Φ₂(a, b), Γ₂(a, b), Γ₂(b, a),
    /// 0); then the corners' (Φ₃(a, b, c), Γ₃(a, b, c), Γ₃(b, a, c), Γ₃(c, a, b)).
    pub fn gpu_f32(&self) -> Vec<[f32; 4]> {
        let f = |v: R| v.f64() as f32;
        let mut out: Vec<[f32; 4]> = self.phi.iter().zip(&self.gamma).map(|(&p, &g)| [f(p), f(g), 0.0, 0.0]).collect();
        let e = EDGE_N + 1;
        for i in 0..self.edge.len() {
            let (a, b) = (i / e, i % e);
            let (ab, ba) = (self.edge[a * e + b], self.edge[b * e + a]);
            out.push([f(ab[0]), f(ab[1]), f(ba[1]), 0.0]);
        }
        let c = CORNER_N + 1;
        let at = |a: usize, b: usize, d: usize| self.corner[(a * c + b) * c + d];
        for i in 0..self.corner.len() {
            let (a, b, d) = (i / (c * c), i / c % c, i % c);
            out.push([f(at(a, b, d)[0]), f(at(a, b, d)[1]), f(at(b, a, d)[1]), f(at(d, a, b)[1])]);
        }
        out
    }
}

impl<R: Real> WallTable<R> {
    /// Where d falls among `n` intervals over [0, support]: the interval and the
    /// fraction into it; `None` at or beyond the support, where every table is zero.
    #[inline]
    fn slot(&self, d: R, n: usize) -> Option<(usize, R)> {
        let u = d.max(R::zero()) / self.support * R::c(n as f64);
        if u >= R::c(n as f64) {
            return None;
        }
        let i = u.floor();
        Some((i.f64() as usize, u - i))
    }

    fn lookup(&self, table: &[R; WALL_N + 1], d: R) -> R {
        match self.slot(d, WALL_N) {
            Some((i, t)) => table[i] + t * (table[i + 1] - table[i]),
            None => R::zero(),
        }
    }

    /// Φ(d): the wall's density per unit rest density at distance d inside.
    #[inline]
    pub fn phi(&self, d: R) -> R {
        self.lookup(&self.phi, d)
    }

    /// Γ(d): the magnitude of (m/ρ0) Σ ∇W over the wall's mirror lattice.
    #[inline]
    pub fn gamma(&self, d: R) -> R {
        self.lookup(&self.gamma, d)
    }

    /// (Φ₂, Γ₂)(a, b), bilinear in the edge table.
    pub fn edge(&self, a: R, b: R) -> [R; 2] {
        let (Some((i, s)), Some((j, t))) = (self.slot(a, EDGE_N), self.slot(b, EDGE_N)) else {
            return [R::zero(); 2];
        };
        let at = |i: usize, j: usize| self.edge[i * (EDGE_N + 1) + j];
        lerp(lerp(at(i, j), at(i, j + 1), t), lerp(at(i + 1, j), at(i + 1, j + 1), t), s)
    }

    /// (Φ₃, Γ₃)(a, b, c), trilinear in the corner table (3D only).
    pub fn corner(&self, a: R, b: R, c: R) -> [R; 2] {
        let (Some((i, s)), Some((j, t)), Some((k, u))) =
            (self.slot(a, CORNER_N), self.slot(b, CORNER_N), self.slot(c, CORNER_N))
        else {
            return [R::zero(); 2];
        };
        let n = CORNER_N + 1;
        let at = |i: usize, j: usize, k: usize| self.corner[(i * n + j) * n + k];
        let plane =
            |i: usize| lerp(lerp(at(i, j, k), at(i, j, k + 1), u), lerp(at(i, j + 1, k), at(i, j + 1, k + 1), u), t);
        lerp(plane(i), plane(i + 1), s)
    }

    /// The walls' share at `x` inside `c`: Φ and the vector Σ over the mirror lattice
    /// of (m/ρ0) |∇W| along each wall's outward normal — the larger share of the
    /// nearest plane's and the sharp box's (module comment).
    pub fn share(&self, c: &RoundedBox<R>, x: Vec3<R>) -> (R, Vec3<R>) {
        let near = -c.sdf(x);
        if near >= self.support {
            return (R::zero(), Vec3::zero());
        }
        let plane = (self.phi(near), c.normal(x) * self.gamma(near));
        let rel = (x - c.centre).to_array();
        let half = c.half.to_array();
        let axes = self.dim as usize;
        let mut d = [self.support; 3];
        for k in 0..axes {
            d[k] = half[k] - rel[k].abs();
        }
        let active = |k: usize| k < axes && d[k] < self.support;
        // Near one face only, the sharp box's share is Φ(d_k) ≤ Φ(−sdf) (−sdf ≤ d_k, Φ
        // decreases): the nearest plane's, without the edge and corner lookups.
        if (0..3).filter(|&k| active(k)).count() < 2 {
            return plane;
        }
        let (mut phi, mut g) = (R::zero(), [R::zero(); 3]);
        for k in (0..3).filter(|&k| active(k)) {
            phi = phi + self.phi(d[k]);
            g[k] = g[k] + self.gamma(d[k]);
        }
        for (k, l) in [(0, 1), (0, 2), (1, 2)] {
            if active(k) && active(l) {
                let [p, gk] = self.edge(d[k], d[l]);
                phi = phi - p;
                g[k] = g[k] - gk;
                g[l] = g[l] - self.edge(d[l], d[k])[1];
            }
        }
        if (0..3).all(active) {
            let [p, g0] = self.corner(d[0], d[1], d[2]);
            phi = phi + p;
            g[0] = g[0] + g0;
            g[1] = g[1] + self.corner(d[1], d[0], d[2])[1];
            g[2] = g[2] + self.corner(d[2], d[0], d[1])[1];
        }
        if phi > plane.0 {
            let sign = |k: usize| if rel[k] < R::zero() { -g[k] } else { g[k] };
            (phi, Vec3::new(sign(0), sign(1), sign(2)))
        } else {
            plane
        }
    }
}

/// Linear interpolation of (Φ, Γ) table entries.
#[inline]
fn lerp<R: Real>(x: [R; 2], y: [R; 2], t: R) -> [R; 2] {
    [x[0] + t * (y[0] - x[0]), x[1] + t * (y[1] - x[1])]
}

/// The wall pressure acceleration of a particle with the walls' Γ vector `gamma`
/// ([`WallTable::share`]): −c (p/ρ²) ρ0 Γ.
#[inline]
pub fn wall_accel<R: Real>(c: R, p: R, rho: R, rho0: R, gamma: Vec3<R>) -> Vec3<R> {
    gamma * (-(c * p / (rho * rho)) * rho0)
}
