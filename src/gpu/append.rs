//! The shape both extraction stages share (marching spheres in 3D, the level curve in
//! 2D): `main` appends surfels through an atomic counter, one thread per work item,
//! then `finish` (one workgroup) turns the count into the indirect draw arguments.

use super::buffers::{SurfaceInputs, SurfelBuffers};
use super::context::Context;
use super::pipeline::{Bind, bind, dispatch, pipeline};
use super::shader::{ShaderSource, Specialisation};

pub struct AppendPass {
    main: wgpu::ComputePipeline,
    finish: wgpu::ComputePipeline,
    bg: wgpu::BindGroup,
    threads: Threads,
}

/// How many threads `main` runs.
pub enum Threads {
    Direct(u32),
    /// As many as the dispatch arguments at the buffer's start say (written on the GPU).
    Indirect(wgpu::Buffer),
}

impl AppendPass {
    /// Binds the surface inputs, then `extra`, then the surfel outputs, in the order the
    /// stage's shader declares them.
    pub fn new(
        ctx: &Context,
        src: &ShaderSource,
        spec: Specialisation,
        i: &SurfaceInputs,
        extra: &[Bind<'_>],
        out: &SurfelBuffers,
        threads: Threads,
    ) -> Self {
        use Bind::*;
        let label = src.name.trim_end_matches(".wgsl");
        let mut bindings = vec![Uniform(i.sim), Uniform(i.surf), Read(i.start), Read(i.pos_s), Read(i.rho_s)];
        bindings.extend_from_slice(extra);
        bindings.extend([
            ReadWriteFirst(&out.surfels, out.bound_bytes()),
            ReadWrite(&out.counter),
            ReadWrite(&out.indirect),
        ]);
        let (bgl, bg) = bind(ctx, label, &bindings);
        Self {
            main: pipeline(ctx, src, "main", spec, &bgl),
            finish: pipeline(ctx, src, "finish", spec, &bgl),
            bg,
            threads,
        }
    }

    pub fn encode(&self, pass: &mut wgpu::ComputePass<'_>) {
        match &self.threads {
            Threads::Direct(n) => dispatch(pass, &self.main, &self.bg, &[], *n),
            Threads::Indirect(args) => {
                pass.set_pipeline(&self.main);
                pass.set_bind_group(0, &self.bg, &[]);
                pass.dispatch_workgroups_indirect(args, 0);
            }
        }
        pass.set_pipeline(&self.finish);
        pass.dispatch_workgroups(1, 1, 1);
    }
}
