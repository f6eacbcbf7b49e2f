//! Scaling a scene to another particle count while keeping its fluid: the spacing and
//! h grow by a factor s, so the same volume holds about 1/s^d as many particles, each
//! s^d times heavier (docs/viewer.md, "Watchable on every machine"). Unlike the error
//! study's `with_resolution`, which changes the resolution alone, this keeps the
//! scene's dynamics too (dt, forces, friction, viscosity).

use super::{Scene, SceneError, Viscosity, init};

impl Scene {
    /// The scene at `s` times its spacing and smoothing length (s > 0). Kept: the rest
    /// density (so the mass follows the lattice; a given particle mass is scaled by
    /// s^d), the central force's acceleration F/m (F scaled by s^d), the CFL number
    /// (dt scaled by s), the per-second friction (1 − μ_f raised to the power s, per step) and the
    /// Laplacian viscosity's equivalent Monaghan α (μ scaled by s, as ν ∝ α c h).
    pub fn coarsened(&self, s: f64) -> Result<Scene, SceneError> {
        let name = format!("{} at {s:.3}× spacing", if self.title.is_empty() { "scene" } else { &self.title });
        if !(s.is_finite() && s > 0.0) {
            let message = format!("the scale factor must be > 0, got {s}");
            return Err(SceneError::Variant { name, field: "fluid.spacing".into(), message });
        }
        let mass_ratio = s.powi(self.dimension as i32);
        let mut c = self.clone();
        c.title = name.clone();
        c.fluid.spacing *= s;
        c.sph.h *= s;
        c.dt *= s;
        c.fluid.particle_mass = c.fluid.particle_mass.map(|m| m * mass_ratio);
        if let Viscosity::Laplacian { mu } = &mut c.sph.viscosity {
            *mu *= s;
        }
        for f in &mut c.timeline.central_force {
            f.force *= mass_ratio;
            // 1 − (1 − μ)^s, without the cancellation for small μ.
            f.friction = -(s * (-f.friction).ln_1p()).exp_m1();
        }
        c.dt = c.dt.min(c.duration);
        c.validated(&name)
    }

    /// The scene coarsened (or refined) to about `n` particles: the factor from the
    /// lattice count, corrected a few times for the lattice's rounding; the closest kept.
    pub fn with_particles(&self, n: usize) -> Result<Scene, SceneError> {
        let want = n.max(1) as f64;
        let dim = f64::from(self.dimension);
        let n0 = init::particle_count(self).max(1) as f64;
        let mut s = (n0 / want).powf(1.0 / dim);
        let mut best: Option<(f64, Scene)> = None;
        for _ in 0..4 {
            let c = self.coarsened(s)?;
            let got = init::particle_count(&c).max(1) as f64;
            let miss = (got / want).ln().abs();
            if best.as_ref().is_none_or(|(m, _)| miss < *m) {
                best = Some((miss, c));
            }
            s *= (got / want).powf(1.0 / dim);
        }
        Ok(best.expect("four tries").1)
    }
}

impl Scene {
    /// The scene as TOML that [`Scene::parse`] reads back to the same scene (for a
    /// scaled scene, whose file does not exist, stored with a run).
    pub fn to_toml(&self) -> String {
        toml::to_string(self).expect("a scene serialises: every field is a number, string or table")
    }
}
