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

use crate::sim::kernels::Kernels;
use crate::sim::params::Params;
use crate::sim::real::{Real, Vec3};

/// Intervals of the tables over [0, support] (WALL_N in shaders/common.wgsl).
pub const WALL_N: usize = 64;

/// Φ and Γ at d = k · support / WALL_N, k = 0..=WALL_N (both zero at the support).
#[derive(Clone, Copy, Debug)]
pub struct WallTable<R> {
    pub phi: [R; WALL_N + 1],
    pub gamma: [R; WALL_N + 1],
    support: R,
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
        let reach = (s / spacing).floor() as i64;
        let across = if k.dim == 3 { reach } else { 0 };
        let (mut phi, mut gamma) = ([0.0; WALL_N + 1], [0.0; WALL_N + 1]);
        for (idx, (phi, gamma)) in phi.iter_mut().zip(gamma.iter_mut()).enumerate() {
            let d = idx as f64 * s / WALL_N as f64;
            let mut row = 0;
            loop {
                let x = d + (row as f64 + 0.5) * spacing;
                if x >= s {
                    break;
                }
                for a in -reach..=reach {
                    for b in -across..=across {
                        let r2 = x * x + ((a * a + b * b) as f64) * spacing * spacing;
                        let r = r2.sqrt();
                        *phi += k.density(r2);
                        *gamma += k.grad(Vec3::new(r, 0.0, 0.0), r).x.abs() * x / r;
                    }
                }
                row += 1;
            }
            *phi *= volume;
            *gamma *= volume;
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

    /// Γ(d): the magnitude of (m/ρ0) Σ ∇W over the wall's mirror lattice.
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
