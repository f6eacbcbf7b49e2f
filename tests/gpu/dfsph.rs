//! DFSPH on the GPU against its CPU twin (src/sim/cpu/dfsph.rs; docs/model.md,
//! incompressible solver): the same step from the same state at fixed iteration
//! counts (tolerances no solve meets, so both run exactly the cap), in 3D with the
//! walls' images at a corner and in 2D; the iteration counts and the time steps of a
//! collapsing column at the scene's tolerances; and the momentum of a free blob.

use crate::support;
use crate::support::scenes::{FRICTION, KEYFRAMES, SceneToml, dfsph_keyframes, dfsph_sliding_blob, laplacian};
use sphview::gpu::GpuSolver;
use sphview::scene::{Scene, init};
use sphview::sim::cpu::CpuSolver;
use sphview::sim::params::Params;
use sphview::sim::solver::Solver;

/// A jittered column of water at rest in the corner of a sharp box (every face of the
/// corner within reach of some particle), ≥ 4096 particles in 3D.
fn column(dim: u32) -> SceneToml {
    let (max, block, spacing, h): (&[f64], &[f64], f64, f64) = if dim == 3 {
        (&[0.5, 0.5, 0.5], &[0.2, 0.4, 0.2], 0.0125, 0.01625)
    } else {
        (&[0.5, 0.5], &[0.2, 0.4], 0.005, 0.0065)
    };
    SceneToml::new(dim)
        .set("duration", 1.0)
        .set("dt", 0.004)
        .set("v_max", "off")
        .set("container.max", max)
        .set("container.corner_radius", 0.0)
        .set("fluid.spacing", spacing)
        .set("fluid.rest_density", 1000.0)
        .set("fluid.jitter", 0.1)
        .set("fluid.seed", 3)
        .block(&vec![0.0; dim as usize], block)
        .set("sph.h", h)
        .set("sph.kernel", "bspline")
        .set("sph.solver", "dfsph")
        .set("sph.viscosity", laplacian(0.001))
        .set("timeline.gravity", [[0.0, 9.81]])
}

/// The largest distance between two fields by id, and the largest magnitude of the
/// reference.
fn max_diff(a: &[[f32; 3]], b: &[[f32; 3]]) -> (f64, f64) {
    let norm = |v: [f64; 3]| (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
    let d = a.iter().zip(b).map(|(x, y)| norm(std::array::from_fn(|k| f64::from(x[k] - y[k])))).fold(0.0, f64::max);
    (d, b.iter().map(|y| norm(y.map(f64::from))).fold(0.0, f64::max))
}

/// `steps` steps on both from the same state, each solve capped at `cap` iterations
/// by the least tolerances (1e-9), within, per step: positions 1e-6 m, velocities 1e-4
/// of the largest speed, densities 1e-5 ρ0, pressures 1e-4 of their largest (f32 on
/// the GPU, f64 on the CPU; measured: 4e-8 m, 1e-5, 4e-6 ρ0 and 3e-5 after 5 steps in 2D).
fn same_step(dim: u32, steps: u64) {
    let Some(ctx) = support::gpu::context() else { return };
    let cap = 3u32;
    let scene = column(dim)
        .set("sph.dfsph.max_iterations", cap)
        .set("sph.dfsph.density_error", 1e-9)
        .set("sph.dfsph.divergence_error", 1e-9)
        .scene("dfsph parity");
    let params = Params::new(&scene);
    let points = init::lattice_points(&scene);
    assert!(dim == 2 || points.len() >= 4096, "{} particles", points.len());
    let mut cpu = CpuSolver::<f64>::new(params.clone(), &points);
    let mut gpu = GpuSolver::new(ctx, params.clone(), &points).expect("gpu solver");
    for _ in 0..steps {
        cpu.step();
    }
    gpu.advance(steps).expect("gpu steps");
    let (c, g) = (cpu.state(), gpu.state().expect("readback"));
    assert!((g.time - c.time).abs() <= 1e-6 * c.time, "time: gpu {} s, cpu {} s", g.time, c.time);
    let (e_x, _) = max_diff(&g.pos, &c.pos);
    let (e_v, s_v) = max_diff(&g.vel, &c.vel);
    let rho0 = params.rest_density;
    let e_rho = g.density.iter().zip(&c.density).map(|(a, b)| f64::from((a - b).abs())).fold(0.0, f64::max) / rho0;
    let s_p = c.pressure.iter().map(|p| f64::from(p.abs())).fold(0.0, f64::max);
    let e_p = g.pressure.iter().zip(&c.pressure).map(|(a, b)| f64::from((a - b).abs())).fold(0.0, f64::max) / s_p;
    println!(
        "{dim}D, {} particles, {steps} steps at {cap} iterations: pos {e_x:.2e} m, vel {:.2e} of {s_v:.3} m/s, \
         density {e_rho:.2e} ρ0, pressure {e_p:.2e} of {s_p:.0} Pa",
        points.len(),
        e_v / s_v
    );
    let widen = steps as f64;
    assert!(e_x <= 1e-6 * widen, "position {e_x:e} m");
    assert!(e_v <= 1e-4 * widen * s_v, "velocity {:e} of the largest speed", e_v / s_v);
    assert!(e_rho <= 1e-5 * widen, "density {e_rho:e} ρ0");
    assert!(e_p <= 1e-4 * widen, "pressure {e_p:e} of the largest");
    let ((cpu_totals, cpu_capped), (gpu_totals, gpu_capped)) = ((cpu.solves.totals, cpu.solves.capped), gpu.solves());
    assert_eq!(gpu_totals.iterations, cpu_totals.iterations, "iterations [divergence, density]");
    assert_eq!(gpu_capped, cpu_capped, "capped solves");
}

#[test]
fn one_step_matches_the_cpu_twin_in_3d() {
    same_step(3, 1);
}

#[test]
fn five_steps_match_the_cpu_twin_in_2d() {
    same_step(2, 5);
}

/// A 2D column collapsing for 0.2 s at the scene's tolerances: the GPU's steps, their
/// dt and its iteration counts follow the CPU twin's (f32 both; the runs part by
/// rounding, so the counts are compared as totals), also where a batch encoded too
/// few rounds for a solve and was taken again (src/gpu/solver/speculate.rs).
#[test]
fn a_collapse_takes_the_cpu_twins_steps_and_iterations() {
    let Some(ctx) = support::gpu::context() else { return };
    let scene: Scene = column(2).set("container.max", [1.0, 0.5]).scene("dfsph collapse");
    let params = Params::new(&scene);
    let points = init::lattice_points(&scene);
    let mut cpu = CpuSolver::<f32>::new(params.clone(), &points);
    let mut gpu = GpuSolver::new(ctx, params, &points).expect("gpu solver");
    let until = 0.2;
    cpu.advance_to(until).unwrap();
    gpu.advance_to(until).unwrap();
    assert!((gpu.time() - until).abs() < 1e-6 && (cpu.time - until).abs() < 1e-9, "landed on {until} s");
    let (c, (g, capped)) = (cpu.solves.totals, gpu.solves());
    let mean = |t: &sphview::sim::cpu::Totals, k: usize| t.iterations[k] as f64 / t.steps as f64;
    println!(
        "steps cpu {} gpu {}; dt cpu [{:.3e}, {:.3e}] gpu [{:.3e}, {:.3e}]; mean iterations (divergence, density) \
         cpu ({:.2}, {:.2}) gpu ({:.2}, {:.2}); most cpu {:?} gpu {:?}",
        c.steps,
        g.steps,
        c.dt_min,
        c.dt_max,
        g.dt_min,
        g.dt_max,
        mean(&c, 0),
        mean(&c, 1),
        mean(&g, 0),
        mean(&g, 1),
        c.most,
        g.most
    );
    assert_eq!(g.steps, gpu.steps(), "every step read back");
    assert!(g.steps.abs_diff(c.steps) <= 1 + c.steps / 20, "steps: gpu {} cpu {}", g.steps, c.steps);
    // The smallest dt is one step's, at the surge's fastest particle: the GPU's sums run
    // in an order its atomics choose, so it varies run to run (6.7e-4 to 7.0e-4 s).
    assert!((g.dt_min / c.dt_min - 1.0).abs() < 0.1 && (g.dt_max / c.dt_max - 1.0).abs() < 1e-6, "dt range");
    for k in 0..2 {
        let (a, b) = (mean(&g, k), mean(&c, k));
        assert!((a / b - 1.0).abs() <= 0.1, "solve {k}: mean iterations gpu {a:.2}, cpu {b:.2}");
        assert!(g.most[k].abs_diff(c.most[k]) <= 2, "solve {k}: most iterations gpu {}, cpu {}", g.most[k], c.most[k]);
    }
    assert_eq!(capped, 0, "a capped solve");
    // The surge needs more rounds than the calm before it: batches were taken again.
    assert!(gpu.batches_retaken() > 0, "no batch ran out of rounds");
}

/// A blob clear of the walls, no gravity, zero-mean pseudo-random velocities: the pair
/// terms are antisymmetric, so the momentum stays at f32 round-off over 1 000 steps.
#[test]
fn a_free_blob_keeps_its_momentum() {
    let Some(ctx) = support::gpu::context() else { return };
    let scene = crate::support::scenes::dfsph_blob();
    let points = init::lattice_points(&scene);
    let v: Vec<[f64; 3]> =
        crate::support::scenes::zero_mean_kicks(points.len()).iter().map(|u| [u[0], u[1], 0.0]).collect();
    let mut gpu = GpuSolver::new(ctx, Params::new(&scene), &points).expect("gpu solver");
    gpu.set_velocities(&v).unwrap();
    gpu.advance(1000).unwrap();
    let s = gpu.state().unwrap();
    let total: [f64; 2] = std::array::from_fn(|a| s.vel.iter().map(|u| f64::from(u[a])).sum());
    let speed: f64 = s.vel.iter().map(|u| f64::from(u[0]).hypot(f64::from(u[1]))).sum();
    let drift = total[0].hypot(total[1]) / speed;
    println!("|Σ m v| / Σ m |v| = {drift:.1e} after 1000 steps");
    assert!(drift <= 1e-4, "|Σ m v| / Σ m |v| = {drift:.1e}");
    assert!(speed > 0.0 && s.vel.iter().flatten().all(|x| x.is_finite()));
}

/// The GPU's clock lands on each of the timeline's keyframes as the CPU twin's steps
/// do (tests/cpu/dfsph.rs), whether it runs to a time, a number of steps, or as the
/// viewer encodes them (4 a submission, the clock read after each): a batch ends on the
/// next keyframe, so no step straddles one.
#[test]
fn steps_land_on_the_timelines_keyframes() {
    let Some(ctx) = support::gpu::context() else { return };
    let scene = dfsph_keyframes();
    let params = Params::new(&scene);
    let points = init::lattice_points(&scene);
    let mut cpu = CpuSolver::<f32>::new(params.clone(), &points);
    cpu.advance_to(scene.duration).unwrap();
    for how in ["to a time", "steps", "encoded"] {
        let mut gpu = GpuSolver::new(ctx.clone(), params.clone(), &points).expect("gpu solver");
        let mut log = Vec::new();
        match how {
            "to a time" => gpu.advance_to(scene.duration).unwrap(),
            "steps" => gpu.advance(cpu.steps()).unwrap(),
            _ => {
                while gpu.steps() < cpu.steps() {
                    let mut enc = ctx.device.create_command_encoder(&Default::default());
                    gpu.encode_steps(&mut enc, 4).unwrap();
                    ctx.queue.submit([enc.finish()]);
                    log.extend(gpu.health_log().unwrap().0);
                }
            }
        }
        log.extend(gpu.health_log().unwrap().0);
        let ends: Vec<f64> = log.iter().map(|r| r.time).collect();
        for k in KEYFRAMES {
            assert!(
                ends.iter().any(|&t| (t - k).abs() <= 1e-9),
                "{how}: no step ends on the keyframe at {k} s: {ends:?}"
            );
        }
        // Encoded 4 at a time, the last submission may pass the CPU's count by 3.
        let within = if how == "encoded" { 4 } else { 1 };
        assert!(gpu.steps().abs_diff(cpu.steps()) <= within, "{how}: steps: gpu {}, cpu {}", gpu.steps(), cpu.steps());
    }
}

/// The GPU reads the timeline at its own clock's time (shaders/timeline.wgsl): a blob
/// falls free for 0.1 s under a gravity that ramps from 0 to 40 m/s² while the box turns
/// by 30°, and its mean velocity is then Σ g(t_i) (t_i+1 − t_i) over its steps, the
/// times the GPU's own, read back (the pressure and the viscosity are pair terms that
/// sum to zero): to 2e-7 of it, where the values the CPU estimated for each step (at
/// the time read back plus the steps since at the last dt) missed by 4 %.
#[test]
fn the_timeline_is_read_at_the_gpus_own_clock() {
    let Some(ctx) = support::gpu::context() else { return };
    let mut scene = crate::support::scenes::dfsph_blob();
    let until = 0.1;
    // Steps of up to 10 ms, so that the CFL rule shortens them as the blob speeds up.
    scene.dt = 0.01;
    scene.timeline.gravity = vec![vec![0.0, 0.0], vec![until, 40.0]];
    scene.timeline.box_angle = vec![vec![0.0, 0.0], vec![until, 30.0]];
    let params = Params::new(&scene);
    let points = init::lattice_points(&scene);
    let mut gpu = GpuSolver::new(ctx, params.clone(), &points).expect("gpu solver");
    gpu.advance_to(until).unwrap();
    let (log, _) = gpu.health_log().unwrap();
    let mut expected = [0.0f64; 2];
    let mut start = 0.0;
    for r in &log {
        let g = params.timeline.at(start).gravity;
        for (e, g) in expected.iter_mut().zip(g) {
            *e += g * (r.time - start);
        }
        start = r.time;
    }
    let state = gpu.state().unwrap();
    let n = state.vel.len() as f64;
    let mean: Vec<f64> = (0..2).map(|a| state.vel.iter().map(|v| f64::from(v[a])).sum::<f64>() / n).collect();
    let miss = (mean[0] - expected[0]).hypot(mean[1] - expected[1]) / expected[0].hypot(expected[1]);
    println!("{} steps: mean velocity {mean:?} m/s, Σ g dt {expected:?} m/s ({miss:.1e} of it)", log.len());
    assert!((start - until).abs() < 1e-6, "the last step ended at {start} s");
    assert!(miss <= 1e-4, "the mean velocity misses Σ g dt by {miss:.1e} of it");
}

/// The central force's interval and its override, read on the GPU: a blob at rest
/// under gravity until 0.03 s, then pulled sideways by a central force (20 m/s²) with
/// gravity off; the GPU's mean velocity after 0.06 s is the CPU twin's (f32 both) to
/// 1e-4, and with the viewer's override off the pull is gone and gravity with it.
#[test]
fn the_central_force_is_read_at_the_gpus_own_clock() {
    let Some(ctx) = support::gpu::context() else { return };
    let mut scene = crate::support::scenes::dfsph_blob();
    scene.timeline.gravity = vec![vec![0.0, 9.81]];
    let pull = sphview::scene::CentralForce {
        start: 0.03,
        end: 1.0,
        force: 2.0,
        radius: 1.0,
        centre: vec![0.95, 0.5],
        friction: 0.0,
    };
    scene.timeline.central_force = vec![pull];
    let params = Params::new(&scene);
    let points = init::lattice_points(&scene);
    let mean = |vel: &[[f32; 3]]| -> [f64; 2] {
        let n = vel.len() as f64;
        std::array::from_fn(|a| vel.iter().map(|v| f64::from(v[a])).sum::<f64>() / n)
    };
    let until = 0.06;
    let mut cpu = CpuSolver::<f32>::new(params.clone(), &points);
    cpu.advance_to(until).unwrap();
    let c = mean(&cpu.state().vel);
    let mut gpu = GpuSolver::new(ctx.clone(), params.clone(), &points).expect("gpu solver");
    gpu.advance_to(until).unwrap();
    let g = mean(&gpu.state().unwrap().vel);
    let miss = (g[0] - c[0]).hypot(g[1] - c[1]) / c[0].hypot(c[1]);
    println!("mean velocity gpu {g:?}, cpu {c:?} m/s ({miss:.1e})");
    assert!(c[0] > 0.5 && c[1] < -0.2, "the CPU's blob did not fall, then move towards the centre: {c:?}");
    assert!(miss <= 1e-4, "gpu {g:?}, cpu {c:?} m/s");
    let mut off = GpuSolver::new(ctx, params, &points).expect("gpu solver");
    off.set_overrides(sphview::sim::timeline::Overrides { central: false, ..Default::default() });
    off.advance_to(until).unwrap();
    let o = mean(&off.state().unwrap().vel);
    let fall = -9.81 * 0.03;
    assert!(o[0].abs() < 1e-4 && (o[1] / fall - 1.0).abs() < 1e-3, "central force off: {o:?} m/s, the fall {fall} m/s");
}

/// The central force's friction over the GPU's own steps (shaders/advect.wgsl): a blob
/// sliding at 2 m/s in steps a fifth of the scene's dt keeps 2 (1 − μ_f)^(t / dt) m/s
/// after 0.1 s, as on the CPU (tests/cpu/dfsph.rs), to 1e-4.
#[test]
fn the_friction_damps_at_its_rate_per_second_on_the_gpu() {
    let Some(ctx) = support::gpu::context() else { return };
    let s = dfsph_sliding_blob();
    let mut gpu = GpuSolver::new(ctx, Params::new(&s), &init::lattice_points(&s)).expect("gpu solver");
    gpu.set_velocities(&init::initial_velocities(&s)).expect("before the first step");
    gpu.advance_to(s.duration).unwrap();
    let state = gpu.state().unwrap();
    let mean = state.vel.iter().map(|v| f64::from(v[0])).sum::<f64>() / state.vel.len() as f64;
    let expected = 2.0 * (1.0 - FRICTION).powf(s.duration / s.dt);
    println!("{} steps: mean velocity {mean} m/s, expected {expected}", gpu.steps());
    assert!(gpu.steps() >= 30, "{} steps: no more than the scene's dt would take", gpu.steps());
    assert!((mean / expected - 1.0).abs() < 1e-4, "mean velocity {mean} m/s, expected {expected}");
}
