//! Stage `spheres` (shaders/spheres.wgsl): marching spheres, one thread per (particle,
//! template point), appending surfels (the CPU twin: src/surface/spheres.rs).

use super::surface::{Inputs, SurfelBuffers};
use super::{Bind, Context, ShaderSource, Specialisation, bind_group, dispatch, layout, pipeline};

pub const SHADER: ShaderSource = ShaderSource {
    name: "spheres.wgsl",
    includes: &["kernels.wgsl", "container.wgsl", "neighbours.wgsl", "field.wgsl", "surfels.wgsl"],
    body: include_str!("../../shaders/spheres.wgsl"),
};

pub struct SpheresPass {
    main: wgpu::ComputePipeline,
    finish: wgpu::ComputePipeline,
    bg: wgpu::BindGroup,
    threads: u32,
}

impl SpheresPass {
    pub fn new(
        ctx: &Context,
        spec: Specialisation,
        i: &Inputs,
        points: &wgpu::Buffer,
        out: &SurfelBuffers,
        threads: u32,
    ) -> Self {
        use Bind::*;
        let bgl = layout(ctx, "spheres", &[Uniform, Uniform, Read, Read, Read, Read, ReadWrite, ReadWrite, ReadWrite]);
        let bg = bind_group(
            ctx,
            "spheres",
            &bgl,
            &[
                (i.sim, None),
                (i.surf, None),
                (i.start, None),
                (i.pos_s, None),
                (i.rho_s, None),
                (points, None),
                (&out.surfels, Some(out.bound_bytes())),
                (&out.counter, None),
                (&out.indirect, None),
            ],
        );
        Self {
            main: pipeline(ctx, &SHADER, "main", spec, &bgl),
            finish: pipeline(ctx, &SHADER, "finish", spec, &bgl),
            bg,
            threads,
        }
    }

    pub fn encode(&self, pass: &mut wgpu::ComputePass<'_>) {
        dispatch(pass, &self.main, &self.bg, &[], self.threads);
        pass.set_pipeline(&self.finish);
        pass.dispatch_workgroups(1, 1, 1);
    }
}
