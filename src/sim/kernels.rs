//! SPH smoothing kernels (docs/model.md, kernels), in 2D and 3D.
//!
//! Müller's kernels have support `h`; the cubic B-spline has smoothing length `h` and
//! support `2h`. In B-spline mode the Müller viscosity Laplacian (used when Laplacian
//! viscosity is chosen) and poly6 (used for interpolation) take the support `2h`, so
//! every kernel of a scene reaches exactly the same neighbours.
//!
//! 2D viscosity Laplacian: the exact Laplacian of the 2D viscosity kernel has a term
//! `h/(2r³)` that is singular at r → 0, so near-coincident particles would get an
//! unbounded viscous coupling and the explicit step would blow up. We use
//! `∇²W = 40/(π h⁵)(h − r)`: the same positive, decreasing `(h − r)` shape as the 3D
//! `45/(π h⁶)(h − r)`, with the constant that makes both satisfy the second-moment
//! condition `∫ r² ∇²W dV = 2·dim` — the condition under which the SPH Laplacian
//! estimate is exact for quadratic fields. The tests check that condition in 2D and 3D.

use super::real::{Real, Vec3};
use crate::scene::KernelSet;
use std::f64::consts::PI;

/// Kernel constants for one dimension, smoothing length and kernel family.
#[derive(Clone, Copy, Debug)]
pub struct Kernels<R> {
    pub set: KernelSet,
    pub dim: u32,
    /// Smoothing length h (the scene's `sph.h`).
    pub h: R,
    /// Support radius: h (Müller) or 2h (B-spline); also the grid cell side.
    pub support: R,
    support2: R,
    pub poly6_c: R,
    spiky_c: R,
    visc_c: R,
    visc_lap_c: R,
    bspline_c: R,
}

/// The kernel constants as `f64`, for `dim` ∈ {2, 3} and Müller support `s`
/// (poly6, spiky, viscosity, viscosity Laplacian).
pub fn muller_constants(dim: u32, s: f64) -> [f64; 4] {
    // Explicit products, not powi: LLVM may fold powi differently in different crates,
    // and the solver promises the same bits wherever it is compiled.
    let s2 = s * s;
    let s3 = s2 * s;
    let s5 = s3 * s2;
    let s6 = s3 * s3;
    let s8 = s6 * s2;
    if dim == 2 {
        [4.0 / (PI * s8), 10.0 / (PI * s5), 10.0 / (3.0 * PI * s2), 40.0 / (PI * s5)]
    } else {
        [315.0 / (64.0 * PI * s8 * s), 15.0 / (PI * s6), 15.0 / (2.0 * PI * s3), 45.0 / (PI * s6)]
    }
}

/// The cubic B-spline normalisation for smoothing length `h` (docs/model.md; 2D with the π).
pub fn bspline_constant(dim: u32, h: f64) -> f64 {
    match dim {
        1 => 2.0 / (3.0 * h),
        2 => 10.0 / (7.0 * PI * h * h),
        _ => 1.0 / (PI * h * h * h),
    }
}

impl<R: Real> Kernels<R> {
    pub fn new(set: KernelSet, dim: u32, h: f64) -> Self {
        let support = set.support(h);
        let [p6, sp, vi, vl] = muller_constants(dim, support);
        Self {
            set,
            dim,
            h: R::c(h),
            support: R::c(support),
            support2: R::c(support * support),
            poly6_c: R::c(p6),
            spiky_c: R::c(sp),
            visc_c: R::c(vi),
            visc_lap_c: R::c(vl),
            bspline_c: R::c(bspline_constant(dim, h)),
        }
    }

    /// The density kernel of the set, from the squared distance.
    #[inline]
    pub fn density(&self, r2: R) -> R {
        match self.set {
            KernelSet::Muller => self.poly6(r2),
            KernelSet::Bspline => self.bspline(r2.sqrt()),
        }
    }

    /// The pressure-gradient kernel of the set, at offset `d = r_i − r_j`, `r = |d|`.
    #[inline]
    pub fn grad(&self, d: Vec3<R>, r: R) -> Vec3<R> {
        match self.set {
            KernelSet::Muller => self.spiky_grad(d, r),
            KernelSet::Bspline => self.bspline_grad(d, r),
        }
    }

    /// poly6: C (s² − r²)³.
    #[inline]
    pub fn poly6(&self, r2: R) -> R {
        // Branch-free so the neighbour loop vectorises: d = 0 outside the support (a
        // select, not `max`, which would add NaN handling; NaN gives 0 either way).
        let d = self.support2 - r2;
        let d = if d > R::zero() { d } else { R::zero() };
        self.poly6_c * d * d * d
    }

    /// ∇ poly6 at offset `d` (used by the colour field's normal).
    #[inline]
    pub fn poly6_grad(&self, d: Vec3<R>, r2: R) -> Vec3<R> {
        if r2 >= self.support2 {
            return Vec3::zero();
        }
        let w = self.support2 - r2;
        d * (R::c(-6.0) * self.poly6_c * w * w)
    }

    /// spiky: C (s − r)³.
    #[inline]
    pub fn spiky(&self, r: R) -> R {
        if r >= self.support {
            return R::zero();
        }
        let d = self.support - r;
        self.spiky_c * d * d * d
    }

    /// ∇ spiky = −3C (s − r)² r̂; zero at r = 0 where r̂ is undefined.
    #[inline]
    pub fn spiky_grad(&self, d: Vec3<R>, r: R) -> Vec3<R> {
        if r >= self.support || r <= R::zero() {
            return Vec3::zero();
        }
        d * self.spiky_grad_factor(r)
    }

    /// g(r) with ∇ spiky = d g(r) for 0 < r < s; zero elsewhere, without a branch, so
    /// that the forces stage's lanes vectorise.
    #[inline(always)]
    pub fn spiky_grad_factor(&self, r: R) -> R {
        let w = self.support - r;
        let g = R::c(-3.0) * self.spiky_c * w * w / r;
        if r < self.support && r > R::zero() { g } else { R::zero() }
    }

    /// The viscosity kernel C(−r³/(2s³) + r²/s² + s/(2r) − 1) (only its Laplacian is
    /// used by the solver; the kernel itself is here to be tested).
    pub fn viscosity(&self, r: R) -> R {
        if r >= self.support || r <= R::zero() {
            return R::zero();
        }
        let s = self.support;
        let two = R::c(2.0);
        self.visc_c * (-(r * r * r) / (two * s * s * s) + r * r / (s * s) + s / (two * r) - R::one())
    }

    /// ∇² of the viscosity kernel, L (s − r) (see the module note for 2D).
    #[inline]
    pub fn visc_laplacian(&self, r: R) -> R {
        let l = self.visc_lap_c * (self.support - r);
        if r < self.support { l } else { R::zero() }
    }

    /// Cubic B-spline W(r, h), support 2h.
    #[inline]
    pub fn bspline(&self, r: R) -> R {
        let q = r / self.h;
        let c = self.bspline_c;
        // Both pieces, then selects: branch-free, so the neighbour loops vectorise (with
        // branches the density scan ran one candidate at a time).
        let inner = c * (R::one() - R::c(1.5) * q * q + R::c(0.75) * q * q * q);
        let t = R::c(2.0) - q;
        let outer = c * R::c(0.25) * t * t * t;
        let w = if q < R::one() { inner } else { outer };
        if q < R::c(2.0) { w } else { R::zero() }
    }

    /// ∇ of the cubic B-spline at offset `d`, `r = |d|`; zero at r = 0.
    #[inline]
    pub fn bspline_grad(&self, d: Vec3<R>, r: R) -> Vec3<R> {
        d * self.bspline_grad_factor(r)
    }

    /// g(r) with ∇W = d g(r) for the cubic B-spline, 0 < r < 2h; zero elsewhere,
    /// without a branch (as [`Kernels::spiky_grad_factor`]).
    #[inline(always)]
    pub fn bspline_grad_factor(&self, r: R) -> R {
        let q = r / self.h;
        let c = self.bspline_c;
        let inner = c * (R::c(-3.0) * q + R::c(2.25) * q * q);
        let t = R::c(2.0) - q;
        let outer = c * R::c(-0.75) * t * t;
        let dwdq = if q < R::one() { inner } else { outer };
        let g = dwdq / (self.h * r);
        if q < R::c(2.0) && r > R::zero() { g } else { R::zero() }
    }
}

/// A kernel set's g(r), ∇W = d g(r), as a value the neighbour loops are generic over
/// (the set chosen once, outside them: `forces`, DFSPH's `factor`).
pub trait GradFactor<R>: Copy {
    fn at(&self, r: R) -> R;
}

#[derive(Clone, Copy)]
pub struct SpikyGrad<R>(pub Kernels<R>);

impl<R: Real> GradFactor<R> for SpikyGrad<R> {
    #[inline(always)]
    fn at(&self, r: R) -> R {
        self.0.spiky_grad_factor(r)
    }
}

#[derive(Clone, Copy)]
pub struct BsplineGrad<R>(pub Kernels<R>);

impl<R: Real> GradFactor<R> for BsplineGrad<R> {
    #[inline(always)]
    fn at(&self, r: R) -> R {
        self.0.bspline_grad_factor(r)
    }
}

/// Σ W over an infinite lattice of the given spacing, centred on a lattice point:
/// the SPH density per unit mass of a particle deep inside the initial fluid.
pub fn lattice_kernel_sum(kernels: &Kernels<f64>, spacing: f64) -> f64 {
    lattice_r2(kernels.dim, kernels.support, spacing).map(|r2| kernels.density(r2)).sum()
}

/// The neighbours of a particle deep inside the initial lattice: the lattice points
/// within the support, itself excluded.
pub fn lattice_neighbours<R: Real>(kernels: &Kernels<R>, spacing: f64) -> usize {
    let s = kernels.support.f64();
    lattice_r2(kernels.dim, s, spacing).filter(|&r2| r2 < s * s && r2 > 0.0).count()
}

/// r² of the lattice points within a cube of half side `support` around a lattice
/// point (itself included), in a fixed order: z, then y, then x.
fn lattice_r2(dim: u32, support: f64, spacing: f64) -> impl Iterator<Item = f64> {
    let reach = (support / spacing).ceil() as i64;
    let zr = if dim == 3 { reach } else { 0 };
    (-zr..=zr).flat_map(move |k| {
        (-reach..=reach)
            .flat_map(move |j| (-reach..=reach).map(move |i| ((i * i + j * j + k * k) as f64) * spacing * spacing))
    })
}
