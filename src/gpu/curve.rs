//! Stage `curve` (shaders/curve.wgsl): the 2D level curve, one thread per grid corner,
//! appending segments as surfels (the CPU twin: src/surface/curve.rs).

use super::surface::{Inputs, SurfelBuffers};
use super::{Bind, Context, ShaderSource, Specialisation, bind_group, dispatch, layout, pipeline};

pub const SHADER: ShaderSource = ShaderSource {
    name: "curve.wgsl",
    includes: &["kernels.wgsl", "container.wgsl", "neighbours.wgsl", "field.wgsl", "surfels.wgsl"],
    body: include_str!("../../shaders/curve.wgsl"),
};

pub struct CurvePass {
    main: wgpu::ComputePipeline,
    finish: wgpu::ComputePipeline,
    bg: wgpu::BindGroup,
    corners: u32,
}

impl CurvePass {
    pub fn new(ctx: &Context, spec: Specialisation, i: &Inputs, out: &SurfelBuffers, res: u32) -> Self {
        use Bind::*;
        let bgl = layout(ctx, "curve", &[Uniform, Uniform, Read, Read, Read, ReadWrite, ReadWrite, ReadWrite]);
        let bg = bind_group(
            ctx,
            "curve",
            &bgl,
            &[
                (i.sim, None),
                (i.surf, None),
                (i.start, None),
                (i.pos_s, None),
                (i.rho_s, None),
                (&out.surfels, Some(out.bound_bytes())),
                (&out.counter, None),
                (&out.indirect, None),
            ],
        );
        Self {
            main: pipeline(ctx, &SHADER, "main", spec, &bgl),
            finish: pipeline(ctx, &SHADER, "finish", spec, &bgl),
            bg,
            corners: (res + 1) * (res + 1),
        }
    }

    pub fn encode(&self, pass: &mut wgpu::ComputePass<'_>) {
        dispatch(pass, &self.main, &self.bg, &[], self.corners);
        pass.set_pipeline(&self.finish);
        pass.dispatch_workgroups(1, 1, 1);
    }
}
