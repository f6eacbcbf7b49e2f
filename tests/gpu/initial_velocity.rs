//! Initial velocities per fluid shape: they reach every backend, and bad ones are
//! rejected with the field named.

use crate::support;
use crate::support::scenes::{Raw, still};
use sphview::scene::Scene;
use sphview::scene::init;
use sphview::sim::cpu::CpuSolver;
use sphview::sim::params::Params;
use sphview::sim::solver::Solver;

/// A ball moving at `velocity` (as TOML, so that bad ones can be written too) beside a
/// block at rest, in zero gravity.
fn scene_text(velocity: &str) -> String {
    still(3)
        .set("dt", 0.0002)
        .set("container.corner_radius", 0.1)
        .set("fluid.spacing", 0.04)
        .set("fluid.rest_density", 1000.0)
        .ball(&[0.3, 0.5, 0.5], 0.1)
        .last("velocity", Raw(velocity.to_string()))
        .block(&[0.6, 0.4, 0.4], &[0.8, 0.6, 0.6])
        .set("sph.h", 0.1)
        .set("sph.eos", Raw("{ kind = \"tait\", b = 20000.0 }".to_string()))
        .text()
}

/// The ball's velocity.
const MOVING: &str = "[2.0, 0.0, -1.0]";

/// Centre of mass of the particles whose initial velocity is `v`, after `steps`.
fn com_shift(solver: &mut dyn Solver, scene: &Scene, v: [f64; 3], steps: u64) -> [f64; 3] {
    let vel = init::initial_velocities(scene);
    let pick: Vec<usize> = (0..vel.len()).filter(|&i| vel[i] == v).collect();
    assert!(!pick.is_empty());
    let com = |s: &sphview::sim::state::State| {
        let mut c = [0.0; 3];
        for &i in &pick {
            (0..3).for_each(|k| c[k] += f64::from(s.pos[i][k]) / pick.len() as f64);
        }
        c
    };
    solver.set_velocities(&vel).unwrap();
    let before = com(&solver.state().unwrap());
    solver.advance(steps).unwrap();
    let after = com(&solver.state().unwrap());
    [after[0] - before[0], after[1] - before[1], after[2] - before[2]]
}

#[test]
fn each_shape_moves_at_its_own_velocity() {
    let scene = Scene::parse(&scene_text(MOVING), "moving ball").unwrap();
    assert!(init::starts_moving(&scene));
    let params = Params::new(&scene);
    let points = init::lattice_points(&scene);
    let t = 100.0 * scene.dt;
    let mut solvers: Vec<Box<dyn Solver>> = vec![Box::new(CpuSolver::<f64>::new(params.clone(), &points))];
    if let Some(ctx) = support::gpu::context() {
        solvers.push(Box::new(sphview::gpu::GpuSolver::new(ctx, params.clone(), &points).unwrap()));
    }
    for s in &mut solvers {
        // The ball drifts at its velocity (its own pressure only spreads it about its
        // centre of mass); the block stays where it is.
        let d = com_shift(s.as_mut(), &scene, [2.0, 0.0, -1.0], 100);
        let expected = [2.0 * t, 0.0, -t];
        for k in 0..3 {
            assert!((d[k] - expected[k]).abs() < 1e-3 * t + 1e-6, "{}: {d:?} vs {expected:?}", s.describe());
        }
        let mut fresh: Box<dyn Solver> = Box::new(CpuSolver::<f64>::new(params.clone(), &points));
        let still = com_shift(fresh.as_mut(), &scene, [0.0; 3], 100);
        assert!(still.iter().all(|x| x.abs() < 1e-9), "{still:?}");
    }
}

#[test]
fn velocities_only_before_the_first_step_and_of_the_right_length() {
    let scene = Scene::parse(&scene_text(MOVING), "moving ball").unwrap();
    let points = init::lattice_points(&scene);
    let mut s = CpuSolver::<f32>::new(Params::new(&scene), &points);
    assert!(Solver::set_velocities(&mut s, &[[0.0; 3]]).is_err());
    s.step();
    assert!(Solver::set_velocities(&mut s, &vec![[0.0; 3]; points.len()]).is_err());
}

#[test]
fn a_velocity_of_the_wrong_size_names_its_field() {
    let bad = scene_text("[2.0, 0.0]");
    let e = Scene::parse(&bad, "bad.toml").unwrap_err().to_string();
    assert!(e.contains("fluid.ball[0].velocity"), "{e}");
    let nan = scene_text("[nan, 0.0, 0.0]");
    assert!(Scene::parse(&nan, "nan.toml").is_err());
}
