//! Stage `integrate` (shaders/integrate.wgsl + container.wgsl): leapfrog, v_max,
//! friction, exact collision and wall response; writes the primary buffers.

use super::buffers::Buffers;
use super::{Bind, Context, ShaderSource, Specialisation, bind_group, dispatch, layout, pipeline};

pub const SHADER: ShaderSource = ShaderSource {
    name: "integrate.wgsl",
    includes: &["container.wgsl"],
    body: include_str!("../../shaders/integrate.wgsl"),
};

pub struct IntegratePass {
    pipe: wgpu::ComputePipeline,
    bg: wgpu::BindGroup,
    n: u32,
}

impl IntegratePass {
    pub fn new(ctx: &Context, spec: Specialisation, b: &Buffers) -> Self {
        use Bind::*;
        let mut binds = vec![Uniform, StepUniform];
        binds.extend([Read; 4]);
        binds.extend([ReadWrite; 3]);
        let bgl = layout(ctx, "integrate", &binds);
        let bg = bind_group(
            ctx,
            "integrate",
            &bgl,
            &[
                (&b.sim, None),
                (&b.steps, Some(b.step_size)),
                (&b.pos_s, None),
                (&b.vel_s, None),
                (&b.id_s, None),
                (&b.accel, None),
                (&b.pos, None),
                (&b.vel, None),
                (&b.id, None),
            ],
        );
        Self { pipe: pipeline(ctx, &SHADER, "main", spec, &bgl), bg, n: b.n }
    }

    pub fn encode(&self, pass: &mut wgpu::ComputePass<'_>, offset: u32) {
        dispatch(pass, &self.pipe, &self.bg, &[offset], self.n);
    }
}
