//! Stage `spray` (shaders/spray.wgsl): one thread per sorted particle, flagging the
//! particles with too few neighbours to carry the surface and appending them as
//! droplets, and flagging the rim (the CPU twin: src/surface/spray.rs).

use super::append::{AppendPass, Threads};
use super::buffers::{SurfaceInputs, SurfelBuffers};
use super::context::Context;
use super::pipeline::Bind;
use super::shader::{COMMON, FIELD, SURFELS, ShaderSource, Specialisation};

pub const SHADER: ShaderSource = ShaderSource {
    name: "spray.wgsl",
    includes: &[&COMMON, &FIELD, &SURFELS],
    body: include_str!("../../shaders/spray.wgsl"),
};

/// The pass over `n` particles; written here per sorted particle: `flags` (one u32)
/// and `field` (one vec4: the position and the volume the fields sum, 0 for spray).
pub fn pass(
    ctx: &Context,
    spec: Specialisation,
    i: &SurfaceInputs,
    [flags, field]: [&wgpu::Buffer; 2],
    out: &SurfelBuffers,
    n: u32,
) -> AppendPass {
    let extra = [Bind::ReadWrite(flags), Bind::ReadWrite(field)];
    AppendPass::new(ctx, &SHADER, spec, i, &extra, out, Threads::Direct(n))
}
