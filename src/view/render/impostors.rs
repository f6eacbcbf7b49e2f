//! Particles as spheres (3D) or discs (2D), in two steps: compute splats
//! (shaders/view/impostor_splats.wgsl, one thread per particle) find each pixel's
//! nearest particle and the bounds of the pixels they cover, then one quad over those
//! bounds inside the scene's render pass (shaders/view/impostors.wgsl) shades each
//! pixel and writes its depth. On a software
//! rasteriser a quad per particle whose fragments write their own depth cost about half
//! of the particles view's frame (docs/benchmarks.md).

use super::{PipelineContext, PipelineDesc, VIEW_COMMON, VIEW_FOOTPRINT, VIEW_SPHERE, splat_pass};
use crate::gpu::particles::{ParticleBinding, ParticleLayout};
use crate::gpu::shader::{Include, ShaderSource};
use crate::gpu::shareable::{Vec4, uniform_bytes};
use encase::ShaderType;

/// `struct Impostor`, which the splats and the resolve share.
pub const UNIFORM: Include = Include {
    name: "view/impostor_uniform.wgsl",
    text: include_str!("../../../shaders/view/impostor_uniform.wgsl"),
    needs: &[],
};

pub const SHADER: ShaderSource = ShaderSource {
    name: "view/impostors.wgsl",
    includes: &[&VIEW_SPHERE, &UNIFORM, &VIEW_FOOTPRINT],
    body: include_str!("../../../shaders/view/impostors.wgsl"),
};

pub const SPLATS: ShaderSource = ShaderSource {
    name: "view/impostor_splats.wgsl",
    includes: &[&VIEW_COMMON, &UNIFORM, &VIEW_FOOTPRINT],
    body: include_str!("../../../shaders/view/impostor_splats.wgsl"),
};

/// `struct Impostor` in shaders/view/impostor_uniform.wgsl.
#[derive(Clone, Copy, Debug, Default, PartialEq, ShaderType)]
pub struct ImpostorUniform {
    pub screen: Vec4<u32>,
}

/// The splats' buffers at one picture size and their bindings.
struct Targets {
    size: [u32; 2],
    dist_bits: wgpu::Buffer,
    owner: wgpu::Buffer,
    /// The covered pixels' bounds (impostor_splats.wgsl).
    bounds: wgpu::Buffer,
    /// The splats' (read-write) and the resolve's (read-only).
    splats: wgpu::BindGroup,
    resolve: wgpu::BindGroup,
}

pub struct Impostors {
    uniform: wgpu::Buffer,
    layouts: [wgpu::BindGroupLayout; 2],
    depth: wgpu::ComputePipeline,
    owner: wgpu::ComputePipeline,
    pipe: wgpu::RenderPipeline,
    targets: Option<Targets>,
}

fn layout(device: &wgpu::Device, label: &str, stage: wgpu::ShaderStages, read_only: bool) -> wgpu::BindGroupLayout {
    // The resolve's vertices read the bounds.
    let visibility = if read_only { stage | wgpu::ShaderStages::VERTEX } else { stage };
    let entry = |binding, ty| wgpu::BindGroupLayoutEntry {
        binding,
        visibility,
        ty: wgpu::BindingType::Buffer { ty, has_dynamic_offset: false, min_binding_size: None },
        count: None,
    };
    let storage = wgpu::BufferBindingType::Storage { read_only };
    device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
        label: Some(label),
        entries: &[entry(0, wgpu::BufferBindingType::Uniform), entry(1, storage), entry(2, storage), entry(3, storage)],
    })
}

impl Impostors {
    pub fn new(ctx: &PipelineContext, particles: &ParticleLayout) -> Self {
        let d = ctx.device;
        let uniform = d.create_buffer(&wgpu::BufferDescriptor {
            label: Some("impostors"),
            size: ImpostorUniform::min_size().get(),
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let layouts = [
            layout(d, "impostor splats", wgpu::ShaderStages::COMPUTE, false),
            layout(d, "impostor resolve", wgpu::ShaderStages::FRAGMENT, true),
        ];
        let splats = ctx.module(&SPLATS);
        let splat_layout = ctx.layout("impostor splats", &[&particles.layout, &layouts[0]]);
        let splat = |label, entry| ctx.compute(label, &splats, &splat_layout, entry);
        let module = ctx.module(&SHADER);
        let resolve_layout = ctx.layout("impostors", &[&particles.layout, &layouts[1]]);
        let pipe = ctx.pipeline(PipelineDesc {
            label: "impostors",
            module: &module,
            layout: &resolve_layout,
            vs: "vs",
            fs: "fs",
            buffers: &[],
            topology: wgpu::PrimitiveTopology::TriangleStrip,
            blend: false,
        });
        Self {
            depth: splat("impostor depth", "impostor_depth"),
            owner: splat("impostor owner", "impostor_owner"),
            uniform,
            layouts,
            pipe,
            targets: None,
        }
    }

    /// Makes the buffers for `size` when they are not of it.
    fn fit_targets(&mut self, device: &wgpu::Device, size: [u32; 2]) {
        if self.targets.as_ref().is_none_or(|t| t.size != size) {
            let buffer = |label, size| {
                device.create_buffer(&wgpu::BufferDescriptor {
                    label: Some(label),
                    size,
                    usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::COPY_SRC,
                    mapped_at_creation: false,
                })
            };
            let pixels = 4 * u64::from(size[0]) * u64::from(size[1]);
            let (dist_bits, owner) = (buffer("impostor distance", pixels), buffer("impostor owner", pixels));
            let bounds = buffer("impostor bounds", 16);
            let group = |layout| {
                device.create_bind_group(&wgpu::BindGroupDescriptor {
                    label: Some("impostors"),
                    layout,
                    entries: &[
                        wgpu::BindGroupEntry { binding: 0, resource: self.uniform.as_entire_binding() },
                        wgpu::BindGroupEntry { binding: 1, resource: dist_bits.as_entire_binding() },
                        wgpu::BindGroupEntry { binding: 2, resource: owner.as_entire_binding() },
                        wgpu::BindGroupEntry { binding: 3, resource: bounds.as_entire_binding() },
                    ],
                })
            };
            let (splats, resolve) = (group(&self.layouts[0]), group(&self.layouts[1]));
            self.targets = Some(Targets { size, dist_bits, owner, bounds, splats, resolve });
        }
    }

    /// The splats' outputs of the last frame drawn (distance bits and owner per pixel,
    /// the covered pixels' bounds), for comparison with their CPU twins.
    pub fn splat_buffers(&self) -> Option<[&wgpu::Buffer; 3]> {
        self.targets.as_ref().map(|t| [&t.dist_bits, &t.owner, &t.bounds])
    }

    /// Records the splats of the particles for a picture of `size`, before the scene's
    /// render pass ([`Self::draw`] then shades them inside it).
    pub fn splat(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        enc: &mut wgpu::CommandEncoder,
        globals: &wgpu::BindGroup,
        p: &ParticleBinding,
        size: [u32; 2],
    ) {
        queue.write_buffer(
            &self.uniform,
            0,
            &uniform_bytes(&ImpostorUniform { screen: Vec4([size[0], size[1], p.count, 0]) }),
        );
        self.fit_targets(device, size);
        let t = self.targets.as_ref().expect("made above");
        enc.clear_buffer(&t.dist_bits, 0, None);
        enc.clear_buffer(&t.bounds, 0, None);
        if p.count == 0 {
            return;
        }
        splat_pass(enc, "impostor splats", globals, p, &t.splats, &[&self.depth, &self.owner]);
    }

    /// Shades the pixels [`Self::splat`] found (it must have run for this frame).
    pub fn draw(&self, pass: &mut wgpu::RenderPass<'_>, p: &ParticleBinding) {
        let Some(t) = self.targets.as_ref().filter(|_| p.count > 0) else {
            return;
        };
        pass.set_pipeline(&self.pipe);
        pass.set_bind_group(1, &p.group, &[]);
        pass.set_bind_group(2, &t.resolve, &[]);
        pass.draw(0..4, 0..1);
    }
}
