//! The benchmark scenes: a block of water at a chosen particle count, and the same
//! block with a dormant central-force phase (it never switches on while timed), so
//! the two differ only by the code the plan compiles in.

use crate::scene::{CentralForce, Scene, SceneError};

const BLOCK: &str = include_str!("scenes/bench-block.toml");

/// The block with about `n` particles: spacing from the block's volume, h = 2 ×
/// spacing, dt = 0.2 h / 20 m/s.
pub fn block(n: u64) -> Result<Scene, SceneError> {
    let mut s = Scene::parse(BLOCK, "<bench block>")?;
    let volume = 0.9 * 0.4 * 0.9;
    let spacing = (volume / n.max(1) as f64).cbrt();
    s.fluid.spacing = spacing;
    s.sph.h = 2.0 * spacing;
    s.dt = 0.2 * s.sph.h / 20.0;
    s.title = format!("bench block {n}");
    s.validated(&format!("bench block of {n} particles"))
}

/// The block with a central-force phase far beyond the timed steps.
pub fn block_with_dormant_central_force(n: u64) -> Result<Scene, SceneError> {
    let mut s = block(n)?;
    s.timeline.central_force = vec![CentralForce {
        start: 1e6,
        end: 2e6,
        force: 1.0,
        radius: 2.0,
        centre: vec![0.5, 0.5, 0.5],
        friction: 0.001,
    }];
    s.validated("bench block with a dormant central force")
}
