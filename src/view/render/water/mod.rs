//! The water look (docs/viewer.md, "Water"): screen-space fluid after van der Laan et
//! al. 2009. The particles as spheres keep their nearest view distance per pixel and add
//! Gaussian thickness (compute splats, atomics into buffers); the distance is resolved
//! into an R32Float texture; the narrow-range filter of Truong & Yuksel 2018 smooths
//! it, one axis per pass; the shading pass draws the
//! scene behind (drawn first into its own texture) refracted through the water and
//! absorbed by the thickness, with the sky reflected by Fresnel's rule. It writes the
//! water's depth so the container's outline in front of it stays in front.

mod targets;

use super::{PipelineContext, VIEW_COMMON, VIEW_FOOTPRINT, splat_pass};
use crate::gpu::particles::{ParticleBinding, ParticleLayout};
use crate::gpu::shader::{Include, ShaderSource};
use crate::gpu::shareable::{Mat4x4, Vec4, uniform_bytes};
use crate::sim::params::Params;
use encase::ShaderType;
use glam::Mat4;
use targets::Targets;
pub use targets::thickness_size;

/// `struct Water`, which the splats and the screen passes share.
pub const UNIFORM: Include = Include {
    name: "view/water_uniform.wgsl",
    text: include_str!("../../../../shaders/view/water_uniform.wgsl"),
    needs: &[],
};

pub const SPLATS: ShaderSource = ShaderSource {
    name: "view/water_splats.wgsl",
    includes: &[&VIEW_COMMON, &UNIFORM, &VIEW_FOOTPRINT],
    body: include_str!("../../../../shaders/view/water_splats.wgsl"),
};

pub const SCREEN: ShaderSource = ShaderSource {
    name: "view/water.wgsl",
    includes: &[&VIEW_COMMON, &UNIFORM],
    body: include_str!("../../../../shaders/view/water.wgsl"),
};

/// `struct Water` in shaders/view/water.wgsl.
#[derive(Clone, Copy, Debug, Default, PartialEq, ShaderType)]
pub struct WaterUniform {
    pub inv_view: Mat4x4,
    pub screen: Vec4<f32>,
    pub blur: Vec4<f32>,
    pub absorb: Vec4<f32>,
    pub deep: Vec4<f32>,
    pub splat: Vec4<u32>,
}

/// The look's parameters (docs/viewer.md, "Water").
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WaterStyle {
    /// The filter's Gaussian σ, in particle radii.
    pub sigma: f32,
    /// The filter runs as this many rounds of an x and a y pass, each of σ / √rounds: a
    /// later round smooths the streaks that one axis leaves where the other's window is
    /// cut short at a silhouette.
    pub rounds: u32,
    /// The most filter taps each side of a pixel (its cost per pixel and pass).
    pub max_taps: u32,
    /// The narrow range about a pixel's distance, and how far behind it samples beyond
    /// the range are clamped, both in particle radii.
    pub range: f32,
    pub clamp: f32,
    /// Absorption per particle spacing of water (rgb): red goes first.
    pub absorb: [f32; 3],
    /// The refraction's offset of the scene behind, a fraction of the picture.
    pub refraction: f32,
}

impl Default for WaterStyle {
    fn default() -> Self {
        Self {
            sigma: 3.5,
            rounds: 2,
            max_taps: 32,
            range: 10.0,
            clamp: 1.0,
            absorb: [0.3, 0.1, 0.05],
            refraction: 0.02,
        }
    }
}

/// The colour of light scattered back by deep water (linear RGB).
const DEEP: [f32; 3] = [0.015, 0.15, 0.38];

/// A 2D scene's particles are columns this many spacings deep, for the thickness.
const FLAT_DEPTH: f32 = 10.0;

pub const DIST_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::R32Float;

/// The distance target's clear value, "no fluid" (`NONE` in water.wgsl is half of it).
const EMPTY: f64 = 2e19;

pub struct WaterPass {
    uniform: wgpu::Buffer,
    layout: wgpu::BindGroupLayout,
    splat_layout: wgpu::BindGroupLayout,
    sampler: wgpu::Sampler,
    scene_format: wgpu::TextureFormat,
    depth: wgpu::ComputePipeline,
    thickness: wgpu::ComputePipeline,
    resolve: wgpu::RenderPipeline,
    filter: [wgpu::RenderPipeline; 2],
    shade: wgpu::RenderPipeline,
    targets: Option<Targets>,
    /// Water per particle: spacing³ in 3D, spacing² × [`FLAT_DEPTH`] spacings in 2D, m³.
    volume: f32,
    spacing: f32,
}

/// What the shading pass needs besides the water's own textures.
pub struct Shade<'a> {
    pub target: &'a wgpu::TextureView,
    pub depth: &'a wgpu::TextureView,
    /// Of the target, pixels.
    pub size: [u32; 2],
    pub view: Mat4,
    pub radius: f32,
    pub style: &'a WaterStyle,
}

fn entry(binding: u32, visibility: wgpu::ShaderStages, ty: wgpu::BindingType) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry { binding, visibility, ty, count: None }
}

fn buffer(ty: wgpu::BufferBindingType) -> wgpu::BindingType {
    wgpu::BindingType::Buffer { ty, has_dynamic_offset: false, min_binding_size: None }
}

impl WaterPass {
    pub fn new(ctx: &PipelineContext, particles: &ParticleLayout, params: &Params) -> Self {
        let d = ctx.device;
        let uniform = d.create_buffer(&wgpu::BufferDescriptor {
            label: Some("water"),
            size: WaterUniform::min_size().get(),
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let fragment = wgpu::ShaderStages::FRAGMENT;
        let compute = wgpu::ShaderStages::COMPUTE;
        let read = buffer(wgpu::BufferBindingType::Storage { read_only: true });
        let texture = |filterable| wgpu::BindingType::Texture {
            sample_type: wgpu::TextureSampleType::Float { filterable },
            view_dimension: wgpu::TextureViewDimension::D2,
            multisampled: false,
        };
        let layout = d.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("water screen"),
            entries: &[
                entry(0, fragment, buffer(wgpu::BufferBindingType::Uniform)),
                entry(1, fragment, texture(false)),
                entry(2, fragment, texture(true)),
                entry(3, fragment, wgpu::BindingType::Sampler(wgpu::SamplerBindingType::Filtering)),
                entry(4, fragment, read),
                entry(5, fragment, read),
            ],
        });
        let write = buffer(wgpu::BufferBindingType::Storage { read_only: false });
        let splat_layout = d.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("water splats"),
            entries: &[
                entry(0, compute, buffer(wgpu::BufferBindingType::Uniform)),
                entry(1, compute, write),
                entry(2, compute, write),
            ],
        });
        let sampler = d.create_sampler(&wgpu::SamplerDescriptor {
            label: Some("water scene"),
            mag_filter: wgpu::FilterMode::Linear,
            min_filter: wgpu::FilterMode::Linear,
            ..Default::default()
        });
        let splats = ctx.module(&SPLATS);
        let screen = ctx.module(&SCREEN);
        let splat_pipeline_layout = ctx.layout("water splats", &[&particles.layout, &splat_layout]);
        let screen_layout = ctx.layout("water screen", &[&layout]);
        let splat = |label, entry| ctx.compute(label, &splats, &splat_pipeline_layout, entry);
        let depth = splat("water depth splats", "depth_splats");
        let thickness = splat("water thickness splats", "thickness_splats");
        let make = |p: Pipe| pipeline(ctx, &screen, &screen_layout, p);
        let resolve = make(Pipe { label: "water resolve", fs: "resolve_fs", format: DIST_FORMAT, depth: None });
        let filter = ["filter_x_fs", "filter_y_fs"]
            .map(|fs| make(Pipe { label: "water filter", fs, format: DIST_FORMAT, depth: None }));
        let shade = make(Pipe {
            label: "water shade",
            fs: "shade_fs",
            format: ctx.format,
            depth: Some(wgpu::CompareFunction::Always),
        });
        let s = params.spacing as f32;
        let volume = if params.dim == 2 { s * s * s * FLAT_DEPTH } else { s * s * s };
        Self {
            uniform,
            layout,
            splat_layout,
            sampler,
            scene_format: ctx.format,
            depth,
            thickness,
            resolve,
            filter,
            shade,
            targets: None,
            volume,
            spacing: s,
        }
    }

    /// The splats' outputs of the last frame drawn (distance bits per pixel, thickness
    /// sums per pixel of the half-resolution grid), for comparison with their CPU twins.
    pub fn splat_buffers(&self) -> Option<[&wgpu::Buffer; 2]> {
        self.targets.as_ref().map(|t| [&t.dist_bits, &t.thick_sum])
    }

    /// The texture the scene behind the water is drawn into, at `size`.
    pub fn scene_view(&mut self, device: &wgpu::Device, size: [u32; 2]) -> &wgpu::TextureView {
        if self.targets.as_ref().is_none_or(|t| t.size != size) {
            let t = Targets::new(
                device,
                size,
                self.scene_format,
                [&self.layout, &self.splat_layout],
                &self.uniform,
                &self.sampler,
            );
            self.targets = Some(t);
        }
        &self.targets.as_ref().expect("set above").scene
    }

    fn uniform(&self, s: &Shade, count: u32) -> WaterUniform {
        let st = s.style;
        // Splat weights integrate to 2π r² each (a Gaussian of σ = r, water_splats.wgsl).
        let per_weight = self.volume / (std::f32::consts::TAU * s.radius * s.radius);
        let absorb = st.absorb.map(|a| a / self.spacing);
        let thick = thickness_size(s.size);
        WaterUniform {
            inv_view: s.view.inverse().into(),
            screen: Vec4([s.size[0] as f32, s.size[1] as f32, per_weight, st.refraction]),
            blur: Vec4([st.sigma / (st.rounds.max(1) as f32).sqrt(), st.max_taps as f32, st.range, st.clamp]),
            absorb: Vec4([absorb[0], absorb[1], absorb[2], 0.0]),
            deep: Vec4([DEEP[0], DEEP[1], DEEP[2], 0.0]),
            splat: Vec4([count, thick[0], thick[1], 0]),
        }
    }

    /// Records the water over `s.target` after the scene was drawn into [`Self::scene_view`]
    /// at `s.size`; `over` then draws into the same pass, depth tested against the water.
    pub fn draw(
        &self,
        queue: &wgpu::Queue,
        enc: &mut wgpu::CommandEncoder,
        globals: &wgpu::BindGroup,
        particles: &ParticleBinding,
        s: &Shade,
        over: impl FnOnce(&mut wgpu::RenderPass<'_>),
    ) {
        let t = self.targets.as_ref().expect("scene_view called first");
        queue.write_buffer(&self.uniform, 0, &uniform_bytes(&self.uniform(s, particles.count)));
        enc.clear_buffer(&t.dist_bits, 0, None);
        enc.clear_buffer(&t.thick_sum, 0, None);
        if particles.count > 0 {
            splat_pass(enc, "water splats", globals, particles, &t.splats, &[&self.depth, &self.thickness]);
        }
        let clear = wgpu::Color { r: EMPTY, g: 0.0, b: 0.0, a: 0.0 };
        // Resolved into 0; the filter's distance 0 → 1 along x, 1 → 0 along y; the
        // shading reads 0.
        let passes = ["water filter x", "water filter y"].into_iter().enumerate().cycle();
        let filter = passes
            .take(2 * s.style.rounds.max(1) as usize)
            .map(|(axis, label)| (label, axis, 1 - axis, &self.filter[axis]));
        for (label, read, write, pipe) in [("water resolve", 1, 0, &self.resolve)].into_iter().chain(filter) {
            let mut pass = targets::pass(enc, label, &t.dist[write], clear, None);
            pass.set_bind_group(0, globals, &[]);
            pass.set_pipeline(pipe);
            pass.set_bind_group(1, &t.groups[read], &[]);
            pass.draw(0..3, 0..1);
        }
        let mut pass = targets::pass(enc, "water shade", s.target, wgpu::Color::BLACK, Some(s.depth));
        pass.set_bind_group(0, globals, &[]);
        pass.set_pipeline(&self.shade);
        pass.set_bind_group(1, &t.groups[0], &[]);
        pass.draw(0..3, 0..1);
        over(&mut pass);
    }
}

/// One full-screen pipeline of the water passes.
struct Pipe<'a> {
    label: &'a str,
    fs: &'a str,
    format: wgpu::TextureFormat,
    /// Depth tested (and written) with this rule, or no depth attachment.
    depth: Option<wgpu::CompareFunction>,
}

fn pipeline(
    ctx: &PipelineContext,
    module: &wgpu::ShaderModule,
    layout: &wgpu::PipelineLayout,
    p: Pipe,
) -> wgpu::RenderPipeline {
    let depth_stencil =
        p.depth.map(|compare| wgpu::DepthStencilState { depth_compare: Some(compare), ..PipelineContext::depth(true) });
    ctx.device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
        label: Some(p.label),
        layout: Some(layout),
        vertex: wgpu::VertexState {
            module,
            entry_point: Some("screen_vs"),
            compilation_options: Default::default(),
            buffers: &[],
        },
        primitive: wgpu::PrimitiveState::default(),
        depth_stencil,
        multisample: wgpu::MultisampleState::default(),
        fragment: Some(wgpu::FragmentState {
            module,
            entry_point: Some(p.fs),
            compilation_options: Default::default(),
            targets: &[Some(wgpu::ColorTargetState {
                format: p.format,
                blend: None,
                write_mask: wgpu::ColorWrites::ALL,
            })],
        }),
        multiview_mask: None,
        cache: None,
    })
}
