//! Stage `carriers` (shaders/carriers.wgsl): one thread per sorted particle, listing
//! the particles that carry a marching-spheres template, then `finish` (one thread)
//! writes the spheres' indirect dispatch (the CPU twin: src/surface/carriers.rs).

use super::buffers::SurfaceInputs;
use super::context::Context;
use super::pipeline::{Bind, bind, dispatch, pipeline};
use super::shader::{COMMON, FIELD, ShaderSource, Specialisation};

pub const SHADER: ShaderSource = ShaderSource {
    name: "carriers.wgsl",
    includes: &[&COMMON, &FIELD],
    body: include_str!("../../shaders/carriers.wgsl"),
};

pub struct CarriersPass {
    main: wgpu::ComputePipeline,
    finish: wgpu::ComputePipeline,
    bg: wgpu::BindGroup,
    n: u32,
}

impl CarriersPass {
    /// Over `n` particles with the spray stage's `flags` and `field`; writes the list
    /// `carriers` (one u32 per particle) and `args` (the spheres' workgroups, then the count).
    pub fn new(
        ctx: &Context,
        spec: Specialisation,
        i: &SurfaceInputs,
        [flags, field, carriers, args]: [&wgpu::Buffer; 4],
        n: u32,
    ) -> Self {
        use Bind::*;
        let bindings = [
            Uniform(i.sim),
            Uniform(i.surf),
            Read(i.start),
            Read(flags),
            Read(field),
            ReadWrite(carriers),
            ReadWrite(args),
        ];
        let (bgl, bg) = bind(ctx, "carriers", &bindings);
        Self {
            main: pipeline(ctx, &SHADER, "main", spec, &bgl),
            finish: pipeline(ctx, &SHADER, "finish", spec, &bgl),
            bg,
            n,
        }
    }

    pub fn encode(&self, pass: &mut wgpu::ComputePass<'_>) {
        dispatch(pass, &self.main, &self.bg, &[], self.n);
        pass.set_pipeline(&self.finish);
        pass.dispatch_workgroups(1, 1, 1);
    }
}
