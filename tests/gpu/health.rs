//! The health check: its bounds and rules, its physics rules' thresholds, the CPU
//! summary, and the GPU `health` reduction against its CPU twin `Summary::of` on the
//! same particles.

use crate::support;
use sphview::gpu::GpuSolver;
use sphview::scene::Scene;
use sphview::scene::init;
use sphview::sim::cpu::CpuSolver;
use sphview::sim::health::energy::{EosEnergy, lowest_potential};
use sphview::sim::health::rules::{
    CAPPED_STEPS, CFL_FACTOR, CFL_TIME, CLAMP_SHARE, CLAMP_TIME, ENERGY_GROWTH, Rule, Rules,
};
use sphview::sim::health::{ENERGY_FACTOR, Health, HealthError, SPEED_FACTOR, Sample, Summary};
use sphview::sim::limits::smoothing_length;
use sphview::sim::params::Params;
use sphview::sim::real::Vec3;
use sphview::sim::solver::Solver;

fn block() -> (Params, Vec<[f64; 3]>) {
    let scene: Scene = support::gpu::block_scene(3, "muller", "{ kind = \"laplacian\", mu = 0.01 }", false, true);
    (Params::new(&scene), init::lattice_points(&scene))
}

#[test]
fn the_bounds_follow_from_the_scene() {
    let (p, points) = block();
    let h = Health::new(&p, points.len());
    // Unit box (L = 1), g = 9.81, c0 = 20 (k = 400), v_max = 10.
    let expected = p.speed_of_sound.max(10.0).max((2.0 * 9.81f64).sqrt());
    assert!((h.max_speed - SPEED_FACTOR * expected).abs() < 1e-9 * h.max_speed, "{h:?}");
    let m = p.mass * points.len() as f64;
    let e = m * (ENERGY_FACTOR * 9.81 + 0.5 * p.speed_of_sound.powi(2));
    assert!((h.max_kinetic_energy - e).abs() < 1e-9 * e, "{h:?}");
}

#[test]
fn the_rules_apply_in_order_and_name_the_particle() {
    let (p, points) = block();
    let h = Health::new(&p, points.len());
    let ok = Summary { step: 7, time: 0.5, particles: 10, max_speed: 1.0, kinetic_energy: 1.0, ..Default::default() };
    assert_eq!(h.check(&ok), Ok(()));
    let fast = Summary { max_speed: 2.0 * h.max_speed, fastest: 3, ..ok };
    assert!(matches!(h.check(&fast), Err(HealthError::Speed { step: 7, particle: 3, .. })));
    let hot = Summary { kinetic_energy: 2.0 * h.max_kinetic_energy, ..ok };
    assert!(matches!(h.check(&hot), Err(HealthError::Energy { .. })));
    let out = Summary { outside: 2, first_outside: 4, ..fast };
    assert!(matches!(h.check(&out), Err(HealthError::Outside { particle: 4, count: 2, .. })));
    let nan = Summary { non_finite: 1, first_non_finite: 9, ..out };
    let e = h.check(&nan).unwrap_err();
    assert!(matches!(e, HealthError::NonFinite { particle: 9, .. }));
    assert_eq!(e.to_string(), "step 7, t = 0.500000 s: particle 9 is not finite (1 non-finite particles)");
    let inf = Summary { max_speed: f64::INFINITY, ..ok };
    assert!(h.check(&inf).is_err());
}

#[test]
fn the_cpu_summary_finds_the_first_offender_by_id() {
    let (p, _) = block();
    let pos: Vec<Vec3<f32>> =
        [[0.5, 0.5, 0.5], [f32::NAN, 0.5, 0.5], [2.0, 0.5, 0.5], [0.5, 1.5, 0.5], [0.4, 0.4, 0.4]]
            .map(Vec3::from_array)
            .to_vec();
    let vel: Vec<Vec3<f32>> =
        [[0.0, 1.0, 0.0], [0.0; 3], [0.0; 3], [3.0, 0.0, 4.0], [0.0, 0.0, -5.0]].map(Vec3::from_array).to_vec();
    // Stored out of id order, as the solvers hold them.
    let id = [40, 30, 20, 10, 5];
    let density = [p.rest_density as f32, 0.0, 0.0, 1.01 * p.rest_density as f32, 0.9 * p.rest_density as f32];
    let g = [0.0, -9.81, 0.0];
    let s = Summary::of(&p, 3, 0.25, g, Sample { pos: &pos, vel: &vel, density: &density, id: &id }, 0.0);
    assert_eq!((s.non_finite, s.first_non_finite, s.outside, s.first_outside), (1, 30, 2, 10));
    // Speed 5 twice: the lower id wins.
    assert_eq!((s.max_speed, s.fastest), (5.0, 5));
    assert!((s.kinetic_energy - 0.5 * p.mass * (1.0 + 25.0 + 25.0)).abs() < 1e-9 * s.kinetic_energy);
    // Heights from the container's centre (y = 0.5) of the finite particles.
    let heights = [0.0, 0.0, 1.0, -0.1f64];
    let pe = p.mass * 9.81 * heights.iter().sum::<f64>();
    assert!((s.potential_energy - pe).abs() < 1e-6 * pe.abs(), "{} vs {pe}", s.potential_energy);
    let e = EosEnergy::of(&p);
    let u: f64 = [1.0, 0.0, 1.01, 0.9].iter().map(|&x| p.mass * e.at(x * p.rest_density)).sum();
    assert!(u > 0.0 && (s.internal_energy - u).abs() < 1e-4 * u, "{} vs {u}", s.internal_energy);
}

/// The GPU summary and the CPU twin over the GPU's own particles (by id).
fn assert_twins(gpu: &mut GpuSolver, p: &Params) {
    let g = gpu.health().expect("gpu health");
    let f = gpu.fields().expect("readback");
    let v = |a: &[[f32; 3]]| -> Vec<Vec3<f32>> { a.iter().map(|&x| Vec3::from_array(x)).collect() };
    let ids: Vec<u32> = (0..f.pos.len() as u32).collect();
    let (pos, vel) = (v(&f.pos), v(&f.vel));
    let at = Sample { pos: &pos, vel: &vel, density: &f.density, id: &ids };
    let c = Summary::of(p, gpu.steps(), gpu.time(), gpu.environment().gravity, at, 0.0);
    assert_eq!(
        (g.particles, g.non_finite, g.first_non_finite, g.outside, g.first_outside, g.fastest, g.at_cap),
        (c.particles, c.non_finite, c.first_non_finite, c.outside, c.first_outside, c.fastest, c.at_cap),
        "gpu {g:?}\ncpu {c:?}"
    );
    // Bounds: max |v|² is one f32 product either way (1e-6); Σ|v|² sums in f32 on the
    // GPU, in f64 on the CPU: ~√n ulps relative (1e-4 leaves room).
    assert!((g.max_speed - c.max_speed).abs() <= 1e-6 * c.max_speed, "{} vs {}", g.max_speed, c.max_speed);
    assert!(
        (g.kinetic_energy - c.kinetic_energy).abs() <= 1e-4 * c.kinetic_energy,
        "{} vs {}",
        g.kinetic_energy,
        c.kinetic_energy
    );
    // The potential energy sums heights of either sign in f32: 1e-4 of Σ m |g·(x − c)|.
    let scale: f64 = pos.iter().map(|x| p.mass * 9.81 * (f64::from(x.y) - 0.5).abs()).sum();
    assert!((g.potential_energy - c.potential_energy).abs() <= 1e-4 * scale, "{g:?}\n{c:?}");
    // e(ρ) in f32 cancels near ρ0 (≈ 1e-7 of B/ρ0 per particle).
    let b_over_rho0 = p.speed_of_sound.powi(2);
    let u_tol = 1e-3 * c.internal_energy + 1e-6 * p.mass * b_over_rho0 * pos.len() as f64;
    assert!((g.internal_energy - c.internal_energy).abs() <= u_tol, "{g:?}\n{c:?}");
    let h = Health::new(p, f.pos.len());
    assert_eq!(h.check(&g).is_ok(), h.check(&c).is_ok());
}

#[test]
fn the_gpu_health_log_holds_every_step_across_its_reads() {
    let Some(ctx) = support::gpu::context() else { return };
    let (p, points) = block();
    let mut gpu = GpuSolver::new(ctx, p.clone(), &points).expect("gpu solver");
    // More steps than the log's slots: read back in blocks on the way.
    let n = u64::from(sphview::gpu::health::SLOTS) + 76;
    gpu.advance(n).expect("steps");
    let (log, full) = gpu.health_log().unwrap();
    assert!(!full);
    assert_eq!(log.iter().map(|s| s.step).collect::<Vec<_>>(), (1..=n).collect::<Vec<_>>());
    assert!(log.iter().all(|s| (s.time - s.step as f64 * p.dt).abs() < 1e-12));
    // The last is the state now, as the twin computes it; a block taken leaves none.
    let (last, now) = (log[log.len() - 1], gpu.health().unwrap());
    assert_eq!((last.at_cap, last.fastest, last.kinetic_energy), (now.at_cap, now.fastest, now.kinetic_energy));
    assert!(log[0].internal_energy > 0.0 && log.iter().all(|s| s.kinetic_energy.is_finite()));
    assert_twins(&mut gpu, &p);
    assert!(gpu.health_log().unwrap().0.is_empty());
}

#[test]
fn gpu_health_matches_its_cpu_twin_while_the_fluid_moves() {
    let Some(ctx) = support::gpu::context() else { return };
    let (p, points) = block();
    let mut gpu = GpuSolver::new(ctx, p.clone(), &points).expect("gpu solver");
    gpu.advance(60).expect("steps");
    assert_twins(&mut gpu, &p);
    let s = gpu.health().unwrap();
    assert!(s.max_speed > 0.1 && s.non_finite == 0 && s.outside == 0, "{s:?}");
}

#[test]
fn gpu_health_finds_non_finite_and_outside_particles() {
    let Some(ctx) = support::gpu::context() else { return };
    let (p, mut points) = block();
    points[1000] = [f64::NAN, 0.5, 0.5];
    points[7] = [0.5, f64::INFINITY, 0.5];
    points[2000] = [1.5, 0.5, 0.5];
    points[300] = [0.5, 0.5, -0.2];
    let mut gpu = GpuSolver::new(ctx, p.clone(), &points).expect("gpu solver");
    assert_twins(&mut gpu, &p);
    let s = gpu.health().unwrap();
    assert_eq!((s.non_finite, s.first_non_finite, s.outside, s.first_outside), (2, 7, 2, 300));
    let e = Health::new(&p, points.len()).check(&s).unwrap_err();
    assert!(e.to_string().starts_with("step 0, t = 0.000000 s: particle 7 is not finite"), "{e}");
}

#[test]
fn the_cpu_solvers_summary_agrees_with_the_stored_state() {
    let (p, points) = block();
    let mut cpu = CpuSolver::<f32>::new(p.clone(), &points);
    cpu.advance(20).unwrap();
    let live = Solver::health(&mut cpu).unwrap();
    let stored = Summary::of_state(&p, &cpu.state());
    assert_eq!((live.non_finite, live.outside, live.fastest), (stored.non_finite, stored.outside, stored.fastest));
    assert!((live.max_speed - stored.max_speed).abs() <= 1e-6 * live.max_speed);
    assert!((live.kinetic_energy - stored.kinetic_energy).abs() <= 1e-9 * live.kinetic_energy);
}

fn at(step: u64, time: f64, at_cap: u32, max_speed: f64) -> Summary {
    Summary { step, time, particles: 100, at_cap, max_speed, ..Default::default() }
}

#[test]
fn the_clamp_rule_fires_past_its_share_for_longer_than_its_time() {
    let (p, _) = block();
    let mut r = Rules::new(&p);
    assert!(r.cfl_number(0.0) < CFL_FACTOR, "the block meets its CFL bound at rest");
    let over = (CLAMP_SHARE * 100.0) as u32 + 1;
    // At the share (not over it), however long: nothing.
    assert_eq!(r.observe(&at(0, 0.0, over - 1, 0.0)), None);
    assert_eq!(r.observe(&at(900, 0.9, over - 1, 0.0)), None);
    // Over it from step 1000: for just under the time, nothing; past it, the rule,
    // named where the stretch began; once.
    assert_eq!(r.observe(&at(1000, 1.0, over, 0.0)), None);
    assert_eq!(r.observe(&at(1045, 1.0 + 0.99 * CLAMP_TIME, over, 0.0)), None);
    let e = r.observe(&at(1060, 1.0 + 1.2 * CLAMP_TIME, over, 0.0)).expect("the clamp rule");
    assert!(matches!(e, HealthError::Unphysical { rule: Rule::Clamp, step: 1000, .. }), "{e:?}");
    assert!(
        e.to_string().starts_with(
            "step 1000, t = 1.000000 s: rule `v-max-clamp` broken (more than 5 % of the particles at |v| ≥ 0.999 \
             v_max for more than 0.05 s): 6.0 % of the particles at the cap (10 m/s) at t = 1.060000 s"
        ),
        "{e}"
    );
    assert_eq!(r.observe(&at(1100, 1.1, over, 0.0)), None);
    // A stretch that heals starts again; without v_max the rule does not apply.
    let mut r = Rules::new(&p);
    assert_eq!(r.observe(&at(0, 0.0, 50, 0.0)), None);
    assert_eq!(r.observe(&at(30, 0.03, 0, 0.0)), None);
    assert_eq!(r.observe(&at(40, 0.04, 50, 0.0)), None);
    assert_eq!(r.observe(&at(80, 0.08, 50, 0.0)), None);
    assert!(matches!(r.observe(&at(100, 0.1, 50, 0.0)), Some(HealthError::Unphysical { step: 40, .. })));
    let mut r = Rules::new(&Params { v_max: None, ..p });
    assert_eq!(r.observe(&at(0, 0.0, 100, 0.0)), None);
    assert_eq!(r.observe(&at(100, 1.0, 100, 0.0)), None);
}

#[test]
fn the_cfl_rule_fires_past_its_factor_for_longer_than_its_time() {
    let (p, _) = block();
    let mut r = Rules::new(&p);
    // The speed at which the CFL number is the rule's factor.
    let k = smoothing_length(&p);
    let v = CFL_FACTOR * 0.25 * k / p.dt - p.speed_of_sound;
    assert!(v > 0.0 && (r.cfl_number(v) - CFL_FACTOR).abs() < 1e-9, "{v}");
    assert_eq!(r.observe(&at(0, 0.0, 0, 0.999 * v)), None);
    assert_eq!(r.observe(&at(500, 0.5, 0, 0.999 * v)), None);
    assert_eq!(r.observe(&at(600, 0.6, 0, 1.001 * v)), None);
    assert_eq!(r.observe(&at(650, 0.6 + 0.99 * CFL_TIME, 0, 1.001 * v)), None);
    let e = r.observe(&at(700, 0.6 + 1.2 * CFL_TIME, 0, 1.001 * v)).expect("the CFL rule");
    assert!(matches!(e, HealthError::Unphysical { rule: Rule::Cfl, step: 600, .. }), "{e:?}");
    assert!(e.to_string().contains("rule `cfl` broken (dt (c₀ + |v|max) / (0.25 h) over 2 × the CFL bound"), "{e}");
    // Both broken at once: the CFL rule first, the clamp rule at the next check.
    let mut r = Rules::new(&p);
    assert_eq!(r.observe(&at(0, 0.0, 100, 2.0 * v)), None);
    assert!(matches!(r.observe(&at(100, 0.1, 100, 2.0 * v)), Some(HealthError::Unphysical { rule: Rule::Cfl, .. })));
    assert!(matches!(r.observe(&at(110, 0.11, 100, 2.0 * v)), Some(HealthError::Unphysical { rule: Rule::Clamp, .. })));
}

#[test]
fn the_density_solve_rule_fires_past_its_run_of_capped_steps() {
    let (p, _) = block();
    let capped = |step: u64, density_capped: bool| Summary { density_capped, ..at(step, 0.001 * step as f64, 0, 0.0) };
    let mut r = Rules::new(&p);
    // A run of CAPPED_STEPS capped steps, broken by one that converged: nothing.
    for step in 1..=CAPPED_STEPS {
        assert_eq!(r.observe(&capped(step, true)), None);
    }
    assert_eq!(r.observe(&capped(CAPPED_STEPS + 1, false)), None);
    // From step 100 on: the rule at the step past the run, named where it began; a
    // summary seen twice (a check with no step between) counts once.
    for step in 100..100 + CAPPED_STEPS {
        assert_eq!(r.observe(&capped(step, true)), None);
        assert_eq!(r.observe(&capped(step, true)), None);
    }
    let e = r.observe(&capped(100 + CAPPED_STEPS, true)).expect("the density-solve rule");
    assert!(matches!(e, HealthError::Unphysical { rule: Rule::DensitySolve, step: 100, .. }), "{e:?}");
    assert!(e.to_string().contains("in more than 50 steps in a row"), "{e}");
}

#[test]
fn the_energy_rule_holds_a_still_box_to_its_start() {
    let (p, _) = block();
    let mut r = Rules::new(&p);
    assert!(r.judges_energy(), "the block's box is still");
    // 100 particles of the block's mass at the box's lowest point, under (0, −9.81, 0).
    let lowest = 100.0 * p.mass * lowest_potential(&p, p.timeline.at(0.0).gravity);
    assert!(lowest < 0.0 && (lowest_potential(&p, [0.0, -9.81, 0.0]) + 9.81 * p.container.half.y).abs() < 1e-9);
    let e = |step: u64, kinetic_energy: f64, potential_energy: f64, internal_energy: f64| Summary {
        kinetic_energy,
        potential_energy,
        internal_energy,
        ..at(step, 0.001 * step as f64, 0, 0.0)
    };
    // Step 0 has no density yet: it sets nothing, whatever it holds.
    assert_eq!(r.observe(&e(0, 0.0, 0.0, 0.0)), None);
    let (pe0, u0) = (0.2 * lowest, 0.01);
    assert_eq!(r.observe(&e(1, 0.0, pe0, u0)), None);
    let available = pe0 + u0 - lowest;
    // Falling: potential into kinetic and internal energy, a loss to viscosity; then a
    // gain just under the threshold; then over it.
    assert_eq!(r.observe(&e(50, 0.5 * available, pe0 - 0.6 * available, u0 + 0.05)), None);
    assert_eq!(r.observe(&e(60, 0.99 * ENERGY_GROWTH * available, pe0, u0)), None);
    let broken = r.observe(&e(70, 1.01 * ENERGY_GROWTH * available, pe0, u0)).expect("the energy rule");
    assert!(matches!(broken, HealthError::Unphysical { rule: Rule::Energy, step: 70, .. }), "{broken:?}");
    assert!(broken.to_string().contains("the energy grew by 5.1 % of the available"), "{broken}");
    // A box that turns, or the viewer's turn: no energy rule.
    let mut r = Rules::new(&p);
    r.unsettle();
    assert_eq!(r.observe(&e(1, 0.0, pe0, u0)), None);
    assert_eq!(r.observe(&e(2, available, pe0, u0)), None);
}

#[test]
fn gpu_health_counts_the_particles_at_the_cap_as_its_cpu_twin() {
    let Some(ctx) = support::gpu::context() else { return };
    let (p, points) = block();
    let v_max = p.v_max.expect("the block has v_max");
    // At the cap, within 0.1 % of it, over it (not yet clamped) and just below.
    let mut vel = vec![[0.0; 3]; points.len()];
    vel[..100].fill([v_max, 0.0, 0.0]);
    vel[100..150].fill([0.0, 0.9995 * v_max, 0.0]);
    vel[150] = [0.0, 0.0, -2.0 * v_max];
    vel[151..181].fill([0.998 * v_max, 0.0, 0.0]);
    let mut gpu = GpuSolver::new(ctx, p.clone(), &points).expect("gpu solver");
    gpu.set_velocities(&vel).unwrap();
    assert_twins(&mut gpu, &p);
    assert_eq!(gpu.health().unwrap().at_cap, 151);
}

#[test]
fn gpu_health_merges_its_chunks_as_its_cpu_twin() {
    let Some(ctx) = support::gpu::context() else { return };
    let (p, _) = block();
    // 10 000 particles on a lattice in the unit box: three chunks of 4 096.
    let mut points: Vec<[f64; 3]> = (0..10_000)
        .map(|i| {
            [0.05 + 0.04 * f64::from(i % 20), 0.05 + 0.04 * f64::from(i / 20 % 20), 0.04 + 0.037 * f64::from(i / 400)]
        })
        .collect();
    points[9000] = [f64::NAN, 0.5, 0.5];
    points[5000] = [0.5, 0.5, 1.5];
    let mut vel = vec![[0.0, -0.5, 0.0]; points.len()];
    // The fastest twice, in the last chunk and the first: the lower id wins.
    vel[8500] = [0.0, 0.0, 3.0];
    vel[100] = [3.0, 0.0, 0.0];
    let mut gpu = GpuSolver::new(ctx, p.clone(), &points).expect("gpu solver");
    gpu.set_velocities(&vel).unwrap();
    assert_twins(&mut gpu, &p);
    let s = gpu.health().unwrap();
    assert_eq!((s.non_finite, s.first_non_finite, s.outside, s.first_outside, s.fastest), (1, 9000, 1, 5000, 100));
}
