//! Scene variations: a scene changed in one numerical choice and validated again, so a
//! study never runs a scene the loader would reject.

use crate::scene::{Dfsph, Eos, KernelSet, SolverKind, Viscosity};
use crate::scene::{Scene, SceneError};
use crate::sim::limits;
use crate::sim::params::Params;

/// The same scene with time step `dt`.
pub fn with_dt(s: &Scene, dt: f64) -> Result<Scene, SceneError> {
    let mut v = s.clone();
    v.dt = dt;
    v.validated(&format!("{} with dt = {dt}", name(s)))
}

/// The same fluid volume at `factor` × the lattice spacing: h scales with the spacing
/// (so neighbours per particle stay the same) and an explicit particle mass with the
/// particle's volume, `factor^dim`; a given rest density stays. The new spacing must
/// divide each block's offset from the container's corner and its extent: the lattice
/// starts at the corner, so another spacing fills another volume (0.015 m fills 0.495 m
/// of a 0.5 m block), which moves the centre of mass by more than the resolution does.
pub fn with_resolution(s: &Scene, factor: f64) -> Result<Scene, SceneError> {
    let mut v = s.clone();
    v.fluid.spacing *= factor;
    v.sph.h *= factor;
    if let Some(m) = v.fluid.particle_mass.as_mut() {
        *m *= factor.powi(s.dimension as i32);
    }
    let what = format!("{} at {factor} × the spacing", name(s));
    let sp = v.fluid.spacing;
    let whole = |x: f64| ((x / sp).round() - x / sp).abs() < 1e-6;
    for b in &v.fluid.block {
        for k in 0..s.dimension as usize {
            if !(whole(b.min[k] - v.container.min[k]) && whole(b.max[k] - b.min[k])) {
                return Err(SceneError::Variant {
                    name: what,
                    field: "fluid.spacing".into(),
                    message: format!(
                        "{sp} m does not divide the block [{}, {}] along axis {k}: its lattice would fill another volume",
                        b.min[k], b.max[k]
                    ),
                });
            }
        }
    }
    v.validated(&what)
}

/// The same scene with its equation of state `factor` × as stiff (Tait's B or the
/// linear k) and dt shortened by its speed of sound's √factor, so the CFL number stays.
pub fn with_stiffness(s: &Scene, factor: f64) -> Result<Scene, SceneError> {
    let mut v = s.clone();
    v.sph.eos = match s.sph.eos {
        Some(Eos::Tait { b, gamma }) => Some(Eos::Tait { b: b * factor, gamma }),
        Some(Eos::Linear { k }) => Some(Eos::Linear { k: k * factor }),
        None => None,
    };
    v.dt = s.dt / factor.sqrt();
    v.validated(&format!("{} with the EOS × {factor}", name(s)))
}

/// The WCSPH scene's DFSPH twin (docs/model.md, incompressible solver): no equation of
/// state; a Laplacian viscosity of the same kinematic viscosity as the scene's (for
/// Monaghan's, its continuum limit α h c0 / (2 (d + 2))); both solves at `tolerance`; and
/// as its largest step the CFL step at the scene's speed bound (its v_max, else a fall
/// across the box), so the CFL rule, not the WCSPH dt, sets the step.
pub fn with_dfsph(s: &Scene, tolerance: f64) -> Result<Scene, SceneError> {
    let p = Params::new(s);
    let mut v = s.clone();
    let d = Dfsph { density_error: tolerance, divergence_error: tolerance, ..Dfsph::default() };
    v.dt = d.cfl * s.fluid.spacing / limits::speed_bound(&p);
    v.sph.solver = SolverKind::Dfsph;
    v.sph.eos = None;
    v.sph.viscosity = Viscosity::Laplacian { mu: p.rest_density * limits::kinematic_viscosity(&p) };
    v.sph.dfsph = Some(d);
    v.validated(&format!("{} with DFSPH at tolerance {tolerance}", name(s)))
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
