//! The offscreen renderer: draws a frame of the scene into any texture view (the
//! window's surface, or a texture for `sphview snapshot`). Particles come from a
//! [`ParticleBinding`] read in place; surfels and the sensor from any producer's
//! buffers (docs/viewer.md).

pub mod container;
pub mod footprint;
pub mod impostors;
pub mod sensor;
pub mod splats;
pub mod water;

use super::camera::{Camera, box_turn};
use super::colour::{BACKGROUND, Ramp, WATER};
use crate::gpu::particles::{ParticleBinding, ParticleLayout};
use crate::gpu::shader::{Include, ShaderSource};
use crate::gpu::shareable::{Mat4x4, Vec4, uniform_bytes};
use crate::sim::params::Params;
use crate::surface::Preset;
use encase::ShaderType;
use glam::Vec3;

pub const DEPTH_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Depth32Float;

/// The viewer's globals uniform and colour ramps, which every viewer shader uses.
pub const VIEW_COMMON: Include =
    Include { name: "view/common.wgsl", text: include_str!("../../../shaders/view/common.wgsl"), needs: &[] };

/// A lit sphere impostor, which the particles and the spray's droplets share.
pub const VIEW_SPHERE: Include = Include {
    name: "view/sphere.wgsl",
    text: include_str!("../../../shaders/view/sphere.wgsl"),
    needs: &[&VIEW_COMMON],
};

/// A particle's footprint on the picture, which the compute splats share.
pub const VIEW_FOOTPRINT: Include = Include {
    name: "view/footprint.wgsl",
    text: include_str!("../../../shaders/view/footprint.wgsl"),
    needs: &[&VIEW_COMMON],
};

/// Every viewer shader, assembled as the compute shaders are (src/gpu/shader.rs), for
/// the validation tests.
pub const SHADERS: [ShaderSource; 8] = [
    impostors::SHADER,
    impostors::SPLATS,
    container::SHADER,
    splats::SHADER,
    splats::DROPLETS,
    sensor::SHADER,
    water::SPLATS,
    water::SCREEN,
];

/// `struct Globals` in shaders/view/common.wgsl.
#[derive(Clone, Copy, Debug, Default, PartialEq, ShaderType)]
pub struct Globals {
    pub view_proj: Mat4x4,
    pub view: Mat4x4,
    pub proj: Mat4x4,
    pub model: Mat4x4,
    pub light: Vec4<f32>,
    pub ramp: Vec4<f32>,
    pub fluid: Vec4<f32>,
    pub glass: Vec4<f32>,
    pub outline: Vec4<f32>,
    pub modes: Vec4<u32>,
}

/// The quantity particles are coloured by.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum ColourBy {
    None,
    #[default]
    Speed,
    Density,
    Pressure,
}

impl ColourBy {
    pub const ALL: [ColourBy; 4] = [ColourBy::None, ColourBy::Speed, ColourBy::Density, ColourBy::Pressure];

    pub fn name(self) -> &'static str {
        match self {
            ColourBy::None => "none",
            ColourBy::Speed => "speed (m/s)",
            ColourBy::Density => "density (kg/m³)",
            ColourBy::Pressure => "pressure (Pa)",
        }
    }

    /// A range that shows the scene's typical values.
    pub fn default_range(self, p: &Params) -> [f32; 2] {
        let rho = p.rest_density as f32;
        let c = p.speed_of_sound as f32;
        // An incompressible fluid has no sound speed: the speed of a fall through the
        // box's height, and the hydrostatic pressure at its floor.
        let g = (p.timeline.keyframes().0.iter().map(|k| k[1].abs()).fold(0.0, f64::max) as f32).max(1e-3);
        let height = 2.0 * p.container.half.to_f64()[1] as f32;
        match self {
            ColourBy::None => [0.0, 1.0],
            ColourBy::Speed if c == 0.0 => [0.0, (2.0 * g * height).sqrt().max(1e-6)],
            ColourBy::Speed => [0.0, (0.3 * c).max(1e-6)],
            ColourBy::Density => [0.8 * rho, 1.2 * rho],
            ColourBy::Pressure if c == 0.0 => [0.0, (rho * g * height).max(1e-6)],
            ColourBy::Pressure => [0.0, 0.1 * rho * c * c],
        }
    }
}

/// What a frame shows.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Show {
    #[default]
    Particles,
    Surfels,
    Both,
    /// The screen-space water look (src/view/render/water).
    Water,
}

impl Show {
    pub fn particles(self) -> bool {
        matches!(self, Show::Particles | Show::Both)
    }
    pub fn surfels(self) -> bool {
        matches!(self, Show::Surfels | Show::Both)
    }
}

/// How the scene is drawn (UI state, apart from the simulation's).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ViewOptions {
    pub colour_by: ColourBy,
    pub range: [f32; 2],
    pub ramp: Ramp,
    pub show: Show,
    pub container: bool,
    /// Particle radius, m.
    pub radius: f32,
    /// Soft-edged, blended surfels instead of opaque ones.
    pub diffuse: bool,
    pub water: water::WaterStyle,
    /// Which surface the surfels show (docs/surface.md, "Which surface").
    pub surface: Preset,
}

impl ViewOptions {
    /// Particles of radius half the spacing, coloured by speed.
    pub fn for_params(p: &Params) -> Self {
        let colour_by = ColourBy::Speed;
        Self {
            colour_by,
            range: colour_by.default_range(p),
            ramp: Ramp::Heat,
            show: Show::Particles,
            container: true,
            radius: 0.5 * p.spacing as f32,
            diffuse: false,
            water: water::WaterStyle::default(),
            surface: Preset::Fluid,
        }
    }
}

/// Everything a frame reads.
pub struct Frame<'a> {
    pub particles: &'a ParticleBinding,
    pub camera: &'a Camera,
    /// The box's angle about Z, degrees.
    pub angle_deg: f64,
    pub options: &'a ViewOptions,
    pub surfels: Option<&'a splats::SurfelSource<'a>>,
    /// The spray's droplets (drawn with the surfels when the particles are not).
    pub droplets: Option<&'a splats::SurfelSource<'a>>,
    pub sensor: Option<&'a sensor::SensorSource<'a>>,
}

struct Depth {
    size: [u32; 2],
    view: wgpu::TextureView,
}

pub struct Renderer {
    pub format: wgpu::TextureFormat,
    globals: wgpu::Buffer,
    globals_group: wgpu::BindGroup,
    impostors: impostors::Impostors,
    container: container::ContainerPass,
    splats: splats::SplatPass,
    sensor: sensor::SensorPass,
    water: water::WaterPass,
    depth: Option<Depth>,
    centre: Vec3,
    flat: bool,
}

impl Renderer {
    /// Pipelines for targets of `format`, for a scene with `params`' container.
    pub fn new(device: &wgpu::Device, format: wgpu::TextureFormat, params: &Params) -> Self {
        let globals = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("view globals"),
            size: Globals::min_size().get(),
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let globals_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("view globals"),
            entries: &[wgpu::BindGroupLayoutEntry {
                binding: 0,
                visibility: wgpu::ShaderStages::VERTEX | wgpu::ShaderStages::FRAGMENT | wgpu::ShaderStages::COMPUTE,
                ty: wgpu::BindingType::Buffer {
                    ty: wgpu::BufferBindingType::Uniform,
                    has_dynamic_offset: false,
                    min_binding_size: None,
                },
                count: None,
            }],
        });
        let globals_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("view globals"),
            layout: &globals_layout,
            entries: &[wgpu::BindGroupEntry { binding: 0, resource: globals.as_entire_binding() }],
        });
        let particles = ParticleLayout::new(device);
        let ctx = PipelineContext { device, format, globals: &globals_layout };
        let c = params.container.centre.to_f64();
        Self {
            format,
            impostors: impostors::Impostors::new(&ctx, &particles),
            container: container::ContainerPass::new(&ctx, &params.container),
            splats: splats::SplatPass::new(&ctx),
            sensor: sensor::SensorPass::new(&ctx),
            water: water::WaterPass::new(&ctx, &particles, params),
            globals,
            globals_group,
            depth: None,
            centre: Vec3::new(c[0] as f32, c[1] as f32, c[2] as f32),
            flat: params.dim == 2,
        }
    }

    fn depth_view(&mut self, device: &wgpu::Device, size: [u32; 2]) -> &wgpu::TextureView {
        if self.depth.as_ref().is_none_or(|d| d.size != size) {
            let view =
                picture_texture(device, "view depth", size, DEPTH_FORMAT, wgpu::TextureUsages::RENDER_ATTACHMENT);
            self.depth = Some(Depth { size, view });
        }
        &self.depth.as_ref().expect("set above").view
    }

    /// The globals a frame `f` is drawn with at `size` pixels.
    pub fn globals(&self, f: &Frame, size: [u32; 2]) -> Globals {
        let (view, proj) = f.camera.matrices(size[0] as f32 / size[1].max(1) as f32);
        let model = box_turn(self.centre, f.angle_deg);
        let o = f.options;
        let light = Vec3::new(0.4, 0.7, 0.6).normalize();
        Globals {
            view_proj: (proj * view).into(),
            view: view.into(),
            proj: proj.into(),
            model: model.into(),
            light: Vec4([light.x, light.y, light.z, 0.3]),
            ramp: Vec4([o.range[0], o.range[1], o.colour_by as u32 as f32, o.radius]),
            fluid: Vec4([WATER[0], WATER[1], WATER[2], if self.flat { 1.0 } else { 0.0 }]),
            glass: Vec4([0.5, 0.68, 0.85, 0.035]),
            outline: Vec4([0.75, 0.85, 0.95, 1.0]),
            modes: Vec4([o.ramp.id(), u32::from(o.diffuse), 0, 0]),
        }
    }

    /// The water view's splat buffers after a water frame ([`water::WaterPass::splat_buffers`]).
    pub fn water_splats(&self) -> Option<[&wgpu::Buffer; 2]> {
        self.water.splat_buffers()
    }

    /// The particles view's splat buffers after a frame that drew them
    /// ([`impostors::Impostors::splat_buffers`]).
    pub fn impostor_splats(&self) -> Option<[&wgpu::Buffer; 3]> {
        self.impostors.splat_buffers()
    }

    /// Records the frame into `enc`, drawing over `target` (of `size` pixels, in this
    /// renderer's format) after clearing it.
    pub fn draw(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        enc: &mut wgpu::CommandEncoder,
        target: &wgpu::TextureView,
        size: [u32; 2],
        f: &Frame,
    ) {
        let size = [size[0].max(1), size[1].max(1)];
        queue.write_buffer(&self.globals, 0, &uniform_bytes(&self.globals(f, size)));
        let depth = self.depth_view(device, size).clone();
        // The water draws the scene behind it into its own texture first.
        let water = f.options.show == Show::Water;
        let scene = if water { self.water.scene_view(device, size).clone() } else { target.clone() };
        if f.options.show.particles() {
            self.impostors.splat(device, queue, enc, &self.globals_group, f.particles, size);
        }
        let bg = BACKGROUND;
        let mut pass = enc.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("scene"),
            color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                view: &scene,
                depth_slice: None,
                resolve_target: None,
                ops: wgpu::Operations {
                    load: wgpu::LoadOp::Clear(wgpu::Color {
                        r: bg[0].into(),
                        g: bg[1].into(),
                        b: bg[2].into(),
                        a: 1.0,
                    }),
                    store: wgpu::StoreOp::Store,
                },
            })],
            depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                view: &depth,
                depth_ops: Some(wgpu::Operations { load: wgpu::LoadOp::Clear(1.0), store: wgpu::StoreOp::Store }),
                stencil_ops: None,
            }),
            timestamp_writes: None,
            occlusion_query_set: None,
            multiview_mask: None,
        });
        pass.set_bind_group(0, &self.globals_group, &[]);
        if f.options.show.particles() {
            self.impostors.draw(&mut pass, f.particles);
        }
        if let (true, Some(s)) = (f.options.show.surfels(), f.surfels) {
            self.splats.draw(device, &mut pass, s, f.options.diffuse);
        }
        if let (Show::Surfels, Some(d)) = (f.options.show, f.droplets) {
            self.splats.draw_droplets(device, &mut pass, d);
        }
        if let Some(s) = f.sensor {
            self.sensor.draw(device, queue, &mut pass, s);
        }
        if f.options.container {
            self.container.draw(&mut pass);
        }
        drop(pass);
        if water {
            let (view, _) = f.camera.matrices(size[0] as f32 / size[1] as f32);
            let shade =
                water::Shade { target, depth: &depth, size, view, radius: f.options.radius, style: &f.options.water };
            let outline = f.options.container.then_some(&self.container);
            self.water.draw(queue, enc, &self.globals_group, f.particles, &shade, |pass| {
                if let Some(c) = outline {
                    c.draw_outline(pass);
                }
            });
        }
    }
}

/// Records one compute pass of `pipes` in turn, a thread per particle, with the globals,
/// the particles and `group` (the splats' own buffers) at groups 0, 1 and 2.
pub fn splat_pass(
    enc: &mut wgpu::CommandEncoder,
    label: &str,
    globals: &wgpu::BindGroup,
    particles: &ParticleBinding,
    group: &wgpu::BindGroup,
    pipes: &[&wgpu::ComputePipeline],
) {
    let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor { label: Some(label), timestamp_writes: None });
    pass.set_bind_group(0, globals, &[]);
    pass.set_bind_group(1, &particles.group, &[]);
    pass.set_bind_group(2, group, &[]);
    let (x, y) = crate::gpu::pipeline::groups(particles.count);
    for pipe in pipes {
        pass.set_pipeline(pipe);
        pass.dispatch_workgroups(x, y, 1);
    }
}

/// A 2D texture of `size` pixels for a picture (a target, a depth buffer), as its view.
pub fn picture_texture(
    device: &wgpu::Device,
    label: &str,
    size: [u32; 2],
    format: wgpu::TextureFormat,
    usage: wgpu::TextureUsages,
) -> wgpu::TextureView {
    device
        .create_texture(&wgpu::TextureDescriptor {
            label: Some(label),
            size: wgpu::Extent3d { width: size[0], height: size[1], depth_or_array_layers: 1 },
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format,
            usage,
            view_formats: &[],
        })
        .create_view(&wgpu::TextureViewDescriptor::default())
}

/// One render pipeline's parts.
pub struct PipelineDesc<'a> {
    pub label: &'a str,
    pub module: &'a wgpu::ShaderModule,
    pub layout: &'a wgpu::PipelineLayout,
    pub vs: &'a str,
    pub fs: &'a str,
    pub buffers: &'a [Option<wgpu::VertexBufferLayout<'a>>],
    pub topology: wgpu::PrimitiveTopology,
    /// Blended over what is drawn (no depth write), or opaque.
    pub blend: bool,
}

/// What every pipeline of the renderer is built against.
pub struct PipelineContext<'a> {
    pub device: &'a wgpu::Device,
    pub format: wgpu::TextureFormat,
    pub globals: &'a wgpu::BindGroupLayout,
}

impl PipelineContext<'_> {
    /// The shader module of `src`.
    pub fn module(&self, src: &ShaderSource) -> wgpu::ShaderModule {
        self.device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some(src.name),
            source: wgpu::ShaderSource::Wgsl(src.text().into()),
        })
    }

    /// The pipeline layout: the globals at group 0, then `groups`.
    pub fn layout(&self, label: &str, groups: &[&wgpu::BindGroupLayout]) -> wgpu::PipelineLayout {
        let mut all: Vec<Option<&wgpu::BindGroupLayout>> = vec![Some(self.globals)];
        all.extend(groups.iter().map(|g| Some(*g)));
        self.device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some(label),
            bind_group_layouts: &all,
            immediate_size: 0,
        })
    }

    /// A compute pipeline of `module`'s `entry` (the compute splats).
    pub fn compute(
        &self,
        label: &str,
        module: &wgpu::ShaderModule,
        layout: &wgpu::PipelineLayout,
        entry: &str,
    ) -> wgpu::ComputePipeline {
        self.device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
            label: Some(label),
            layout: Some(layout),
            module,
            entry_point: Some(entry),
            compilation_options: Default::default(),
            cache: None,
        })
    }

    /// A render pipeline, depth tested (and written when opaque), no culling.
    pub fn pipeline(&self, p: PipelineDesc) -> wgpu::RenderPipeline {
        let target = self.target(p.blend);
        self.device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
            label: Some(p.label),
            layout: Some(p.layout),
            vertex: wgpu::VertexState {
                module: p.module,
                entry_point: Some(p.vs),
                compilation_options: Default::default(),
                buffers: p.buffers,
            },
            primitive: wgpu::PrimitiveState { topology: p.topology, ..Default::default() },
            depth_stencil: Some(Self::depth(!p.blend)),
            multisample: wgpu::MultisampleState::default(),
            fragment: Some(wgpu::FragmentState {
                module: p.module,
                entry_point: Some(p.fs),
                compilation_options: Default::default(),
                targets: &target,
            }),
            multiview_mask: None,
            cache: None,
        })
    }

    /// The colour target: replaced, or blended "over" when `blend`.
    pub fn target(&self, blend: bool) -> [Option<wgpu::ColorTargetState>; 1] {
        [Some(wgpu::ColorTargetState {
            format: self.format,
            blend: blend.then_some(wgpu::BlendState::ALPHA_BLENDING),
            write_mask: wgpu::ColorWrites::ALL,
        })]
    }

    /// Depth tested; written when `write`.
    pub fn depth(write: bool) -> wgpu::DepthStencilState {
        wgpu::DepthStencilState {
            format: DEPTH_FORMAT,
            depth_write_enabled: Some(write),
            depth_compare: Some(wgpu::CompareFunction::LessEqual),
            stencil: wgpu::StencilState::default(),
            bias: wgpu::DepthBiasState::default(),
        }
    }
}
