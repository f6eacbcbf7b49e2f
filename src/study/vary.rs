//! Scene variations: a scene changed in one numerical choice and validated again, so a
//! study never runs a scene the loader would reject.

use crate::scene::KernelSet;
use crate::scene::{Scene, SceneError};

/// The same scene with time step `dt`.
pub fn with_dt(s: &Scene, dt: f64) -> Result<Scene, SceneError> {
    let mut v = s.clone();
    v.dt = dt;
    v.validated(&format!("{} with dt = {dt}", name(s)))
}

/// The same fluid volume at `factor` × the lattice spacing: h scales with the spacing
/// (so neighbours per particle stay the same) and an explicit particle mass with the
/// particle's volume, `factor^dim`; a given rest density stays.
pub fn with_resolution(s: &Scene, factor: f64) -> Result<Scene, SceneError> {
    let mut v = s.clone();
    v.fluid.spacing *= factor;
    v.sph.h *= factor;
    if let Some(m) = v.fluid.particle_mass.as_mut() {
        *m *= factor.powi(s.dimension as i32);
    }
    v.validated(&format!("{} at {factor} × the spacing", name(s)))
}

/// The same scene with another kernel family and the same support (the B-spline's
/// support is 2h, Müller's is h), so the neighbour count stays.
pub fn with_kernel(s: &Scene, kernel: KernelSet) -> Result<Scene, SceneError> {
    let mut v = s.clone();
    v.sph.kernel = kernel;
    // The support is linear in h: the new h scales the old support to one of its own.
    v.sph.h = s.sph.kernel.support(s.sph.h) / kernel.support(1.0);
    v.validated(&format!("{} with {kernel:?} kernels", name(s)))
}

fn name(s: &Scene) -> &str {
    if s.title.is_empty() { "scene" } else { &s.title }
}
