//! The water passes' textures and buffers at one picture size, their bind groups, and
//! the render passes over them.

use super::DIST_FORMAT;

/// The thickness grid's size for a picture of `size`: half of it on each side, rounded up.
pub fn thickness_size(size: [u32; 2]) -> [u32; 2] {
    size.map(|s| s.div_ceil(2))
}

pub struct Targets {
    pub size: [u32; 2],
    /// The resolved distance, then the filter's ping-pong (x: 0 → 1, y: 1 → 0).
    pub dist: [wgpu::TextureView; 2],
    /// The splats' nearest distance per pixel (inverted f32 bits, 0 = none).
    pub dist_bits: wgpu::Buffer,
    /// The splats' weights per pixel of the thickness grid, in fixed point.
    pub thick_sum: wgpu::Buffer,
    /// The scene behind the water.
    pub scene: wgpu::TextureView,
    /// The screen passes' bindings reading `dist[0]` and `dist[1]`.
    pub groups: [wgpu::BindGroup; 2],
    /// The splats' binding.
    pub splats: wgpu::BindGroup,
}

impl Targets {
    /// `layouts`: the screen passes' and the splats'.
    pub fn new(
        device: &wgpu::Device,
        size: [u32; 2],
        scene_format: wgpu::TextureFormat,
        layouts: [&wgpu::BindGroupLayout; 2],
        uniform: &wgpu::Buffer,
        sampler: &wgpu::Sampler,
    ) -> Self {
        let usage = wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::TEXTURE_BINDING;
        let texture = |label, format| super::super::picture_texture(device, label, size, format, usage);
        let dist = [texture("water distance", DIST_FORMAT), texture("water distance filtered", DIST_FORMAT)];
        let scene = texture("water scene behind", scene_format);
        let storage = |label, pixels: [u32; 2]| {
            device.create_buffer(&wgpu::BufferDescriptor {
                label: Some(label),
                size: 4 * u64::from(pixels[0]) * u64::from(pixels[1]),
                usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::COPY_SRC,
                mapped_at_creation: false,
            })
        };
        let dist_bits = storage("water splat distance", size);
        let thick_sum = storage("water splat thickness", thickness_size(size));
        let group = |d: &wgpu::TextureView| {
            device.create_bind_group(&wgpu::BindGroupDescriptor {
                label: Some("water screen"),
                layout: layouts[0],
                entries: &[
                    wgpu::BindGroupEntry { binding: 0, resource: uniform.as_entire_binding() },
                    wgpu::BindGroupEntry { binding: 1, resource: wgpu::BindingResource::TextureView(d) },
                    wgpu::BindGroupEntry { binding: 2, resource: wgpu::BindingResource::TextureView(&scene) },
                    wgpu::BindGroupEntry { binding: 3, resource: wgpu::BindingResource::Sampler(sampler) },
                    wgpu::BindGroupEntry { binding: 4, resource: dist_bits.as_entire_binding() },
                    wgpu::BindGroupEntry { binding: 5, resource: thick_sum.as_entire_binding() },
                ],
            })
        };
        let groups = [group(&dist[0]), group(&dist[1])];
        let splats = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("water splats"),
            layout: layouts[1],
            entries: &[
                wgpu::BindGroupEntry { binding: 0, resource: uniform.as_entire_binding() },
                wgpu::BindGroupEntry { binding: 1, resource: dist_bits.as_entire_binding() },
                wgpu::BindGroupEntry { binding: 2, resource: thick_sum.as_entire_binding() },
            ],
        });
        Self { size, dist, dist_bits, thick_sum, scene, groups, splats }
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
