//! Walls that count in the density (docs/model.md, walls): the container's share of a
//! particle's density and the matching wall pressure force, as functions of the
//! distance d to the wall only. The wall is taken locally as the plane through the
//! nearest surface point, filled with fluid at rest density beyond it, so
//!
//! - Φ(d) = ∫ W dV over the half-space beyond a plane at distance d, and
//! - Γ(d) = ∫ |∇W| x/r dV over the same half-space (x along the wall normal),
//!
//! tabulated once per scene over d ∈ [0, support] (the idea of Koschier & Bender's
//! density maps, 2017, and Bender et al.'s volume maps, 2019). The wall adds ρ0 Φ(d) to
//! the density and −c (p/ρ²) ρ0 Γ(d) n to the acceleration, n the outward normal, with
//! c = 2 (symmetric force) or 1 (Müller's): the pair force with a mirror particle of
//! the same pressure and density, summed over the continuum beyond the wall.

use crate::sim::kernels::Kernels;
use crate::sim::real::{Real, Vec3};
use std::f64::consts::PI;

/// Intervals of the tables over [0, support] (WALL_N in shaders/common.wgsl).
pub const WALL_N: usize = 64;

/// Φ and Γ at d = k · support / WALL_N, k = 0..=WALL_N (both zero at the support).
#[derive(Clone, Copy, Debug)]
pub struct WallTable<R> {
    pub phi: [R; WALL_N + 1],
    pub gamma: [R; WALL_N + 1],
    support: R,
}

/// Sub-intervals per table interval along the normal, and samples across the plane.
const SUB: usize = 16;
const ACROSS: usize = 512;

impl WallTable<f64> {
    /// The tables of a kernel set, by the midpoint rule: plane integrals A(x) across
    /// (a disc in 3D, a line in 2D), summed from the support down.
    pub fn new(k: &Kernels<f64>) -> Self {
        let s = k.support;
        let slabs = WALL_N * SUB;
        let dx = s / slabs as f64;
        let (mut phi, mut gamma) = ([0.0; WALL_N + 1], [0.0; WALL_N + 1]);
        let (mut sum_phi, mut sum_gamma) = (0.0, 0.0);
        for slab in (0..slabs).rev() {
            let x = (slab as f64 + 0.5) * dx;
            let (a_w, a_g) = plane_integrals(k, x);
            sum_phi += a_w * dx;
            sum_gamma += a_g * dx;
            if slab % SUB == 0 {
                phi[slab / SUB] = sum_phi;
                gamma[slab / SUB] = sum_gamma;
            }
        }
        Self { phi, gamma, support: s }
    }

    pub fn cast<R: Real>(&self) -> WallTable<R> {
        WallTable { phi: self.phi.map(R::c), gamma: self.gamma.map(R::c), support: R::c(self.support) }
    }

    /// Both tables interleaved (Φ₀, Γ₀, Φ₁, Γ₁, …) as f32, for the GPU.
    pub fn interleaved_f32(&self) -> Vec<[f32; 2]> {
        self.phi.iter().zip(&self.gamma).map(|(&p, &g)| [p as f32, g as f32]).collect()
    }
}

/// ∫ W and ∫ |∇W| x/r over the plane at distance x from the particle.
fn plane_integrals(k: &Kernels<f64>, x: f64) -> (f64, f64) {
    let s = k.support;
    let reach = (s * s - x * x).max(0.0).sqrt();
    let dr = reach / ACROSS as f64;
    let (mut w, mut g) = (0.0, 0.0);
    for i in 0..ACROSS {
        let rho = (i as f64 + 0.5) * dr;
        let r2 = x * x + rho * rho;
        let r = r2.sqrt();
        let grad = k.grad(Vec3::new(r, 0.0, 0.0), r).x.abs();
        // A ring of radius ρ in 3D; the two points ±ρ on a line in 2D.
        let weight = if k.dim == 3 { 2.0 * PI * rho } else { 2.0 };
        w += weight * k.density(r2) * dr;
        g += weight * grad * (x / r) * dr;
    }
    (w, g)
}

impl<R: Real> WallTable<R> {
    fn lookup(&self, table: &[R; WALL_N + 1], d: R) -> R {
        let u = d.max(R::zero()) / self.support * R::c(WALL_N as f64);
        if u >= R::c(WALL_N as f64) {
            return R::zero();
        }
        let i = u.floor();
        let t = u - i;
        let i = i.f64() as usize;
        table[i] + t * (table[i + 1] - table[i])
    }

    /// Φ(d): the wall's density per unit rest density at distance d inside.
    #[inline]
    pub fn phi(&self, d: R) -> R {
        self.lookup(&self.phi, d)
    }

    /// Γ(d): the magnitude of ∫ ∇W over the wall's half-space.
    #[inline]
    pub fn gamma(&self, d: R) -> R {
        self.lookup(&self.gamma, d)
    }
}

/// The wall pressure acceleration of a particle at distance `d` inside the wall with
/// outward normal `n`: −c (p/ρ²) ρ0 Γ(d) n.
#[inline]
pub fn wall_accel<R: Real>(t: &WallTable<R>, c: R, p: R, rho: R, rho0: R, d: R, n: Vec3<R>) -> Vec3<R> {
    n * (-(c * p / (rho * rho)) * rho0 * t.gamma(d))
}
