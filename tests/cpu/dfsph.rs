//! DFSPH on the CPU (docs/model.md, incompressible solver).

use crate::physics::{in_pool, solver};
use crate::support::scenes::{FRICTION, KEYFRAMES, SceneToml, dfsph_keyframes, dfsph_sliding_blob, laplacian};
use sphview::scene::{Scene, init};
use sphview::sim::real::{Real, Vec3};
use sphview::sim::solver::Solver;

/// A 0.4 m × 0.3 m column of water at rest in a sharp 2D box, spacing 1 cm.
fn tank() -> Scene {
    SceneToml::new(2)
        .set("duration", 1.0)
        .set("dt", 0.004)
        .set("v_max", "off")
        .set("container.max", [0.4, 0.5])
        .set("container.corner_radius", 0.0)
        .set("fluid.spacing", 0.01)
        .set("fluid.rest_density", 1000.0)
        .block(&[0.0, 0.0], &[0.4, 0.3])
        .set("sph.h", 0.013)
        .set("sph.kernel", "bspline")
        .set("sph.solver", "dfsph")
        .set("sph.viscosity", laplacian(0.001))
        .set("timeline.gravity", [[0.0, 9.81]])
        .scene("dfsph tank")
}

/// The walls as mirror images carry the pressure gradient along the wall: with a
/// wall share that depends on the distance alone, the rows beside the side walls had
/// half the support and sank (0.1 m/s after 0.05 s), and the floor row fell through.
/// Over the first 0.2 s the side rows move with the inside, nothing moves faster than
/// 5 mm/s, and the floor carries the column's weight.
#[test]
fn resting_column_is_held_by_its_walls() {
    let s = tank();
    let mut sv = solver::<f64>(&s);
    while sv.time < 0.2 - 1e-12 {
        sv.step_to(Some(0.2));
    }
    let p = &sv.particles;
    let mean_vy = |keep: &dyn Fn(&Vec3<f64>) -> bool| {
        let v: Vec<f64> = p.pos.iter().zip(&p.vel).filter(|(x, _)| keep(x)).map(|(_, v)| v.y).collect();
        v.iter().sum::<f64>() / v.len() as f64
    };
    let side = mean_vy(&|x| (x.x < 0.01 || x.x > 0.39) && x.y > 0.05 && x.y < 0.25);
    let inside = mean_vy(&|x| (0.1..0.3).contains(&x.x) && x.y > 0.05 && x.y < 0.25);
    assert!((side - inside).abs() < 1e-3, "side rows {side:.2e} m/s, inside {inside:.2e} m/s");
    let vmax = p.vel.iter().map(|v| v.norm()).fold(0.0, f64::max);
    assert!(vmax < 5e-3, "fastest particle {vmax:.2e} m/s");
    let floor: Vec<f64> = p
        .pos
        .iter()
        .zip(&p.pressure)
        .filter(|(x, _)| x.y < 0.01 && (0.1..0.3).contains(&x.x))
        .map(|(_, &q)| q)
        .collect();
    let mean = floor.iter().sum::<f64>() / floor.len() as f64;
    let hydrostatic = 1000.0 * 9.81 * (0.3 - 0.005);
    assert!((mean / hydrostatic - 1.0).abs() < 0.03, "floor row {mean:.0} Pa, ρ0 g H {hydrostatic:.0} Pa");
    assert_eq!(sv.solves.capped, 0, "a capped solve");
}

/// A blob clear of the walls, no gravity, zero-mean pseudo-random velocities: the
/// pair terms (κ_i + κ_j) m∇W_ij and the viscosity are antisymmetric, so the momentum
/// stays at round-off over 1 000 steps.
fn blob_momentum<R: Real>() -> f64 {
    let mut sv = solver::<R>(&crate::support::scenes::dfsph_blob());
    let v = crate::support::scenes::zero_mean_kicks(sv.particles.vel.len());
    for (dst, u) in sv.particles.vel.iter_mut().zip(&v) {
        *dst = Vec3::new(R::c(u[0]), R::c(u[1]), R::zero());
    }
    for _ in 0..1000 {
        sv.step();
    }
    let p = &sv.particles;
    let total = p.vel.iter().fold(Vec3::<f64>::zero(), |s, v| s + Vec3::from_f64(v.to_f64()));
    let speed: f64 = p.vel.iter().map(|v| v.norm().f64()).sum();
    total.norm() / speed
}

#[test]
fn free_blob_keeps_its_momentum() {
    let f64_drift = blob_momentum::<f64>();
    assert!(f64_drift <= 1e-9, "f64: |Σ m v| / Σ m |v| = {f64_drift:.1e}");
    let f32_drift = blob_momentum::<f32>();
    assert!(f32_drift <= 1e-4, "f32: |Σ m v| / Σ m |v| = {f32_drift:.1e}");
}

/// The solves sum in fixed orders: 1 or 2 threads give the same bits.
#[test]
fn same_bits_with_one_or_two_threads() {
    let s = tank();
    let run = |threads| {
        in_pool(threads, || {
            let mut sv = solver::<f32>(&s);
            for _ in 0..30 {
                sv.step();
            }
            (sv.state(), sv.solves.density.iterations, sv.time)
        })
    };
    let (one, two) = (run(1), run(2));
    assert_eq!(one.0.pos, two.0.pos);
    assert_eq!(one.0.vel, two.0.vel);
    assert_eq!((one.1, one.2), (two.1, two.2));
}

/// The experimental DFSPH scenes load and run, holding the density.
#[test]
fn experimental_scenes_run() {
    for name in ["experimental/validation-dam-break-2d-dfsph.toml", "experimental/peer-dam-break-dfsph.toml"] {
        let s = crate::support::scenes::shipped(name);
        let mut sv = solver::<f32>(&s);
        while sv.time < 0.05 - 1e-9 {
            sv.step_to(Some(0.05));
        }
        let p = &sv.particles;
        assert!(p.pos.iter().chain(&p.vel).all(|v| v.to_f64().iter().all(|x| x.is_finite())), "{name}");
        let rho0 = sv.params.rest_density as f32;
        let mean = p.density.iter().map(|&r| (r / rho0 - 1.0).max(0.0)).sum::<f32>() / p.density.len() as f32;
        assert!(mean <= 0.002, "{name}: mean compression {mean}");
    }
}

/// The largest eigenvalue over its diagonal of the Jacobi iteration on a square 2D
/// lattice, for modes κ_j = e^{ik·x_j}: |Σ_j m∇W_ij sin(k·r_ij)|² / Σ_j |m∇W_ij|²
/// (docs/model.md, incompressible solver, relaxation).
fn jacobi_max(h_in_spacings: f64) -> f64 {
    use sphview::scene::KernelSet;
    use sphview::sim::kernels::Kernels;
    let k = Kernels::<f64>::new(KernelSet::Bspline, 2, h_in_spacings);
    let reach = k.support.ceil() as i32;
    let grads: Vec<([f64; 2], Vec3<f64>)> = (-reach..=reach)
        .flat_map(|i| (-reach..=reach).map(move |j| [i as f64, j as f64]))
        .filter(|r| (r[0] != 0.0 || r[1] != 0.0) && r[0].hypot(r[1]) < k.support)
        .map(|r| (r, k.grad(Vec3::new(r[0], r[1], 0.0), r[0].hypot(r[1]))))
        .collect();
    let diag: f64 = grads.iter().map(|(_, g)| g.norm2()).sum();
    let n = 60;
    let mut best = 0.0f64;
    for a in 0..=n {
        for b in 0..=n {
            let kv = [std::f64::consts::PI * a as f64 / n as f64, std::f64::consts::PI * b as f64 / n as f64];
            let s = grads.iter().fold(Vec3::zero(), |s, (r, g)| s + *g * (kv[0] * r[0] + kv[1] * r[1]).sin());
            best = best.max(s.norm2() / diag);
        }
    }
    best
}

/// Plain Jacobi diverges on the product kernel's lattice (its largest ratio is above 2)
/// and the default relaxation ω brings ω · max below 2, with a margin.
#[test]
fn default_relaxation_converges_on_the_product_lattice() {
    let max = jacobi_max(1.3);
    assert!((2.8..3.0).contains(&max), "h = 1.3 spacings: {max:.3} (docs/model.md says 2.88)");
    let omega = sphview::scene::Dfsph::default().relaxation;
    assert!(omega * max < 1.8, "ω = {omega}: ω · max = {:.2}", omega * max);
    assert!(jacobi_max(1.0) > 2.0, "even h = 1.0 spacing needs ω < 1: {:.3}", jacobi_max(1.0));
}

/// The standing wave (scenes/experimental/validation-wave-2d-dfsph.toml, tests/cpu/wave.rs)
/// over its first five periods. Issue 17 asks for the period within 1 % of linear theory
/// and at most 6 % amplitude loss a period; not met yet. Measured (f32): −1.8 % and 20 %
/// a period at 25 particles over the depth (f64: −2.4 %, 19 %), −1.7 % and 11 % at 50;
/// the product WCSPH (Monaghan α = 0.1) damps 22 %. The loss depends neither on dt, the tolerances
/// nor the viscosity, and falls with the amplitude (docs/model.md, incompressible
/// solver). The bounds hold today's behaviour so that a regression fails: the start
/// rings the first mode as theory says, the period is within 3 %, the amplitude never
/// grows and loses at most 25 % a period.
#[test]
fn standing_wave_rings_near_the_linear_period() {
    use crate::wave::{Theory, measure};
    let s = crate::support::scenes::shipped(crate::wave::SCENE);
    let theory = Theory::of(&s);
    let m = measure::<f32>(&s);
    let error = m.period_error(&theory);
    println!("DFSPH wave: {m:?}; theory T = {:.4} s, swing {:.2} mm", theory.period, 1e3 * theory.swing);
    assert!(
        (m.first / theory.swing - 1.0).abs() <= 0.1,
        "first swing {:.2e} m, theory {:.2e} m",
        m.first,
        theory.swing
    );
    assert!(error.abs() <= 0.03, "period {:.4} s against {:.4} s ({:+.2} %)", m.period, theory.period, 100.0 * error);
    assert!((0.0..=0.25).contains(&m.loss), "amplitude loss {:.1} % a period", 100.0 * m.loss);
    assert_eq!(m.capped, 0, "a capped solve");
}

/// The time step varies, so the steps are shortened to land on each of the timeline's
/// keyframes (gravity, box angle, a central force's start) as on the output times: a
/// step starts on each, exactly, and so sees its value.
#[test]
fn steps_land_on_the_timelines_keyframes() {
    let s = dfsph_keyframes();
    let mut sv = solver::<f32>(&s);
    let mut ends = Vec::new();
    while sv.time < s.duration - 1e-12 {
        sv.step();
        ends.push(sv.time);
    }
    for k in KEYFRAMES {
        assert!(ends.contains(&k), "no step ends on the keyframe at {k} s: {ends:?}");
    }
    assert!(ends.windows(2).all(|w| w[1] > w[0]), "time went back: {ends:?}");
    assert_eq!(sv.environment().angle_deg, 3.0, "the box's angle after its keyframe");
}

/// The central force's friction is a damping per step of the scene's dt (docs/model.md):
/// a sliding blob's steps are a fraction of the scene's dt (CFL-bound), and its mean
/// velocity after 0.1 s is 2 (1 − μ_f)^(0.1 s / dt) m/s all the same.
#[test]
fn the_friction_damps_at_its_rate_per_second_whatever_the_step() {
    let s = dfsph_sliding_blob();
    let mut sv = solver::<f32>(&s);
    sv.set_velocities(&init::initial_velocities(&s)).expect("before the first step");
    let mut steps = 0;
    while sv.time < s.duration - 1e-12 {
        sv.step_to(Some(s.duration));
        steps += 1;
    }
    let vel = &sv.particles.vel;
    let mean = vel.iter().map(|v| v.x.f64()).sum::<f64>() / vel.len() as f64;
    let expected = 2.0 * (1.0 - FRICTION).powf(sv.time / s.dt);
    println!("{steps} steps to {} s: mean velocity {mean} m/s, expected {expected}", sv.time);
    assert!(steps >= 3 * 10, "{steps} steps: no more than the scene's dt would take");
    assert!((mean / expected - 1.0).abs() < 1e-4, "mean velocity {mean} m/s, expected {expected}");
}
