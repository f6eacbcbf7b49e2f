//! The passes a browser runs, on a device that grants what Chromium on SwiftShader does:
//! 10 storage buffers a shader stage (docs/web.md). Density and scatter split there;
//! the split steps must give the same particles as the one-dispatch passes. DFSPH's
//! entry points bind at most 10 each: it steps there too, and below is refused by name.

use crate::support::scenes::{dfsph_blob, shipped};
use sphview::gpu::context::GpuError;
use sphview::gpu::surface::{Options, SurfacePasses};
use sphview::gpu::{Context, GpuSolver, dfsph};
use sphview::scene::init;
use sphview::sim::params::Params;
use sphview::sim::solver::Solver;
use sphview::surface::Preset;
use std::sync::Arc;

/// What Chromium 156 grants on SwiftShader (`maxStorageBuffersPerShaderStage`).
const BROWSER_STORAGE: u32 = 10;

fn limited(storage: u32) -> Option<Arc<Context>> {
    let ctx = crate::support::gpu::context()?;
    drop(ctx);
    Some(Arc::new(Context::with_storage_limit(storage).expect("the adapter opens with fewer storage buffers")))
}

fn solver(ctx: &Arc<Context>, p: &Params, points: &[[f64; 3]]) -> Result<GpuSolver, GpuError> {
    GpuSolver::new(ctx.clone(), p.clone(), points)
}

/// Both solvers after 20 steps: the first, and the worst position difference (m) and
/// the difference in time (s) between them.
fn twenty_steps(mut a: GpuSolver, mut b: GpuSolver) -> (GpuSolver, f32, f64) {
    a.advance(20).unwrap();
    b.advance(20).unwrap();
    let (sa, sb) = (a.state().unwrap(), b.state().unwrap());
    let worst = sa.pos.iter().zip(&sb.pos).map(|(x, y)| (0..3).map(|k| (x[k] - y[k]).abs()).fold(0.0, f32::max));
    (a, worst.fold(0.0, f32::max), (sa.time - sb.time).abs())
}

#[test]
fn split_passes_step_like_the_fused_ones_within_a_browsers_limits() {
    let Some(small) = limited(BROWSER_STORAGE) else { return };
    let full = crate::support::gpu::context().expect("an adapter");
    assert!(small.storage_per_stage() == BROWSER_STORAGE && full.storage_per_stage() > BROWSER_STORAGE);
    for name in ["dam-break-2d.toml", "thesis-3d.toml", "default.toml"] {
        let scene = shipped(name).with_particles(3000).expect("a scaled scene");
        let (p, points) = (Params::new(&scene), init::lattice_points(&scene));
        let (a, worst, _) = twenty_steps(solver(&small, &p, &points).unwrap(), solver(&full, &p, &points).unwrap());
        println!("{name}: {} particles, 20 steps, worst position difference {worst:e} m", points.len());
        // The same arithmetic in another dispatch: equal, up to the grid's atomics'
        // order within a cell (sums in another order, a few ulps).
        assert!(worst <= 1e-5, "{name}: split and fused steps differ by {worst} m");
        let passes = SurfacePasses::new(&a, &Preset::Fluid.params(), &Options::default());
        assert!(passes.is_ok(), "{name}: the surface passes do not fit {BROWSER_STORAGE} storage buffers");
    }
}

#[test]
fn dfsph_steps_within_a_browsers_limits_and_names_what_it_needs_below_them() {
    let Some(small) = limited(BROWSER_STORAGE) else { return };
    let full = crate::support::gpu::context().expect("an adapter");
    let scene = dfsph_blob();
    let (p, points) = (Params::new(&scene), init::lattice_points(&scene));
    let (_, worst, dt) = twenty_steps(solver(&small, &p, &points).unwrap(), solver(&full, &p, &points).unwrap());
    println!(
        "DFSPH within {BROWSER_STORAGE}: {} particles, 20 steps, worst position difference {worst:e} m",
        points.len()
    );
    assert!(dt <= 1e-6 && worst <= 1e-5, "DFSPH within {BROWSER_STORAGE} and on the full device differ: {worst} m");
    let fewer = limited(dfsph::STORAGE - 1).expect("an adapter");
    match solver(&fewer, &p, &points) {
        Err(e @ GpuError::Bindings { needed: dfsph::STORAGE, .. }) => {
            assert!(e.to_string().contains(&format!("{} storage buffers", dfsph::STORAGE)), "{e}")
        }
        Err(e) => panic!("another error: {e}"),
        Ok(_) => panic!("DFSPH built within {} storage buffers", dfsph::STORAGE - 1),
    }
}
