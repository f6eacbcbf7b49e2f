//! The shape both extraction stages share (marching spheres in 3D, the level curve in
//! 2D): `main` appends surfels through an atomic counter, one thread per work item,
//! then `finish` (one workgroup) turns the count into the indirect draw arguments.

use super::buffers::{Inputs, SurfelBuffers};
use super::{Bind, Context, ShaderSource, Specialisation, bind_group, dispatch, layout, pipeline};

pub struct AppendPass {
    main: wgpu::ComputePipeline,
    finish: wgpu::ComputePipeline,
    bg: wgpu::BindGroup,
    threads: u32,
}

impl AppendPass {
    /// Binds the surface inputs, then `extra` (read-only), then the surfel outputs, in
    /// the order the stage's shader declares them.
    pub fn new(
        ctx: &Context,
        src: &ShaderSource,
        spec: Specialisation,
        i: &Inputs,
        extra: &[&wgpu::Buffer],
        out: &SurfelBuffers,
        threads: u32,
    ) -> Self {
        use Bind::*;
        let label = src.name.trim_end_matches(".wgsl");
        let mut binds = vec![Uniform, Uniform, Read, Read, Read];
        binds.extend(extra.iter().map(|_| Read));
        binds.extend([ReadWrite; 3]);
        let bgl = layout(ctx, label, &binds);
        let mut entries = vec![(i.sim, None), (i.surf, None), (i.start, None), (i.pos_s, None), (i.rho_s, None)];
        entries.extend(extra.iter().map(|&b| (b, None)));
        entries.extend([(&out.surfels, Some(out.bound_bytes())), (&out.counter, None), (&out.indirect, None)]);
        let bg = bind_group(ctx, label, &bgl, &entries);
        Self {
            main: pipeline(ctx, src, "main", spec, &bgl),
            finish: pipeline(ctx, src, "finish", spec, &bgl),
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
