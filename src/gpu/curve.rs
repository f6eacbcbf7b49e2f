//! Stage `curve` (shaders/curve.wgsl): the 2D level curve, one thread per grid corner,
//! appending segments as surfels (the CPU twin: src/surface/curve.rs).

use super::append::{AppendPass, Threads};
use super::buffers::{SurfaceInputs, SurfelBuffers};
use super::context::Context;
use super::pipeline::Bind;
use super::shader::{COMMON, CONTAINER, FIELD, SURFELS, ShaderSource, Specialisation};

pub const SHADER: ShaderSource = ShaderSource {
    name: "curve.wgsl",
    includes: &[&COMMON, &CONTAINER, &FIELD, &SURFELS],
    body: include_str!("../../shaders/curve.wgsl"),
};

/// The pass over the (res + 1)² corners of a res × res grid; `spray`: the spray
/// pass's flags.
pub fn pass(
    ctx: &Context,
    spec: Specialisation,
    i: &SurfaceInputs,
    field: &wgpu::Buffer,
    out: &SurfelBuffers,
    res: u32,
) -> AppendPass {
    AppendPass::new(ctx, &SHADER, spec, i, &[Bind::Read(field)], out, Threads::Direct((res + 1) * (res + 1)))
}
