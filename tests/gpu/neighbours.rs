//! The neighbour lists `density` records for `forces` (src/gpu/neighbours.rs; words of
//! a first index and 32 bits): the list path gives the cell-scan path's fields (up to
//! the order of the sums), with lists that hold every particle, that overflow for some
//! particles, or none; and a fluid compressed past the lists'
//! capacity still matches the CPU reference (f64) within the parity bounds of
//! tests/gpu/parity.rs (density 1e-5 of ρ0, acceleration 1e-3 of its largest magnitude).

use crate::support;
use crate::support::gpu::{LAPLACIAN, MONAGHAN};
use sphview::gpu::GpuSolver;
use sphview::gpu::solver::Fields;
use sphview::scene::init;
use sphview::sim::cpu::CpuSolver;
use sphview::sim::params::Params;
use sphview::sim::solver::Solver;

/// The fields after `steps` steps with `slots` list slots (None: the scene's), the
/// last step's neighbour counts, and which particles' lists overflowed (more words than
/// half the slots).
fn run(params: &Params, points: &[[f64; 3]], slots: Option<u32>, steps: u64) -> Option<(Fields, Vec<u32>, Vec<bool>)> {
    let ctx = support::gpu::context()?;
    let mut gpu = match slots {
        Some(s) => GpuSolver::with_neighbour_slots(ctx, params.clone(), points, s),
        None => GpuSolver::new(ctx, params.clone(), points),
    }
    .expect("gpu solver");
    gpu.advance(steps).expect("gpu steps");
    let counts = gpu.neighbour_counts().expect("counts");
    let words = gpu.neighbour_words().expect("words");
    assert_eq!(words.len(), counts.len(), "a word count per neighbour count");
    for (&w, &c) in words.iter().zip(&counts) {
        assert!(w <= c && c <= 32 * w, "{c} neighbours in {w} words of 32 bits");
    }
    let half = gpu.neighbour_slots() / 2;
    Some((gpu.fields().expect("readback"), counts, words.iter().map(|&w| w > half).collect()))
}

fn same_as_scan(dim: u32, kernel: &str, viscosity: &str, thesis: bool) {
    let scene = support::gpu::block_scene(dim, kernel, viscosity, false, thesis);
    let params = Params::new(&scene);
    let points = init::lattice_points(&scene);
    let steps = 3;
    let Some((scan, none, _)) = run(&params, &points, Some(0), steps) else { return };
    assert!(none.is_empty(), "the scan path keeps no counts");
    let (listed, counts, over) = run(&params, &points, None, steps).expect("adapter");
    assert!(!counts.is_empty(), "the scene's lists fit");
    assert!(!over.contains(&true), "a resting block fits its lists");
    // Lists half the typical neighbour count: interior particles overflow and scan, the
    // surface's fit; both kinds must be there for the test to mean something.
    let mean = counts.iter().map(|&c| f64::from(c)).sum::<f64>() / counts.len() as f64;
    let small = (mean / 2.0) as u32 & !1;
    let (mixed, _, over) = run(&params, &points, Some(small), steps).expect("adapter");
    let n_over = over.iter().filter(|&&o| o).count();
    assert!(n_over > 0 && n_over < over.len(), "{n_over} of {} overflow {small} slots", over.len());
    for (name, f) in [("full lists", &listed), ("overflowing lists", &mixed)] {
        let what = format!("{dim}D {kernel}, {name} against the scan");
        same(&f.density, &scan.density, &format!("{what}: density"));
        same(&f.pressure, &scan.pressure, &format!("{what}: pressure"));
        same(&flat(&f.accel), &flat(&scan.accel), &format!("{what}: acceleration"));
        same(&flat(&f.pos), &flat(&scan.pos), &format!("{what}: position"));
        same(&flat(&f.vel), &flat(&scan.vel), &format!("{what}: velocity"));
    }
}

fn flat(v: &[[f32; 3]]) -> Vec<f32> {
    v.iter().flatten().copied().collect()
}

/// Equal up to the order of the sums: the atomic ranks of `grid` order the particles
/// within a cell differently from run to run, so two runs of one path differ by that
/// rounding too. The bound, 1e-5 of the field's largest magnitude, is 100× under the
/// parity bounds; a neighbour missed or counted twice moves the fields far more.
fn same(a: &[f32], b: &[f32], what: &str) {
    assert_eq!(a.len(), b.len(), "{what}: length");
    let scale = b.iter().fold(0.0f32, |m, x| m.max(x.abs())).max(f32::MIN_POSITIVE);
    let (k, diff) =
        a.iter().zip(b).map(|(x, y)| (x - y).abs()).enumerate().fold((0, 0.0f32), |m, d| if d.1 > m.1 { d } else { m });
    println!("{what}: largest difference {:.2e} of max |x|", diff / scale);
    assert!(diff <= 1e-5 * scale, "{what}: element {k}: {} against {} ({:.2e} of max |x|)", a[k], b[k], diff / scale);
}

#[test]
fn lists_equal_the_scan_3d_muller_laplacian() {
    same_as_scan(3, "muller", LAPLACIAN, true);
}

#[test]
fn lists_equal_the_scan_2d_bspline_monaghan() {
    same_as_scan(2, "bspline", MONAGHAN, false);
}

/// A block squeezed to 0.7 of its spacing (≈ 3× the neighbours at rest) overflows
/// lists of 4 words in its interior (the scene's 28 words hold even 8× the neighbours:
/// a word covers 32 candidates, mostly neighbours when compressed); one step still
/// matches the CPU.
#[test]
fn a_compressed_block_past_the_lists_matches_the_cpu() {
    let scene = support::gpu::block_scene(3, "muller", LAPLACIAN, false, false);
    let params = Params::new(&scene);
    let points: Vec<[f64; 3]> = init::lattice_points(&scene)
        .iter()
        .map(|p| [0.1 + 0.7 * (p[0] - 0.1), 0.7 * p[1], 0.1 + 0.7 * (p[2] - 0.1)])
        .collect();
    let Some((g, _, over)) = run(&params, &points, Some(8), 1) else { return };
    let n = over.len();
    let over = over.iter().filter(|&&o| o).count();
    assert!(over > n / 4, "{over} of {n} overflow 4 words");
    let mut cpu = CpuSolver::<f64>::new(params.clone(), &points);
    cpu.step();
    let p = &cpu.particles;
    let (mut e_rho, mut e_a, mut s_a) = (0.0f64, 0.0f64, 0.0f64);
    for (i, &id) in p.id.iter().enumerate() {
        let k = id as usize;
        e_rho = e_rho.max((f64::from(g.density[k]) - p.density[i]).abs());
        let a = p.accel[i].to_f64();
        let d: f64 = (0..3).map(|c| (f64::from(g.accel[k][c]) - a[c]).powi(2)).sum::<f64>().sqrt();
        e_a = e_a.max(d);
        s_a = s_a.max((0..3).map(|c| a[c] * a[c]).sum::<f64>().sqrt());
    }
    let rel_rho = e_rho / params.rest_density;
    println!("compressed block, {over} of {n} overflow: density {rel_rho:.2e}, accel {:.2e}", e_a / s_a);
    assert!(rel_rho < 1e-5, "density error {rel_rho:e}");
    assert!(e_a <= 1e-3 * s_a, "acceleration error {:e}", e_a / s_a);
}

/// On an adapter with subgroups `density` runs its subgroup entry (shaders/density_sg.wgsl),
/// whose lanes walk the union of their rows: the same fields and neighbour counts as the
/// plain entry after one step (the counts from the same positions), in 3D and 2D, with
/// lists and with the scan.
#[test]
fn subgroup_density_equals_the_plain_one() {
    let Some(ctx) = support::gpu::context() else { return };
    if !ctx.subgroups {
        assert!(std::env::var_os("CI").is_none(), "CI is set and {} has no subgroups", ctx.describe());
        eprintln!("skipping: {} has no subgroups", ctx.describe());
        return;
    }
    let mut plain = sphview::gpu::Context::new().expect("second context");
    plain.subgroups = false;
    let plain = std::sync::Arc::new(plain);
    for (dim, kernel, viscosity) in [(3, "muller", LAPLACIAN), (2, "bspline", MONAGHAN)] {
        let scene = support::gpu::block_scene(dim, kernel, viscosity, false, false);
        let params = Params::new(&scene);
        let points = init::lattice_points(&scene);
        for slots in [None, Some(0)] {
            let fields = |c: &std::sync::Arc<sphview::gpu::Context>| {
                let mut g = match slots {
                    Some(s) => GpuSolver::with_neighbour_slots(c.clone(), params.clone(), &points, s),
                    None => GpuSolver::new(c.clone(), params.clone(), &points),
                }
                .expect("gpu solver");
                g.advance(1).expect("gpu step");
                let mut counts = g.neighbour_counts().expect("counts");
                counts.sort_unstable();
                (g.fields().expect("readback"), counts)
            };
            let (a, ca) = fields(&ctx);
            let (b, cb) = fields(&plain);
            let what = format!("{dim}D {kernel}, slots {slots:?}, subgroups against plain");
            assert_eq!(ca, cb, "{what}: neighbour counts");
            same(&a.density, &b.density, &format!("{what}: density"));
            same(&flat(&a.accel), &flat(&b.accel), &format!("{what}: acceleration"));
            same(&flat(&a.pos), &flat(&b.pos), &format!("{what}: position"));
        }
    }
}
