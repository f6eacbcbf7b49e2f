//! The pressure force forms and the walls' share of the density (docs/model.md): the
//! symmetric force returns ∇p on a lattice, Müller's half of it; the wall tables tend to
//! half the kernel at the wall on fine lattices and hold Γ = −Φ′ where the gradient is
//! the density kernel's; a lattice particle resting on the floor reads ρ0.

use sphview::scene::Scene;
use sphview::sim::cpu::{CpuSolver, density, forces, grid};
use sphview::sim::init;
use sphview::sim::kernels::{KernelSet, Kernels};
use sphview::sim::params::Params;
use sphview::sim::timeline::Environment;
use sphview::sim::wall::{WALL_N, WallTable};

/// A 1 m box in zero gravity, a block of fluid at spacing 0.02 filling `block`.
fn scene(dim: u32, kernel: &str, h: f64, force: &str, wall_density: bool, block: (&str, &str)) -> Scene {
    let (cmin, cmax) = if dim == 3 { ("[0.0, 0.0, 0.0]", "[1.0, 1.0, 1.0]") } else { ("[0.0, 0.0]", "[1.0, 1.0]") };
    let text = format!(
        "dimension = {dim}\nduration = 1.0\ndt = 0.0001\nv_max = \"off\"\n\
         [container]\nmin = {cmin}\nmax = {cmax}\ncorner_radius = 0.05\n\
         [timeline]\ngravity = [[0.0, 0.0]]\n\
         [fluid]\nspacing = 0.02\nrest_density = 1000.0\n[[fluid.block]]\nmin = {}\nmax = {}\n\
         [sph]\nh = {h}\nkernel = \"{kernel}\"\npressure_force = \"{force}\"\n\
         eos = {{ kind = \"linear\", k = 100.0 }}\nviscosity = {{ kind = \"laplacian\", mu = 0.0 }}\n\
         [wall]\ndensity = {wall_density}\n",
        block.0, block.1
    );
    Scene::parse(&text, "pressure/wall test").expect("a valid scene")
}

const STILL: Environment = Environment { gravity: [0.0; 3], angle_deg: 0.0, central: None };

/// The mean pressure acceleration along x over the particles within 0.05 m of the
/// centre of a block, with p = 1000 + G x imposed after the density pass, against −G/ρ.
fn gradient_ratio(dim: u32, kernel: &str, h: f64, force: &str) -> f64 {
    let block = if dim == 3 { ("[0.3, 0.3, 0.3]", "[0.7, 0.7, 0.7]") } else { ("[0.3, 0.3]", "[0.7, 0.7]") };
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
    let block = if dim == 3 { ("[0.2, 0.0, 0.2]", "[0.8, 0.2, 0.8]") } else { ("[0.2, 0.0]", "[0.8, 0.2]") };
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
