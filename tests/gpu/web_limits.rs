//! The passes a browser runs, on a device that grants what Chromium on SwiftShader does:
//! 10 storage buffers a shader stage (docs/web.md). Density and scatter split there;
//! the split steps must give the same particles as the one-dispatch passes, and DFSPH,
//! which cannot split, is refused by name.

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

#[test]
fn split_passes_step_like_the_fused_ones_within_a_browsers_limits() {
    let Some(small) = limited(BROWSER_STORAGE) else { return };
    let full = crate::support::gpu::context().expect("an adapter");
    assert!(small.storage_per_stage() == BROWSER_STORAGE && full.storage_per_stage() > BROWSER_STORAGE);
    for name in ["dam-break-2d.toml", "thesis-3d.toml", "default.toml"] {
        let scene = shipped(name).with_particles(3000).expect("a scaled scene");
        let (p, points) = (Params::new(&scene), init::lattice_points(&scene));
        let (mut a, mut b) = (solver(&small, &p, &points).unwrap(), solver(&full, &p, &points).unwrap());
        a.advance(20).unwrap();
        b.advance(20).unwrap();
        let (sa, sb) = (a.state().unwrap(), b.state().unwrap());
        let worst = sa.pos.iter().zip(&sb.pos).map(|(x, y)| (0..3).map(|k| (x[k] - y[k]).abs()).fold(0.0, f32::max));
        let worst = worst.fold(0.0, f32::max);
        println!("{name}: {} particles, 20 steps, worst position difference {worst:e} m", points.len());
        // The same arithmetic in another dispatch: equal, up to the grid's atomics'
        // order within a cell (sums in another order, a few ulps).
        assert!(worst <= 1e-5, "{name}: split and fused steps differ by {worst} m");
        let passes = SurfacePasses::new(&a, &Preset::Fluid.params(), &Options::default());
        assert!(passes.is_ok(), "{name}: the surface passes do not fit {BROWSER_STORAGE} storage buffers");
    }
}

#[test]
fn dfsph_names_the_storage_buffers_it_needs() {
    let Some(small) = limited(BROWSER_STORAGE) else { return };
    let scene = dfsph_blob();
    let (p, points) = (Params::new(&scene), init::lattice_points(&scene));
    match solver(&small, &p, &points) {
        Err(e @ GpuError::Bindings { needed: dfsph::STORAGE, max: BROWSER_STORAGE, .. }) => {
            assert!(e.to_string().contains("19 storage buffers"), "{e}")
        }
        Err(e) => panic!("another error: {e}"),
        Ok(_) => panic!("DFSPH built within {BROWSER_STORAGE} storage buffers"),
    }
    // And the figure it names is enough.
    let exact = limited(dfsph::STORAGE).expect("an adapter");
    if let Err(e) = solver(&exact, &p, &points) {
        panic!("DFSPH does not fit the {} storage buffers it names: {e}", dfsph::STORAGE);
    }
}
