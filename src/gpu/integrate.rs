//! Stage `integrate` (shaders/integrate.wgsl + container.wgsl): leapfrog, v_max,
//! friction, exact collision and wall response; writes the primary buffers.

use super::buffers::SolverBuffers;
use super::context::Context;
use super::pipeline::{Bind, bind, dispatch, pipeline};
use super::shader::{COMMON, CONTAINER, ShaderSource, Specialisation};

pub const SHADER: ShaderSource = ShaderSource {
    name: "integrate.wgsl",
    includes: &[&COMMON, &CONTAINER],
    body: include_str!("../../shaders/integrate.wgsl"),
};

pub struct IntegratePass {
    pipe: wgpu::ComputePipeline,
    bg: wgpu::BindGroup,
    n: u32,
}

impl IntegratePass {
    pub fn new(ctx: &Context, spec: Specialisation, b: &SolverBuffers) -> Self {
        use Bind::*;
        let (bgl, bg) = bind(
            ctx,
            "integrate",
            &[
                Uniform(&b.sim),
                StepUniform(&b.steps, b.step_size),
                Read(&b.pos_s),
                Read(&b.vel_s),
                Read(&b.id_s),
                Read(&b.accel),
                ReadWrite(&b.pos),
                ReadWrite(&b.vel),
                ReadWrite(&b.id),
            ],
        );
        Self { pipe: pipeline(ctx, &SHADER, "main", spec, &bgl), bg, n: b.n }
    }

    pub fn encode(&self, pass: &mut wgpu::ComputePass<'_>, offset: u32) {
        dispatch(pass, &self.pipe, &self.bg, &[offset], self.n);
    }
}
