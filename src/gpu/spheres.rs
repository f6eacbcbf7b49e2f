//! Stage `spheres` (shaders/spheres.wgsl): marching spheres, one thread per (particle,
//! template point), appending surfels (the CPU twin: src/surface/spheres.rs).

use super::append::AppendPass;
use super::buffers::{SurfaceInputs, SurfelBuffers};
use super::context::Context;
use super::pipeline::Bind;
use super::shader::{COMMON, CONTAINER, FIELD, SURFELS, ShaderSource, Specialisation};

pub const SHADER: ShaderSource = ShaderSource {
    name: "spheres.wgsl",
    includes: &[&COMMON, &CONTAINER, &FIELD, &SURFELS],
    body: include_str!("../../shaders/spheres.wgsl"),
};

/// The pass over `threads` = particles × template points; `points` is the template,
/// `spray` the spray pass's flags.
pub fn pass(
    ctx: &Context,
    spec: Specialisation,
    i: &SurfaceInputs,
    [points, spray]: [&wgpu::Buffer; 2],
    out: &SurfelBuffers,
    threads: u32,
) -> AppendPass {
    AppendPass::new(ctx, &SHADER, spec, i, &[Bind::Read(points), Bind::Read(spray)], out, threads)
}
