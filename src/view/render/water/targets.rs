//! The water passes' textures at one picture size and their bind groups, and the
//! render passes over them.

use super::{DIST_FORMAT, THICK_FORMAT};

pub struct Targets {
    pub size: [u32; 2],
    /// The splats' distance, then the filter's ping-pong (x: 0 → 1, y: 1 → 0).
    pub dist: [wgpu::TextureView; 2],
    pub thick: wgpu::TextureView,
    /// The scene behind the water.
    pub scene: wgpu::TextureView,
    /// The screen passes' bindings reading `dist[0]` and `dist[1]`.
    pub groups: [wgpu::BindGroup; 2],
}

impl Targets {
    pub fn new(
        device: &wgpu::Device,
        size: [u32; 2],
        scene_format: wgpu::TextureFormat,
        layout: &wgpu::BindGroupLayout,
        uniform: &wgpu::Buffer,
        sampler: &wgpu::Sampler,
    ) -> Self {
        let usage = wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::TEXTURE_BINDING;
        let texture = |label, format| super::super::picture_texture(device, label, size, format, usage);
        let dist = [texture("water distance", DIST_FORMAT), texture("water distance filtered", DIST_FORMAT)];
        let thick = texture("water thickness", THICK_FORMAT);
        let scene = texture("water scene behind", scene_format);
        let group = |d: &wgpu::TextureView| {
            device.create_bind_group(&wgpu::BindGroupDescriptor {
                label: Some("water screen"),
                layout,
                entries: &[
                    wgpu::BindGroupEntry { binding: 0, resource: uniform.as_entire_binding() },
                    wgpu::BindGroupEntry { binding: 1, resource: wgpu::BindingResource::TextureView(d) },
                    wgpu::BindGroupEntry { binding: 2, resource: wgpu::BindingResource::TextureView(&thick) },
                    wgpu::BindGroupEntry { binding: 3, resource: wgpu::BindingResource::TextureView(&scene) },
                    wgpu::BindGroupEntry { binding: 4, resource: wgpu::BindingResource::Sampler(sampler) },
                ],
            })
        };
        let groups = [group(&dist[0]), group(&dist[1])];
        Self { size, dist, thick, scene, groups }
    }
}

/// A render pass that clears `view` to `clear` (and `depth`, when given, to 1).
pub fn pass<'e>(
    enc: &'e mut wgpu::CommandEncoder,
    label: &str,
    view: &wgpu::TextureView,
    clear: wgpu::Color,
    depth: Option<&wgpu::TextureView>,
) -> wgpu::RenderPass<'e> {
    enc.begin_render_pass(&wgpu::RenderPassDescriptor {
        label: Some(label),
        color_attachments: &[Some(wgpu::RenderPassColorAttachment {
            view,
            depth_slice: None,
            resolve_target: None,
            ops: wgpu::Operations { load: wgpu::LoadOp::Clear(clear), store: wgpu::StoreOp::Store },
        })],
        depth_stencil_attachment: depth.map(|view| wgpu::RenderPassDepthStencilAttachment {
            view,
            depth_ops: Some(wgpu::Operations { load: wgpu::LoadOp::Clear(1.0), store: wgpu::StoreOp::Store }),
            stencil_ops: None,
        }),
        timestamp_writes: None,
        occlusion_query_set: None,
        multiview_mask: None,
    })
}
