//! Particles as instanced sphere impostors (shaders/view/impostors.wgsl): four vertices
//! per particle, no vertex buffers, the particle buffers bound at group 1.

use super::{PipelineContext, PipelineDesc, VIEW_SPHERE};
use crate::gpu::particles::{ParticleBinding, ParticleLayout};
use crate::gpu::shader::ShaderSource;

pub const SHADER: ShaderSource = ShaderSource {
    name: "view/impostors.wgsl",
    includes: &[&VIEW_SPHERE],
    body: include_str!("../../../shaders/view/impostors.wgsl"),
};

pub struct Impostors {
    pipe: wgpu::RenderPipeline,
}

impl Impostors {
    pub fn new(ctx: &PipelineContext, particles: &ParticleLayout) -> Self {
        let module = ctx.module(&SHADER);
        let layout = ctx.layout("impostors", &[&particles.layout]);
        let pipe = ctx.pipeline(PipelineDesc {
            label: "impostors",
            module: &module,
            layout: &layout,
            vs: "vs",
            fs: "fs",
            buffers: &[],
            topology: wgpu::PrimitiveTopology::TriangleStrip,
            blend: false,
        });
        Self { pipe }
    }

    pub fn draw(&self, pass: &mut wgpu::RenderPass<'_>, p: &ParticleBinding) {
        if p.count == 0 {
            return;
        }
        pass.set_pipeline(&self.pipe);
        pass.set_bind_group(1, &p.group, &[]);
        pass.draw(0..4, 0..p.count);
    }
}
