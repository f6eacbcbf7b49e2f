//! Stage `spheres` (shaders/spheres.wgsl): marching spheres, one thread per (carrier,
//! template point), appending surfels (the CPU twin: src/surface/spheres.rs).

use super::append::{AppendPass, Threads};
use super::buffers::{SurfaceInputs, SurfelBuffers};
use super::context::Context;
use super::pipeline::Bind;
use super::shader::{COMMON, CONTAINER, FIELD, SURFELS, ShaderSource, Specialisation};

pub const SHADER: ShaderSource = ShaderSource {
    name: "spheres.wgsl",
    includes: &[&COMMON, &CONTAINER, &FIELD, &SURFELS],
    body: include_str!("../../shaders/spheres.wgsl"),
};

/// The pass over the carriers' template points: `points` is the template, `field` what
/// the spray stage wrote for the fields, `carriers` and `args` the carriers stage's list
/// and dispatch.
pub fn pass(
    ctx: &Context,
    spec: Specialisation,
    i: &SurfaceInputs,
    [points, field, carriers, args]: [&wgpu::Buffer; 4],
    out: &SurfelBuffers,
) -> AppendPass {
    let extra = [Bind::Read(points), Bind::Read(field), Bind::Read(carriers), Bind::Read(args)];
    AppendPass::new(ctx, &SHADER, spec, i, &extra, out, Threads::Indirect(args.clone()))
}
