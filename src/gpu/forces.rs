//! Stage `forces` (shaders/forces.wgsl): the acceleration of each sorted particle;
//! gravity and the central force come from the step's uniform entry.

use super::buffers::Buffers;
use super::{Bind, Context, ShaderSource, Specialisation, bind_group, dispatch, layout, pipeline};

pub const SHADER: ShaderSource = ShaderSource {
    name: "forces.wgsl",
    includes: &["kernels.wgsl", "container.wgsl", "neighbours.wgsl"],
    body: include_str!("../../shaders/forces.wgsl"),
};

pub struct ForcesPass {
    pipe: wgpu::ComputePipeline,
    bg: wgpu::BindGroup,
    n: u32,
}

impl ForcesPass {
    pub fn new(ctx: &Context, spec: Specialisation, b: &Buffers) -> Self {
        use Bind::*;
        let mut binds = vec![Uniform, StepUniform];
        binds.extend([Read; 4]);
        binds.extend([ReadWrite, Read, Read, Read, Read]);
        let bgl = layout(ctx, "forces", &binds);
        let bg = bind_group(
            ctx,
            "forces",
            &bgl,
            &[
                (&b.sim, None),
                (&b.steps, Some(b.step_size)),
                (&b.count, None),
                (&b.cell_s, None),
                (&b.xq_s, None),
                (&b.vr_s, None),
                (&b.accel, None),
                (&b.wall_s, None),
                (&b.nbr, None),
                (&b.nbr_hi, None),
                (&b.nbr_count, None),
            ],
        );
        Self { pipe: pipeline(ctx, &SHADER, "main", spec, &bgl), bg, n: b.n }
    }

    /// `offset`: the byte offset of this step's entry in the step uniform.
    pub fn encode(&self, pass: &mut wgpu::ComputePass<'_>, offset: u32) {
        dispatch(pass, &self.pipe, &self.bg, &[offset], self.n);
    }
}
