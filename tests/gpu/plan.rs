//! The pass plan follows the scene: features a scene does not use are left out of the
//! plan and of the shaders' specialisation.

use crate::support::scenes::shipped;
use sphview::gpu::Specialisation;
use sphview::sim::params::Params;
use sphview::sim::plan::{Features, Plan, Stage, ViscosityTerm};

fn plan(name: &str) -> (Plan, Specialisation) {
    let p = Params::new(&shipped(name));
    (Plan::of(&p), Specialisation::of(&p))
}

fn terms(plan: &Plan, stage: Stage) -> Vec<&'static str> {
    plan.passes.iter().find(|p| p.stage == stage).unwrap().terms.clone()
}

#[test]
fn every_plan_runs_the_stages_in_order() {
    for scene in ["default.toml", "dam-break-2d.toml", "thesis-3d.toml"] {
        let (p, _) = plan(scene);
        let stages: Vec<Stage> = p.passes.iter().map(|x| x.stage).collect();
        assert_eq!(stages, [Stage::Grid, Stage::Density, Stage::Forces, Stage::Integrate]);
        use sphview::sim::plan::GpuPass::*;
        assert_eq!(p.gpu_pass_sequence(), [Grid, PrefixSum, Scatter, Density, Forces, Integrate]);
        assert_eq!(p.gpu_passes(), ["grid", "prefix_sum", "scatter", "density", "forces", "integrate"]);
    }
}

#[test]
fn the_central_force_is_only_compiled_in_when_the_timeline_has_one() {
    let (with, spec) = plan("default.toml");
    assert!(with.features.central_force && with.features.friction);
    assert!(terms(&with, Stage::Forces).contains(&"central force"));
    assert!(terms(&with, Stage::Integrate).contains(&"friction"));
    let forces = sphview::gpu::forces::SHADER.text();
    assert!(spec.constants(&forces).contains(&("CENTRAL_FORCE", 1.0)));

    let (without, spec) = plan("dam-break-2d.toml");
    assert!(!without.features.central_force && !without.features.friction);
    assert!(!terms(&without, Stage::Forces).contains(&"central force"));
    assert!(!terms(&without, Stage::Integrate).contains(&"friction"));
    assert_eq!(without.features.dim, 2);
    assert!(spec.constants(&forces).contains(&("CENTRAL_FORCE", 0.0)));
    assert!(spec.constants(&forces).contains(&("DIM", 2.0)));
    let integrate = sphview::gpu::integrate::SHADER.text();
    assert!(spec.constants(&integrate).contains(&("FRICTION", 0.0)));
}

#[test]
fn viscosity_terms_follow_the_scene() {
    let base = shipped("dam-break-2d.toml");
    for (visc, term, constant) in [
        (sphview::scene::Viscosity::Laplacian { mu: 0.0 }, ViscosityTerm::None, 0.0),
        (sphview::scene::Viscosity::Laplacian { mu: 0.5 }, ViscosityTerm::Laplacian, 1.0),
        (sphview::scene::Viscosity::Monaghan { alpha: 0.05, beta: 0.0, eta2: 0.01 }, ViscosityTerm::Monaghan, 2.0),
    ] {
        let mut s = base.clone();
        s.sph.viscosity = visc;
        let p = Params::new(&s.validated("viscosity variant").unwrap());
        let plan = Plan::of(&p);
        assert_eq!(plan.features.viscosity, term);
        let forces = terms(&plan, Stage::Forces);
        assert_eq!(forces.iter().any(|t| t.contains("viscosity")), term != ViscosityTerm::None, "{forces:?}");
        let text = sphview::gpu::forces::SHADER.text();
        assert!(Specialisation::of(&p).constants(&text).contains(&("VISCOSITY", constant)));
    }
}

#[test]
fn the_bench_pair_differs_only_by_the_central_force_code() {
    use sphview::study::bench;
    let plain = bench::block(10_000).unwrap();
    let dormant = bench::block_with_dormant_central_force(10_000).unwrap();
    let n = sphview::scene::init::particle_count(&plain);
    assert!((8_000..12_000).contains(&n), "{n} particles for 10 000 asked");
    assert_eq!(n, sphview::scene::init::particle_count(&dormant));
    let (a, b) = (Specialisation::of(&Params::new(&plain)), Specialisation::of(&Params::new(&dormant)));
    let (a, b) = (a.features, b.features);
    assert!(!a.central_force && b.central_force && b.friction);
    assert_eq!(Features { central_force: false, friction: false, ..b }, a);
    // Dormant: never on during the timed steps.
    assert!(Params::new(&dormant).timeline.at(10.0).central.is_none());
}

#[test]
fn pressure_form_and_wall_terms_follow_the_scene() {
    let (product, spec) = plan("default.toml");
    assert!(product.features.symmetric_pressure && product.features.wall_density);
    assert!(terms(&product, Stage::Forces).contains(&"symmetric pressure"));
    assert!(terms(&product, Stage::Forces).contains(&"wall pressure"));
    assert!(terms(&product, Stage::Density).contains(&"wall density"));
    assert!(spec.features.symmetric_pressure && spec.features.wall_density);
    let (thesis, spec) = plan("thesis-3d.toml");
    assert!(!thesis.features.symmetric_pressure && !thesis.features.wall_density);
    assert!(terms(&thesis, Stage::Forces).contains(&"müller pressure"));
    assert!(!terms(&thesis, Stage::Density).contains(&"wall density"));
    assert!(!spec.features.symmetric_pressure && !spec.features.wall_density);
}
