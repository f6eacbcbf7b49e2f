//! The pressure force forms and the walls' share of the density (docs/model.md): the
//! symmetric force returns ∇p on a lattice, Müller's half of it; the wall tables tend to
//! half the kernel at the wall on fine lattices and hold Γ = −Φ′ where the gradient is
//! the density kernel's; a lattice particle resting on the floor reads ρ0, and one in
//! an edge or a corner of the box reads what a particle inside the lattice reads.

use crate::support::scenes::{laplacian, linear, still};
use sphview::scene::Scene;
use sphview::scene::{KernelSet, init};
use sphview::sim::cpu::{CpuSolver, density, forces, grid};
use sphview::sim::kernels::Kernels;
use sphview::sim::params::Params;
use sphview::sim::timeline::Environment;
use sphview::sim::wall::{CORNER_N, EDGE_N, WALL_N, WallTable};

/// A block of fluid: its lower and upper corners.
type Block<'a> = (&'a [f64], &'a [f64]);

/// A 1 m box in zero gravity, a block of fluid at spacing 0.02 filling `block`.
fn scene(dim: u32, kernel: &str, h: f64, force: &str, wall_density: bool, block: Block) -> Scene {
    still(dim)
        .set("dt", 0.0001)
        .set("fluid.spacing", 0.02)
        .set("fluid.rest_density", 1000.0)
        .block(block.0, block.1)
        .set("sph.h", h)
        .set("sph.kernel", kernel)
        .set("sph.pressure_force", force)
        .set("sph.eos", linear(100.0))
        .set("sph.viscosity", laplacian(0.0))
        .set("wall.density", wall_density)
        .scene("pressure/wall test")
}

const STILL: Environment = Environment { gravity: [0.0; 3], angle_deg: 0.0, central: None };

/// The mean pressure acceleration along x over the particles within 0.05 m of the
/// centre of a block, with p = 1000 + G x imposed after the density pass, against −G/ρ.
fn gradient_ratio(dim: u32, kernel: &str, h: f64, force: &str) -> f64 {
    let block: Block = if dim == 3 { (&[0.3, 0.3, 0.3], &[0.7, 0.7, 0.7]) } else { (&[0.3, 0.3], &[0.7, 0.7]) };
    let s = scene(dim, kernel, h, force, false, block);
    let mut sv = CpuSolver::<f64>::new(Params::new(&s), &init::lattice_points(&s));
    let p = &mut sv.particles;
    grid::build(&mut sv.grid, p);
    let nb = density::compute(&sv.grid, &p.pos, &sv.consts, &mut p.density, &mut p.pressure);
    let g = 5000.0;
    for (pr, x) in p.pressure.iter_mut().zip(&p.pos) {
        *pr = 1000.0 + g * x.x;
    }
    let inputs = forces::Inputs { pos: &p.pos, vel: &p.vel, density: &p.density, pressure: &p.pressure };
    forces::compute(&nb, &inputs, &sv.consts, &STILL, &mut p.accel);
    let centre = if dim == 3 { [0.5, 0.5, 0.5] } else { [0.5, 0.5, 0.0] };
    let (mut sum, mut count) = (0.0, 0);
    for i in 0..p.pos.len() {
        let x = p.pos[i].to_f64();
        if (0..3).map(|k| (x[k] - centre[k]).powi(2)).sum::<f64>() < 0.05 * 0.05 {
            sum += p.accel[i].x / (-g / p.density[i]);
            count += 1;
        }
    }
    assert!(count > 0);
    sum / count as f64
}

#[test]
fn symmetric_force_returns_the_pressure_gradient() {
    for dim in [2, 3] {
        // B-spline h = 1.3 spacings (the product scenes' choice): within 5 %. Müller's
        // spiky gradient against poly6 densities, support 2.5 spacings: its lattice
        // sum Σ m x_j ∇W_ij misses ρ I by several per cent (a cusp at r = 0), 10 %.
        for (kernel, h, tol) in [("bspline", 0.026, 0.05), ("muller", 0.05, 0.1)] {
            let sym = gradient_ratio(dim, kernel, h, "symmetric");
            let muller = gradient_ratio(dim, kernel, h, "muller");
            println!("{dim}D {kernel}: symmetric {sym:.4}, Müller {muller:.4} of ∇p");
            assert!((sym - 1.0).abs() < tol, "{dim}D {kernel}: symmetric returns {sym:.3} of ∇p");
            assert!((muller / sym - 0.5).abs() < 0.01, "{dim}D {kernel}: Müller's form returns {muller:.3} of ∇p");
        }
    }
}

#[test]
fn wall_tables_hold_half_the_kernel_at_the_wall() {
    for dim in [2, 3] {
        for (set, h) in [(KernelSet::Bspline, 0.026), (KernelSet::Muller, 0.05)] {
            let k = Kernels::<f64>::new(set, dim, h);
            // On a fine mirror lattice the sum tends to the half-space integral: Φ(0) → ½.
            let fine = k.support / 40.0;
            let t = WallTable::new(&k, fine, fine.powi(dim as i32));
            assert!((t.phi[0] - 0.5).abs() < 5e-3, "{dim}D {set:?}: Φ(0) = {}", t.phi[0]);
            // At the scenes' spacing: zero at the support, decreasing, Γ ≥ 0.
            let dx = 0.02;
            let t = WallTable::new(&k, dx, dx.powi(dim as i32));
            assert_eq!(t.phi[WALL_N], 0.0);
            assert!(t.phi.windows(2).all(|w| w[0] >= w[1]), "Φ decreases");
            assert!(t.gamma.iter().all(|&g| g >= 0.0));
            if set == KernelSet::Bspline {
                // One kernel for density and gradient: Γ is −dΦ/dd (central differences).
                let step = k.support / WALL_N as f64;
                let scale = t.gamma.iter().copied().fold(0.0, f64::max);
                for i in 1..WALL_N {
                    let slope = -(t.phi[i + 1] - t.phi[i - 1]) / (2.0 * step);
                    assert!((slope - t.gamma[i]).abs() < 5e-3 * scale, "{dim}D: Γ({i}) {} vs −Φ′ {slope}", t.gamma[i]);
                }
            }
        }
    }
}

/// ρ/ρ0 of the particle of the first layer nearest the floor's centre, a slab of
/// fluid resting on the floor of the box.
fn floor_density(dim: u32, kernel: &str, h: f64, wall_density: bool) -> f64 {
    let block: Block = if dim == 3 { (&[0.2, 0.0, 0.2], &[0.8, 0.2, 0.8]) } else { (&[0.2, 0.0], &[0.8, 0.2]) };
    let s = scene(dim, kernel, h, "symmetric", wall_density, block);
    let mut sv = CpuSolver::<f64>::new(Params::new(&s), &init::lattice_points(&s));
    let p = &mut sv.particles;
    grid::build(&mut sv.grid, p);
    density::compute(&sv.grid, &p.pos, &sv.consts, &mut p.density, &mut p.pressure);
    let target = if dim == 3 { [0.51, 0.01, 0.51] } else { [0.51, 0.01, 0.0] };
    let i = (0..p.pos.len())
        .min_by(|&a, &b| {
            let d = |i: usize| (0..3).map(|k| (p.pos[i].to_f64()[k] - target[k]).powi(2)).sum::<f64>();
            d(a).total_cmp(&d(b))
        })
        .expect("particles");
    assert!((p.pos[i].y - 0.01).abs() < 1e-9, "first layer at y = {}", p.pos[i].y);
    p.density[i] / sv.params.rest_density
}

#[test]
fn a_particle_resting_on_the_floor_reads_rest_density() {
    for dim in [2, 3] {
        for (kernel, h) in [("bspline", 0.026), ("muller", 0.05)] {
            let with = floor_density(dim, kernel, h, true);
            assert!((with - 1.0).abs() < 0.02, "{dim}D {kernel}: ρ/ρ0 = {with:.4} on the floor");
            let without = floor_density(dim, kernel, h, false);
            println!("{dim}D {kernel}: ρ/ρ0 on the floor {with:.4} with the wall, {without:.4} without");
            assert!(without < 0.9, "{dim}D {kernel}: without the wall ρ/ρ0 = {without:.4}");
        }
    }
}

/// ρ/ρ0 of the particles nearest each of `targets`, in a lattice block filling `block`
/// in a box rounded by `radius`, the walls counted in the density; and the part of it
/// the nearest plane alone would give (the walls' share taken as Φ(−sdf)).
fn densities_at(dim: u32, kernel: &str, h: f64, radius: f64, block: Block, targets: &[[f64; 3]]) -> Vec<(f64, f64)> {
    let mut s = scene(dim, kernel, h, "symmetric", true, block);
    s.container.corner_radius = radius;
    let mut sv = CpuSolver::<f64>::new(Params::new(&s), &init::lattice_points(&s));
    let p = &mut sv.particles;
    grid::build(&mut sv.grid, p);
    density::compute(&sv.grid, &p.pos, &sv.consts, &mut p.density, &mut p.pressure);
    let (k, rho0) = (&sv.consts, sv.params.rest_density);
    let table = k.wall_table.as_ref().expect("walls count");
    targets
        .iter()
        .map(|target| {
            let d = |i: usize| (0..3).map(|a| (p.pos[i].to_f64()[a] - target[a]).powi(2)).sum::<f64>();
            let i = (0..p.pos.len()).min_by(|&a, &b| d(a).total_cmp(&d(b))).expect("particles");
            assert!(d(i) < 1e-12, "no particle at {target:?}");
            let x = p.pos[i];
            let plane = rho0 * table.phi(-k.container.sdf(x));
            let share = rho0 * table.share(&k.container, x).0;
            (p.density[i] / rho0, (p.density[i] - share + plane) / rho0)
        })
        .collect()
}

#[test]
fn a_particle_in_an_edge_or_a_corner_reads_what_the_lattice_reads_inside() {
    for dim in [2, 3] {
        for (kernel, h) in [("bspline", 0.026), ("muller", 0.05)] {
            // A block filling the corner at the origin; lattice sites at (i + ½) spacing.
            let (block, targets): (Block, _) = if dim == 3 {
                (
                    (&[0.0, 0.0, 0.0], &[0.4, 0.4, 0.4]),
                    vec![[0.21, 0.21, 0.21], [0.01, 0.21, 0.21], [0.01, 0.01, 0.21], [0.01, 0.01, 0.01]],
                )
            } else {
                ((&[0.0, 0.0], &[0.4, 0.4]), vec![[0.21, 0.21, 0.0], [0.01, 0.21, 0.0], [0.01, 0.01, 0.0]])
            };
            for radius in [0.0, 0.005] {
                let r = densities_at(dim, kernel, h, radius, block, &targets);
                println!("{dim}D {kernel} r = {radius}: inside, face, edge(, corner) {r:.4?}");
                let inside = r[0].0;
                for (&(rho, plane), at) in r.iter().zip(&targets).skip(1) {
                    assert!(
                        (rho / inside - 1.0).abs() < 1e-3,
                        "{dim}D {kernel} r = {radius} at {at:?}: {rho:.5} vs {inside:.5}"
                    );
                    // What the edges fix: the nearest plane alone under-reads beyond a face.
                    if at.iter().filter(|&&c| c == 0.01).count() > 1 {
                        assert!(plane < 0.95 * inside, "{dim}D {kernel} at {at:?}: the nearest plane gives {plane:.4}");
                    }
                }
            }
        }
    }
}

#[test]
fn edge_and_corner_tables_are_symmetric_and_their_gamma_is_minus_the_slope() {
    for dim in [2, 3] {
        let k = Kernels::<f64>::new(KernelSet::Bspline, dim, 0.026);
        let dx = 0.02;
        let t = WallTable::new(&k, dx, dx.powi(dim as i32));
        let e = EDGE_N + 1;
        let edge = |a: usize, b: usize| t.edge[a * e + b];
        let scale = t.edge.iter().map(|v| v[1]).fold(0.0, f64::max);
        let step = k.support / EDGE_N as f64;
        for a in 0..e {
            assert_eq!(edge(a, EDGE_N), [0.0; 2], "zero at the support");
            for b in 0..e {
                assert!((edge(a, b)[0] - edge(b, a)[0]).abs() < 1e-12, "Φ₂ symmetric");
                assert!(edge(a, b)[0] <= t.phi[a * WALL_N / EDGE_N] + 1e-12, "Φ₂ within the half-space's Φ");
                if (1..EDGE_N).contains(&a) {
                    let slope = -(edge(a + 1, b)[0] - edge(a - 1, b)[0]) / (2.0 * step);
                    assert!((slope - edge(a, b)[1]).abs() < 5e-3 * scale, "{dim}D: Γ₂({a}, {b}) vs −∂Φ₂/∂a {slope}");
                }
            }
        }
        if dim == 2 {
            assert!(t.corner.is_empty());
            continue;
        }
        let c = CORNER_N + 1;
        let corner = |a: usize, b: usize, d: usize| t.corner[(a * c + b) * c + d][0];
        for (a, b, d) in [(0, 0, 0), (1, 3, 5), (2, 0, 7), (4, 4, 1)] {
            let v = corner(a, b, d);
            assert!(v > 0.0);
            for w in [corner(a, d, b), corner(b, a, d), corner(b, d, a), corner(d, a, b), corner(d, b, a)] {
                assert!((v - w).abs() < 1e-12, "Φ₃ symmetric");
            }
            assert!(v <= edge(a * EDGE_N / CORNER_N, b * EDGE_N / CORNER_N)[0] + 1e-12, "Φ₃ within Φ₂");
        }
    }
}
