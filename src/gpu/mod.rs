//! The GPU compute path (wgpu/WGSL): the same stages as the CPU reference — `grid`
//! (cell index + count, `prefix_sum`, `scatter`), `density`, `forces`, `integrate`, and
//! the incompressible solver's `factor`, `divergence`, `time_step`, `predict`,
//! `pressure`, `advect` and `environment` (the timeline at the GPU's clock) —
//! one `.rs`/`.wgsl` pair per stage, 2D and 3D from the same sources through override
//! constants, many steps per submission. The stages import the buffers (`buffers`),
//! the shader assembly (`shader`) and the pass plumbing (`pipeline`), never this file.

pub mod advect;
pub mod append;
pub mod buffers;
pub mod carriers;
pub mod collide;
pub mod context;
pub mod curve;
pub mod density;
pub mod dfsph;
pub mod forces;
pub mod grid;
pub mod health;
pub mod integrate;
pub mod neighbours;
pub mod params;
pub mod particles;
pub mod pipeline;
pub mod prefix_sum;
pub mod scatter;
pub mod sensor;
pub mod shader;
pub mod shareable;
pub mod solver;
pub mod spheres;
pub mod spray;
pub mod surface;
pub mod timeline;

pub use context::Context;
pub use shader::{ShaderSource, Specialisation};
pub use solver::GpuSolver;

/// Every compute shader (the stages' and the collision test hook's), for the
/// validation tests.
pub const SHADERS: [ShaderSource; 22] = [
    grid::SHADER,
    prefix_sum::SHADER,
    prefix_sum::SHADER_SUBGROUPS,
    scatter::SHADER,
    scatter::WARM_SHADER,
    density::SHADER,
    density::SHADER_SPLIT,
    density::SHADER_SUBGROUPS,
    density::SHADER_SUBGROUPS_SPLIT,
    density::PACK_SHADER,
    forces::SHADER,
    integrate::SHADER,
    dfsph::SHADER,
    advect::SHADER,
    timeline::SHADER,
    collide::SHADER,
    health::SHADER,
    spheres::SHADER,
    curve::SHADER,
    spray::SHADER,
    carriers::SHADER,
    sensor::SHADER,
];
