//! Shared by the GPU tests: the device (a failure under CI, a skip elsewhere) and
//! test scenes.

#![allow(dead_code)]

use sphview::gpu::Context;
use sphview::scene::Scene;
use std::sync::Arc;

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
/// `dim` dimensions, with the given kernel set and viscosity; gravity on, or the central
/// force on; `thesis`: Müller's pressure force and walls that do not count in the
/// density, else the symmetric force and wall density (docs/model.md).
pub fn block_scene(dim: u32, kernel: &str, viscosity: &str, central: bool, thesis: bool) -> Scene {
    let (min, max, spacing, h) = if dim == 3 {
        ("[0.1, 0.0, 0.1]", "[0.9, 0.5, 0.5]", 0.025, 0.05)
    } else {
        ("[0.05, 0.0]", "[0.95, 0.45]", 0.006, 0.012)
    };
    let (force, wall_density) = if thesis { ("muller", false) } else { ("symmetric", true) };
    let cmin = if dim == 3 { "[0.0, 0.0, 0.0]" } else { "[0.0, 0.0]" };
    let cmax = if dim == 3 { "[1.0, 1.0, 1.0]" } else { "[1.0, 1.0]" };
    let centre = if dim == 3 { "[0.5, 0.5, 0.5]" } else { "[0.5, 0.5]" };
    let h = if kernel == "bspline" { h / 2.0 } else { h };
    let timeline = if central {
        format!(
            "[timeline]\ngravity = [[0.0, 9.81]]\n[[timeline.central_force]]\nstart = 0.0\nend = 10.0\n\
             force = 0.01\nradius = 2.0\ncentre = {centre}\nfriction = 0.001\n"
        )
    } else {
        "[timeline]\ngravity = [[0.0, 9.81]]\nbox_angle = [[0.0, 30.0]]\n".to_string()
    };
    let text = format!(
        "title = \"gpu parity\"\ndimension = {dim}\nduration = 1.0\ndt = 0.0002\nv_max = 10.0\n\
         [container]\nmin = {cmin}\nmax = {cmax}\ncorner_radius = 0.05\n\
         [fluid]\nspacing = {spacing}\nrest_density = 1000.0\njitter = 0.2\nseed = 7\n\
         [[fluid.block]]\nmin = {min}\nmax = {max}\n\
         [sph]\nh = {h}\nkernel = \"{kernel}\"\neos = {{ kind = \"linear\", k = 400.0 }}\nviscosity = {viscosity}\n\
         pressure_force = \"{force}\"\n\
         [wall]\nstiffness = 500000.0\ndamping_ratio = 0.2\ndensity = {wall_density}\n{timeline}"
    );
    match Scene::parse(&text, "gpu parity") {
        Ok(s) => s,
        Err(e) => panic!("test scene: {e}"),
    }
}
