//! Long and large GPU runs: 500 steps of thesis-3d against the CPU reference (f64),
//! and 1 000 000 particles for a few steps.
//!
//! thesis-3d's first 0.5 s is the smooth ball-forming phase, so the f32 trajectories
//! stay close to the f64 ones: measured |Δ com| ≈ 5e-8 m and ΔKE/KE ≈ 5e-5 on
//! lavapipe; the bounds (1e-4 m, 1e-3) leave room for other adapters' rounding.

use crate::support;
use sphview::gpu::GpuSolver;
use sphview::scene::Scene;
use sphview::scene::init;
use sphview::sim::cpu::CpuSolver;
use sphview::sim::params::Params;
use sphview::sim::solver::Solver;

#[test]
fn thesis_3d_500_steps_tracks_the_cpu_reference() {
    let Some(ctx) = support::gpu::context() else { return };
    let scene = support::scenes::shipped("thesis-3d.toml");
    let params = Params::new(&scene);
    let points = init::lattice_points(&scene);
    let mut gpu = GpuSolver::new(ctx, params.clone(), &points).expect("gpu");
    let mut cpu = CpuSolver::<f64>::new(params, &points);
    gpu.advance(500).expect("gpu steps");
    cpu.advance(500).expect("cpu steps");
    let g = gpu.diagnostics().expect("gpu diagnostics");
    let c = Solver::diagnostics(&mut cpu).expect("cpu diagnostics");
    let dcom = (0..3).map(|k| (g.centre_of_mass[k] - c.centre_of_mass[k]).powi(2)).sum::<f64>().sqrt();
    let dke = (g.kinetic_energy - c.kinetic_energy).abs() / c.kinetic_energy;
    println!("thesis-3d 500 steps: |Δcom| {dcom:.3e} m, ΔKE/KE {dke:.3e}");
    assert_eq!(g.mass, c.mass);
    assert_eq!(g.particles, c.particles);
    assert_eq!((g.outside, g.non_finite), (0, 0));
    assert!(dcom < 1e-4, "centre of mass differs by {dcom:e} m");
    assert!(dke < 1e-3, "kinetic energy differs by {dke:e}");
}

#[test]
fn one_million_particles_step_without_error() {
    let Some(ctx) = support::gpu::context() else { return };
    let scene = sphview_bench_scene(1_000_000);
    let params = Params::new(&scene);
    let points = init::lattice_points(&scene);
    assert!(points.len() >= 1_000_000, "{} particles", points.len());
    let mut gpu = GpuSolver::new(ctx, params, &points).expect("gpu");
    gpu.advance(3).expect("steps");
    let d = gpu.diagnostics().expect("diagnostics");
    assert_eq!((d.outside, d.non_finite), (0, 0));
    let g = gpu.sorted_grid().expect("grid");
    assert_eq!(*g.cell_start.last().expect("starts") as usize, points.len());
}

/// A block of ≈ n particles of water (the bench's scene), a little larger so the
/// lattice holds at least n.
fn sphview_bench_scene(n: u64) -> Scene {
    sphview::study::bench::block(n + n / 20).expect("bench scene")
}
