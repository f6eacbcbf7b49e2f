//! One step, GPU (f32) against the CPU reference (f64), per pass and field, on a
//! jittered block of ≥ 4096 particles on the floor, 2D and 3D, both kernel modes, both
//! viscosity models, both pressure forces, walls counted in the density or not
//! (docs/model.md); and the sort: a permutation with every cell range right.
//!
//! Bounds (measured values in the report, far below them): density 1e-5 of ρ, pressure
//! and acceleration 1e-3 of their largest magnitude (for pressure at least that
//! of a 1 % compression, c² ρ0 / 100), positions 1e-6 m and velocities
//! 1e-4 of the largest speed. f32 has a relative epsilon of 6e-8; a density sum over
//! ~30–60 neighbours loses a few ulps, and p = k(ρ − ρ0) cancels most of ρ, so its
//! error relative to max |p| is ρ's error times ρ0/max|ρ − ρ0| (≈ 10–100).

use crate::support;
use crate::support::gpu::{LAPLACIAN, MONAGHAN};
use sphview::gpu::GpuSolver;
use sphview::gpu::solver::Fields;
use sphview::scene::Scene;
use sphview::scene::init;
use sphview::sim::cpu::CpuSolver;
use sphview::sim::params::Params;

fn max_abs(a: &[[f32; 3]], b: &[[f64; 3]]) -> (f64, f64) {
    let mut err: f64 = 0.0;
    let mut scale: f64 = 0.0;
    for (x, y) in a.iter().zip(b) {
        let d: f64 = (0..3).map(|k| (x[k] as f64 - y[k]).powi(2)).sum::<f64>().sqrt();
        err = err.max(d);
        scale = scale.max((0..3).map(|k| y[k] * y[k]).sum::<f64>().sqrt());
    }
    (err, scale)
}

fn max_abs1(a: &[f32], b: &[f64]) -> (f64, f64) {
    let err = a.iter().zip(b).map(|(x, y)| (*x as f64 - y).abs()).fold(0.0, f64::max);
    (err, b.iter().map(|y| y.abs()).fold(0.0, f64::max))
}

/// pos, vel, density, pressure, accel by id.
type CpuFields = (Vec<[f64; 3]>, Vec<[f64; 3]>, Vec<f64>, Vec<f64>, Vec<[f64; 3]>);

/// The CPU f64 fields after `steps` steps, by id.
fn cpu_fields(params: &Params, points: &[[f64; 3]], steps: u64) -> CpuFields {
    let mut cpu = CpuSolver::<f64>::new(params.clone(), points);
    for _ in 0..steps {
        cpu.step();
    }
    let p = &cpu.particles;
    let n = points.len();
    let (mut pos, mut vel, mut acc) = (vec![[0.0; 3]; n], vec![[0.0; 3]; n], vec![[0.0; 3]; n]);
    let (mut rho, mut pr) = (vec![0.0; n], vec![0.0; n]);
    for (i, &id) in p.id.iter().enumerate() {
        let k = id as usize;
        pos[k] = p.pos[i].to_f64();
        vel[k] = p.vel[i].to_f64();
        acc[k] = p.accel[i].to_f64();
        rho[k] = p.density[i];
        pr[k] = p.pressure[i];
    }
    (pos, vel, rho, pr, acc)
}

fn parity(dim: u32, kernel: &str, viscosity: &str, central: bool, thesis: bool) {
    let scene = support::gpu::block_scene(dim, kernel, viscosity, central, thesis);
    let label = format!("{dim}D {kernel} {viscosity} central={central} thesis={thesis}");
    parity_of(&scene, &label);
}

fn parity_of(scene: &Scene, label: &str) {
    // After one step velocities are still v0 = 0 (viscosity inactive); after ten the
    // viscosity terms act, and the bounds widen by 10 for the ten steps' rounding.
    for (steps, widen) in [(1, 1.0), (10, 10.0)] {
        parity_after(scene, label, steps, widen);
    }
}

fn parity_after(scene: &Scene, label: &str, steps: u64, widen: f64) {
    let Some(ctx) = support::gpu::context() else { return };
    let params = Params::new(scene);
    let points = init::lattice_points(scene);
    assert!(points.len() >= 4096, "{} particles", points.len());
    let mut gpu = GpuSolver::new(ctx, params.clone(), &points).expect("gpu solver");
    sphview::sim::solver::Solver::advance(&mut gpu, steps).expect("gpu step");
    let g: Fields = gpu.fields().expect("readback");
    let (pos, vel, rho, pr, acc) = cpu_fields(&params, &points, steps);
    let (e_rho, _) = max_abs1(&g.density, &rho);
    let (e_p, s_p) = max_abs1(&g.pressure, &pr);
    let s_p = s_p.max(0.01 * params.speed_of_sound.powi(2) * params.rest_density);
    let (e_a, s_a) = max_abs(&g.accel, &acc);
    let (e_x, _) = max_abs(&g.pos, &pos);
    let (e_v, s_v) = max_abs(&g.vel, &vel);
    let rel_rho = e_rho / params.rest_density;
    println!(
        "{steps} steps {label} n={}: density {rel_rho:.2e}, pressure {:.2e}, accel {:.2e}, pos {e_x:.2e} m, vel {:.2e}",
        points.len(),
        e_p / s_p,
        e_a / s_a,
        e_v / s_v
    );
    assert!(rel_rho < 1e-5 * widen, "density error {rel_rho:e}");
    assert!(e_p <= 1e-3 * widen * s_p, "pressure error {:e}", e_p / s_p);
    assert!(e_a <= 1e-3 * widen * s_a, "acceleration error {:e}", e_a / s_a);
    assert!(e_x <= 1e-6 * widen, "position error {e_x:e}");
    assert!(e_v <= 1e-4 * widen * s_v, "velocity error {:e}", e_v / s_v);
    check_sort(&gpu, &params, points.len());
}

/// The sorted ids are a permutation; cell starts are monotone, end at n, and each
/// sorted particle lies in its range and in the cell of its position.
fn check_sort(gpu: &GpuSolver, params: &Params, n: usize) {
    let g = gpu.sorted_grid().expect("grid readback");
    let mut seen = vec![false; n];
    for &id in &g.id {
        assert!(!std::mem::replace(&mut seen[id as usize], true), "id {id} twice");
    }
    assert_eq!(*g.cell_start.last().expect("starts"), n as u32);
    assert!(g.cell_start.windows(2).all(|w| w[0] <= w[1]));
    let grid = sphview::sim::cpu::grid::Grid::new(params);
    for c in 0..g.cell_start.len() - 1 {
        for i in g.cell_start[c]..g.cell_start[c + 1] {
            assert_eq!(g.cell_of[i as usize], c as u32);
        }
    }
    let mut off_by_rounding = 0;
    for (i, p) in g.pos.iter().enumerate() {
        let v = sphview::sim::real::Vec3::<f32>::from_array(*p);
        if grid.linear(grid.coords(v)) != g.cell_of[i] {
            off_by_rounding += 1;
        }
    }
    // f32 against f64 cell arithmetic may differ only for a point on a cell face.
    assert!(off_by_rounding <= n / 1000, "{off_by_rounding} particles in the wrong cell");
}

#[test]
fn parity_3d_muller_laplacian() {
    parity(3, "muller", LAPLACIAN, false, true);
}
#[test]
fn parity_3d_bspline_monaghan() {
    parity(3, "bspline", MONAGHAN, true, false);
}
#[test]
fn parity_2d_muller_laplacian() {
    parity(2, "muller", LAPLACIAN, true, true);
}
#[test]
fn parity_2d_bspline_monaghan() {
    parity(2, "bspline", MONAGHAN, false, false);
}
#[test]
fn parity_3d_muller_monaghan() {
    parity(3, "muller", MONAGHAN, false, false);
}
#[test]
fn parity_2d_bspline_laplacian() {
    parity(2, "bspline", LAPLACIAN, false, true);
}

/// Walls counted along the box's edges and in its corners (the sharp box's share,
/// docs/model.md, walls): a block filling the floor from wall to wall along x and
/// against the back wall along z, in a box with a narrow rounding.
#[test]
fn parity_along_edges_and_in_corners() {
    for dim in [2, 3] {
        let mut s = support::gpu::block_scene(dim, "bspline", LAPLACIAN, false, false);
        s.container.corner_radius = 0.005;
        let b = &mut s.fluid.block[0];
        b.min = vec![0.0; dim as usize];
        b.max = if dim == 3 { vec![1.0, 0.25, 0.4] } else { vec![1.0, 0.15] };
        parity_of(&s, &format!("{dim}D edges and corners"));
    }
}
