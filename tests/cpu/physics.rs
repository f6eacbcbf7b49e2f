//! Physics properties of the CPU reference: determinism across thread counts, f32 vs
//! f64, conservation of momentum in a free fluid, and the thesis experiment's story
//! (the ball forms, falls, and follows gravity as the box turns) with no particle ever
//! leaving the container.

use crate::support::scenes::{Raw, SceneToml, linear, shipped, still};
use sphview::scene::Scene;
use sphview::scene::init;
use sphview::sim::cpu::CpuSolver;
use sphview::sim::diagnostics::Diagnostics;
use sphview::sim::params::Params;
use sphview::sim::real::Real;

pub fn solver<R: Real>(s: &Scene) -> CpuSolver<R> {
    CpuSolver::new(Params::new(s), &init::lattice_points(s))
}

fn diag<R: Real>(s: &CpuSolver<R>) -> Diagnostics {
    let p = &s.particles;
    Diagnostics::of(&s.params, s.time, &p.pos, &p.vel, &p.density)
}

pub fn in_pool<T: Send>(threads: usize, f: impl FnOnce() -> T + Send) -> T {
    rayon::ThreadPoolBuilder::new().num_threads(threads).build().expect("a thread pool").install(f)
}

/// A long story on a rayon pool of its own, so that its parallel jobs (every stage of
/// every step) never queue behind another test's in the shared pool: there, beside each
/// other, the two stories each took as long as the slower one. The solver gives the
/// same bits for any thread count (`bit_identical_with_one_or_many_threads`).
fn story(threads: usize, f: impl FnOnce() + Send) {
    in_pool(threads, f)
}

#[test]
fn bit_identical_with_one_or_many_threads() {
    for (name, steps) in [("dam-break-2d.toml", 300), ("thesis-3d.toml", 300)] {
        let s = shipped(name);
        let run = |threads| {
            in_pool(threads, || {
                let mut sv = solver::<f32>(&s);
                (0..steps).for_each(|_| sv.step());
                sv.state()
            })
        };
        let (one, three) = (run(1), run(3));
        assert!(one == three, "{name}: states differ between 1 and 3 threads");
    }
}

#[test]
fn f32_and_f64_agree_after_one_step() {
    // Tolerances: positions to 2e-7 of the box (a few f32 ulps of coordinates near 1 m),
    // densities to 1e-5 relative (sums of ~30 terms in f32), velocities to 1e-5 m/s.
    for name in ["dam-break.toml", "dam-break-2d.toml", "thesis-3d.toml"] {
        let s = shipped(name);
        let (mut a, mut b) = (solver::<f32>(&s), solver::<f64>(&s));
        a.step();
        b.step();
        let (sa, sb) = (a.state(), b.state());
        let rho0 = b.params.rest_density;
        for i in 0..sa.len() {
            for k in 0..3 {
                assert!((sa.pos[i][k] - sb.pos[i][k]).abs() <= 2e-7, "{name}: position {i}");
                assert!((sa.vel[i][k] - sb.vel[i][k]).abs() <= 1e-5, "{name}: velocity {i}");
            }
            assert!((sa.density[i] - sb.density[i]).abs() as f64 <= 1e-5 * rho0, "{name}: density {i}");
        }
    }
}

/// A unit box in zero gravity with no speed cap, particles of 0.008 kg at spacing 0.02
/// and smoothing length `h`, still without shapes.
fn free_scene(h: f64) -> SceneToml {
    still(3)
        .set("dt", 0.0001)
        .set("container.corner_radius", 0.1)
        .set("fluid.spacing", 0.02)
        .set("fluid.particle_mass", 0.008)
        .set("sph.h", h)
}

#[test]
fn momentum_is_conserved_in_a_free_fluid() {
    // A jittered ball, compressed (ρ0 below its lattice density) so that it expands,
    // in zero gravity and away from the walls: internal forces cancel in pairs.
    for (kernel, viscosity) in [
        ("muller", r#"{ kind = "laplacian", mu = 1.0 }"#),
        ("bspline", r#"{ kind = "monaghan", alpha = 0.1, beta = 0.2 }"#),
    ] {
        let h = if kernel == "muller" { 0.04 } else { 0.02 };
        let s = free_scene(h)
            .set("fluid.jitter", 0.2)
            .set("fluid.seed", 7)
            .set("fluid.rest_density", 800.0)
            .ball(&[0.5, 0.5, 0.5], 0.15)
            .set("sph.kernel", kernel)
            .set("sph.eos", linear(100.0))
            .set("sph.viscosity", Raw(viscosity.to_string()))
            .scene("free ball");
        let mut sv = solver::<f64>(&s);
        let mut scale = 0.0f64;
        for _ in 0..100 {
            sv.step();
            let d = diag(&sv);
            scale = scale.max(sv.particles.vel.iter().map(|v| v.norm()).sum::<f64>() * sv.params.mass);
            assert_eq!(d.outside, 0);
        }
        let d = diag(&sv);
        let p = d.momentum.iter().map(|c| c * c).sum::<f64>().sqrt();
        assert!(scale > 1e-3, "{kernel}: the ball did not move ({scale})");
        assert!(p <= 1e-10 * scale, "{kernel}: momentum {p} against Σ m|v| = {scale}");
    }
}

#[test]
fn viscosity_slows_two_approaching_particles() {
    // Two particles closing head-on in zero gravity, pressure off (k tiny): each viscosity
    // model must reduce their relative speed, and by the same amount on both.
    for viscosity in [r#"{ kind = "laplacian", mu = 5.0 }"#, r#"{ kind = "monaghan", alpha = 1.0, beta = 1.0 }"#] {
        let s = free_scene(0.04)
            .block(&[0.49, 0.5, 0.5], &[0.52, 0.52, 0.52])
            .set("sph.eos", linear(1e-9))
            .set("sph.viscosity", Raw(viscosity.to_string()))
            .scene("two particles");
        let points = init::lattice_points(&s);
        assert_eq!(points.len(), 2, "{points:?}");
        let mut sv = CpuSolver::<f64>::new(Params::new(&s), &points);
        // Particle 0 moves right at 1 m/s, particle 1 left at 1 m/s.
        for (v, &id) in sv.particles.vel.iter_mut().zip(&sv.particles.id) {
            v.x = if id == 0 { 1.0 } else { -1.0 };
        }
        sv.step();
        let st = sv.state();
        let closing = st.vel[0][0] - st.vel[1][0];
        assert!(closing < 2.0 - 1e-3, "{viscosity}: closing speed {closing} not reduced");
        assert!(closing > 0.0, "{viscosity}: viscosity reversed the motion ({closing})");
        assert!((st.vel[0][0] + st.vel[1][0]).abs() < 1e-12, "{viscosity}: momentum changed");
    }
}

/// Steps to `t` checking at every output interval that every particle is finite and
/// inside; returns the diagnostics at `t`.
fn run_to<R: Real>(sv: &mut CpuSolver<R>, t: f64, n: usize) -> Diagnostics {
    let every = sv.params.steps_for(1.0 / sv.params.output_rate).max(1);
    while sv.time < t - 1e-9 {
        for _ in 0..every {
            sv.step();
        }
        let d = diag(sv);
        assert_eq!(d.non_finite, 0, "non-finite particle at t = {}", sv.time);
        assert_eq!(d.outside, 0, "particle outside the container at t = {}", sv.time);
        assert_eq!(d.particles, n, "particles lost");
    }
    let mut ids = sv.particles.id.clone();
    ids.sort_unstable();
    assert!(ids.iter().enumerate().all(|(i, &id)| id as usize == i), "ids are not a permutation");
    diag(sv)
}

/// The thesis story: the ball forms in [0, 10) s and falls after 10 s.
fn ball_forms_then_falls<R: Real>(sv: &mut CpuSolver<R>) -> (Diagnostics, Diagnostics) {
    let n = sv.particles.pos.len();
    let start = diag(sv);
    let at10 = run_to(sv, 10.0, n);
    assert!(
        at10.radius_of_gyration < start.radius_of_gyration - 0.01,
        "no ball: radius of gyration {} → {}",
        start.radius_of_gyration,
        at10.radius_of_gyration
    );
    let at12 = run_to(sv, 12.0, n);
    assert!(
        at12.centre_of_mass[1] < at10.centre_of_mass[1] - 0.2,
        "the ball did not fall: centre of mass y {} → {}",
        at10.centre_of_mass[1],
        at12.centre_of_mass[1]
    );
    assert_eq!(at12.mass, start.mass);
    (at10, at12)
}

#[test]
fn thesis_3d_forms_falls_and_follows_the_turning_box() {
    // 500 particles: too few to gain from a second thread.
    story(1, thesis_3d_story);
}

fn thesis_3d_story() {
    let s = shipped("thesis-3d.toml");
    let mut sv = solver::<f32>(&s);
    let n = sv.particles.pos.len();
    ball_forms_then_falls(&mut sv);
    // Box-frame gravity is (−g sin θ, −g cos θ): turned by 45°/90° it pulls towards −x,
    // by 180° towards +y.
    let before = run_to(&mut sv, 20.0, n);
    let at45 = run_to(&mut sv, 30.0, n);
    assert!(at45.centre_of_mass[0] < before.centre_of_mass[0] - 0.1, "45°: x {before:?} → {at45:?}");
    let back = run_to(&mut sv, 40.0, n);
    assert!(back.centre_of_mass[0] > at45.centre_of_mass[0] + 0.1, "back to 0°");
    let at90 = run_to(&mut sv, 50.0, n);
    assert!(at90.centre_of_mass[0] < 0.25, "90°: centre of mass x {}", at90.centre_of_mass[0]);
    let end = run_to(&mut sv, 90.0, n);
    assert!(end.centre_of_mass[1] > 0.75, "180°: centre of mass y {}", end.centre_of_mass[1]);
}

#[test]
fn default_scene_forms_a_ball_and_drops_it() {
    story(rayon::current_num_threads(), default_scene_story);
}

fn default_scene_story() {
    let full = shipped("default.toml");
    assert!(init::particle_count(&full) >= 20_000);
    // The story at three times the spacing (830 particles): 1/80 of the full scene's work
    // (`Scene::coarsened` keeps the central force's acceleration and the friction per second).
    let s = full.coarsened(3.0).expect("a valid coarsened scene");
    let mut sv = solver::<f32>(&s);
    let (at10, at12) = ball_forms_then_falls(&mut sv);
    assert!(at10.mean_compression < 0.01, "ball mean compression {}", at10.mean_compression);
    assert!(at12.max_speed <= 10.0 + 1e-4);
}
