//! Stage `forces` (shaders/forces.wgsl): the acceleration of each sorted particle;
//! gravity and the central force come from the step's uniform entry.

use super::buffers::SolverBuffers;
use super::context::Context;
use super::pipeline::{Bind, bind, dispatch, pipeline};
use super::shader::{COMMON, KERNELS, NEIGHBOURS, ShaderSource, Specialisation, WALK};

pub const SHADER: ShaderSource = ShaderSource {
    name: "forces.wgsl",
    includes: &[&COMMON, &KERNELS, &NEIGHBOURS, &WALK],
    body: include_str!("../../shaders/forces.wgsl"),
};

pub struct ForcesPass {
    pipe: wgpu::ComputePipeline,
    bg: wgpu::BindGroup,
    n: u32,
}

impl ForcesPass {
    pub fn new(ctx: &Context, spec: Specialisation, b: &SolverBuffers) -> Self {
        use Bind::*;
        let (bgl, bg) = bind(
            ctx,
            "forces",
            &[
                Uniform(&b.sim),
                StepUniform(&b.steps, b.step_size),
                Read(&b.count),
                Read(&b.cell_s),
                Read(&b.xq_s),
                Read(&b.vr_s),
                ReadWrite(&b.accel),
                Read(&b.wall_s),
                Read(&b.nbr),
                Read(&b.nbr_hi),
                Read(&b.nbr_count),
            ],
        );
        Self { pipe: pipeline(ctx, &SHADER, "main", spec, &bgl), bg, n: b.n }
    }

    /// `offset`: the byte offset of this step's entry in the step uniform.
    pub fn encode(&self, pass: &mut wgpu::ComputePass<'_>, offset: u32) {
        dispatch(pass, &self.pipe, &self.bg, &[offset], self.n);
    }
}
