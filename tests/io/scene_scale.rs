//! Scaling a scene to another particle count keeps its fluid (src/scene/scale.rs).

use sphview::scene::init;
use sphview::scene::{Scene, Viscosity};
use sphview::sim::params::Params;

#[test]
fn coarsened_default_keeps_volume_mass_and_accelerations() {
    let full = Scene::builtin_default();
    let n_full = init::particle_count(&full);
    let coarse = full.with_particles(n_full / 8).expect("valid");
    let n = init::particle_count(&coarse);
    assert!((n as f64) > 0.7 * n_full as f64 / 8.0 && (n as f64) < 1.4 * n_full as f64 / 8.0, "{n} particles");
    let s = coarse.fluid.spacing / full.fluid.spacing;
    assert!((coarse.sph.h / full.sph.h - s).abs() < 1e-12);
    assert!((coarse.dt / full.dt - s).abs() < 1e-12);
    let (pf, pc) = (Params::new(&full), Params::new(&coarse));
    // The same fluid mass in the same volume.
    let mass = |p: &Params, n: usize| p.mass * n as f64;
    let rel = (mass(&pc, n) / mass(&pf, n_full) - 1.0).abs();
    assert!(rel < 0.15, "total mass {} vs {}", mass(&pc, n), mass(&pf, n_full));
    assert_eq!(pc.rest_density, pf.rest_density);
    let (cf, cc) = (pf.timeline.central_forces()[0], pc.timeline.central_forces()[0]);
    assert!((cc.accel / cf.accel - 1.0).abs() < 1e-9, "F/m kept: {} vs {}", cc.accel, cf.accel);
    // Friction per second: (1 − μ)^(1/dt) the same.
    let per_second = |mu: f64, dt: f64| (1.0 - mu).powf(1.0 / dt);
    let (a, b) = (per_second(cf.friction, pf.dt), per_second(cc.friction, pc.dt));
    assert!((a / b - 1.0).abs() < 1e-9, "{a} vs {b}");
    if let (Viscosity::Laplacian { mu: m0 }, Viscosity::Laplacian { mu: m1 }) =
        (&full.sph.viscosity, &coarse.sph.viscosity)
    {
        assert!((m1 / m0 - s).abs() < 1e-12);
    }
}

#[test]
fn scaled_scene_round_trips_through_toml() {
    let coarse = Scene::builtin_default().with_particles(1000).expect("valid");
    let back = Scene::parse(&coarse.to_toml(), "round trip").expect("parses");
    assert_eq!(init::particle_count(&back), init::particle_count(&coarse));
    assert_eq!(back.to_toml(), coarse.to_toml());
}

#[test]
fn bad_factors_are_errors() {
    let s = Scene::builtin_default();
    for f in [0.0, -1.0, f64::NAN, f64::INFINITY] {
        assert!(s.coarsened(f).is_err(), "factor {f}");
    }
    // Factor 1 changes nothing (but the title), the friction to rounding.
    let same = s.coarsened(1.0).expect("valid");
    let (f0, f1) = (s.timeline.central_force[0].friction, same.timeline.central_force[0].friction);
    assert!((f1 / f0 - 1.0).abs() < 1e-12, "{f0} vs {f1}");
    assert_eq!((same.fluid.spacing, same.sph.h, same.dt), (s.fluid.spacing, s.sph.h, s.dt));
    assert_eq!(init::particle_count(&same), init::particle_count(&s));
}
