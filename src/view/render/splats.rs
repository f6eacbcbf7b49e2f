//! The surface as instanced oriented splats (shaders/view/splats.wgsl), and the spray
//! as droplets (lit spheres, shaders/view/droplets.wgsl), drawn with `draw_indirect`
//! from any producer's surfel and indirect-argument buffers, no readback
//! (docs/viewer.md).

use super::{PipelineContext, PipelineDesc, VIEW_COMMON, VIEW_SPHERE};
use crate::gpu::shader::{SURFEL, ShaderSource};

pub const SHADER: ShaderSource = ShaderSource {
    name: "view/splats.wgsl",
    includes: &[&VIEW_COMMON, &SURFEL],
    body: include_str!("../../../shaders/view/splats.wgsl"),
};

pub const DROPLETS: ShaderSource = ShaderSource {
    name: "view/droplets.wgsl",
    includes: &[&VIEW_SPHERE, &SURFEL],
    body: include_str!("../../../shaders/view/droplets.wgsl"),
};

/// The surface passes' `struct Surfel` (32 bytes), which the splats draw.
pub use crate::surface::Surfel;

/// A surfel array (read-only storage) and its `DrawIndirectArgs` (4 vertices, one
/// instance per surfel).
pub struct SurfelSource<'a> {
    pub surfels: &'a wgpu::Buffer,
    pub indirect: &'a wgpu::Buffer,
}

pub struct SplatPass {
    layout: wgpu::BindGroupLayout,
    opaque: wgpu::RenderPipeline,
    diffuse: wgpu::RenderPipeline,
    droplets: wgpu::RenderPipeline,
}

impl SplatPass {
    pub fn new(ctx: &PipelineContext) -> Self {
        let layout = ctx.device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("surfels"),
            entries: &[wgpu::BindGroupLayoutEntry {
                binding: 0,
                visibility: wgpu::ShaderStages::VERTEX,
                ty: wgpu::BindingType::Buffer {
                    ty: wgpu::BufferBindingType::Storage { read_only: true },
                    has_dynamic_offset: false,
                    min_binding_size: None,
                },
                count: None,
            }],
        });
        let module = ctx.module(&SHADER);
        let pl = ctx.layout("splats", &[&layout]);
        let droplet_module = ctx.module(&DROPLETS);
        let make = |label, module, fs, blend| {
            ctx.pipeline(PipelineDesc {
                label,
                module,
                layout: &pl,
                vs: "vs",
                fs,
                buffers: &[],
                topology: wgpu::PrimitiveTopology::TriangleStrip,
                blend,
            })
        };
        let opaque = make("splats opaque", &module, "opaque_fs", false);
        let diffuse = make("splats diffuse", &module, "diffuse_fs", true);
        let droplets = make("droplets", &droplet_module, "fs", false);
        Self { layout, opaque, diffuse, droplets }
    }

    pub fn draw(&self, device: &wgpu::Device, pass: &mut wgpu::RenderPass<'_>, s: &SurfelSource, diffuse: bool) {
        self.draw_with(device, pass, s, if diffuse { &self.diffuse } else { &self.opaque });
    }

    /// The spray's droplets: a lit sphere of each one's radius.
    pub fn draw_droplets(&self, device: &wgpu::Device, pass: &mut wgpu::RenderPass<'_>, s: &SurfelSource) {
        self.draw_with(device, pass, s, &self.droplets);
    }

    fn draw_with(
        &self,
        device: &wgpu::Device,
        pass: &mut wgpu::RenderPass<'_>,
        s: &SurfelSource,
        pipe: &wgpu::RenderPipeline,
    ) {
        let group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("surfels"),
            layout: &self.layout,
            entries: &[wgpu::BindGroupEntry { binding: 0, resource: s.surfels.as_entire_binding() }],
        });
        pass.set_pipeline(pipe);
        pass.set_bind_group(1, &group, &[]);
        pass.draw_indirect(s.indirect, 0);
    }
}
