//! The GPU tests' adapter (a failure under CI, a skip elsewhere) and their resting block.

use super::scenes::{Raw, linear, resting};
use sphview::gpu::Context;
use sphview::scene::Scene;
use std::sync::Arc;

/// Müller's viscosity as the GPU tests use it.
pub const LAPLACIAN: &str = "{ kind = \"laplacian\", mu = 0.5 }";
/// Monaghan's artificial viscosity as the GPU tests use it.
pub const MONAGHAN: &str = "{ kind = \"monaghan\", alpha = 0.01, beta = 0.0, eta2 = 0.01 }";

/// The environment's adapter. Without one: panics when `CI` is set (CI must run the
/// GPU tests on lavapipe), otherwise prints why and returns None so the test skips.
pub fn context() -> Option<Arc<Context>> {
    match Context::new() {
        Ok(c) => Some(Arc::new(c)),
        Err(e) if std::env::var_os("CI").is_some() => panic!("CI is set and {e}"),
        Err(e) => {
            eprintln!("skipping GPU test: {e}");
            None
        }
    }
}

/// A jittered block of fluid resting on the floor of a unit box (≥ 4096 particles), in
/// `dim` dimensions, with the given kernel set and viscosity (an inline TOML table);
/// gravity on, the box turning to 30° or, `central`, the central force on; `thesis`:
/// Müller's pressure force and walls that do not count in the density, else the
/// symmetric force and wall density (docs/model.md).
pub fn block_scene(dim: u32, kernel: &str, viscosity: &str, central: bool, thesis: bool) -> Scene {
    let (min, max, spacing, h): (&[f64], &[f64], f64, f64) = if dim == 3 {
        (&[0.1, 0.0, 0.1], &[0.9, 0.5, 0.5], 0.025, 0.05)
    } else {
        (&[0.05, 0.0], &[0.95, 0.45], 0.006, 0.012)
    };
    let h = if kernel == "bspline" { h / 2.0 } else { h };
    let (force, wall_density) = if thesis { ("muller", false) } else { ("symmetric", true) };
    let s = resting(dim)
        .set("title", "gpu parity")
        .set("dt", 0.0002)
        .set("v_max", 10.0)
        .set("fluid.spacing", spacing)
        .set("fluid.jitter", 0.2)
        .set("fluid.seed", 7)
        .block(min, max)
        .set("sph.h", h)
        .set("sph.kernel", kernel)
        .set("sph.eos", linear(400.0))
        .set("sph.viscosity", Raw(viscosity.to_string()))
        .set("sph.pressure_force", force)
        .set("wall.density", wall_density);
    let s = if central {
        s.add("timeline.central_force")
            .last("start", 0.0)
            .last("end", 10.0)
            .last("force", 0.01)
            .last("radius", 2.0)
            .last("centre", vec![0.5; dim as usize].as_slice())
            .last("friction", 0.001)
    } else {
        s.set("timeline.box_angle", [[0.0, 30.0]])
    };
    s.scene("gpu parity")
}
