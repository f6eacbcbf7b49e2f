//! The sensor slice (shaders/view/sensor.wgsl) from any producer's sample buffer:
//! (k + 1)² corners, row-major with u fastest, each (scalar, vx, vy, vz); a ramp-coloured
//! quad grid, or arrows of the in-slice velocity (docs/viewer.md).

use super::{PipelineContext, PipelineDesc, VIEW_COMMON};
use crate::gpu::shader::ShaderSource;
use crate::gpu::shareable::{Vec4, uniform_bytes};
use crate::view::colour::Ramp;
use encase::ShaderType;

/// The axis the slice is perpendicular to: X → (u, v) = (Y, Z), Y → (Z, X), Z → (X, Y)
/// (the producer's, src/surface/sensor.rs).
pub use crate::surface::sensor::Axis;

/// How a slice of samples is drawn.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SensorStyle {
    pub axis: Axis,
    /// World coordinate along the axis.
    pub offset: f32,
    pub range: [f32; 2],
    pub ramp: Ramp,
    /// Arrows of the velocity instead of the colour field.
    pub arrows: bool,
    /// Arrow length per m/s, m.
    pub arrow_scale: f32,
}

/// The producer's samples, their k, the container's extent and the style.
pub struct SensorSource<'a> {
    pub samples: &'a wgpu::Buffer,
    pub k: u32,
    pub lo: [f32; 3],
    pub hi: [f32; 3],
    pub style: SensorStyle,
}

pub const SHADER: ShaderSource = ShaderSource {
    name: "view/sensor.wgsl",
    includes: &[&VIEW_COMMON],
    body: include_str!("../../../shaders/view/sensor.wgsl"),
};

/// `struct Sensor` in sensor.wgsl.
#[derive(Clone, Copy, Debug, Default, PartialEq, ShaderType)]
pub struct SensorUniform {
    pub lo: Vec4<f32>,
    pub hi: Vec4<f32>,
    pub mode: Vec4<u32>,
    pub values: Vec4<f32>,
}

/// Arrows on every this-many-th corner per k = 100 (fewer, longer arrows read better).
const ARROW_CORNERS: u32 = 20;

/// Corners from one arrow to the next along u and v.
fn arrow_stride(k: u32) -> u32 {
    (k / ARROW_CORNERS).max(1)
}

impl SensorSource<'_> {
    /// The distance between neighbouring arrows, m (the nearer of u's and v's): the
    /// length the longest arrow is fitted to (src/view/sensor.rs).
    pub fn arrow_gap(&self) -> f32 {
        let n = self.style.axis.index();
        let stride = arrow_stride(self.k) as f32;
        (0..3)
            .filter(|&c| c != n)
            .map(|c| (self.hi[c] - self.lo[c]) * stride / self.k.max(1) as f32)
            .fold(f32::INFINITY, f32::min)
    }
}

pub struct SensorPass {
    layout: wgpu::BindGroupLayout,
    uniform: wgpu::Buffer,
    quad: wgpu::RenderPipeline,
    arrows: wgpu::RenderPipeline,
}

impl SensorPass {
    pub fn new(ctx: &PipelineContext) -> Self {
        let entry = |binding, ty| wgpu::BindGroupLayoutEntry {
            binding,
            visibility: wgpu::ShaderStages::VERTEX,
            ty: wgpu::BindingType::Buffer { ty, has_dynamic_offset: false, min_binding_size: None },
            count: None,
        };
        let layout = ctx.device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("sensor"),
            entries: &[
                entry(0, wgpu::BufferBindingType::Storage { read_only: true }),
                entry(1, wgpu::BufferBindingType::Uniform),
            ],
        });
        let module = ctx.module(&SHADER);
        let pl = ctx.layout("sensor", &[&layout]);
        let make = |label, vs, fs, topology| {
            ctx.pipeline(PipelineDesc {
                label,
                module: &module,
                layout: &pl,
                vs,
                fs,
                buffers: &[],
                topology,
                blend: true,
            })
        };
        Self {
            quad: make("sensor quad", "quad_vs", "quad_fs", wgpu::PrimitiveTopology::TriangleList),
            arrows: make("sensor arrows", "arrow_vs", "arrow_fs", wgpu::PrimitiveTopology::LineList),
            uniform: ctx.device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("sensor style"),
                size: SensorUniform::min_size().get(),
                usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
                mapped_at_creation: false,
            }),
            layout,
        }
    }

    pub fn draw(&self, device: &wgpu::Device, queue: &wgpu::Queue, pass: &mut wgpu::RenderPass<'_>, s: &SensorSource) {
        if s.k == 0 {
            return;
        }
        let st = &s.style;
        let stride = arrow_stride(s.k);
        let u = SensorUniform {
            lo: Vec4([s.lo[0], s.lo[1], s.lo[2], 0.0]),
            hi: Vec4([s.hi[0], s.hi[1], s.hi[2], 0.0]),
            mode: Vec4([st.axis.index() as u32, s.k, st.ramp.id(), stride]),
            values: Vec4([st.offset, st.range[0], st.range[1], st.arrow_scale]),
        };
        queue.write_buffer(&self.uniform, 0, &uniform_bytes(&u));
        let group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("sensor"),
            layout: &self.layout,
            entries: &[
                wgpu::BindGroupEntry { binding: 0, resource: s.samples.as_entire_binding() },
                wgpu::BindGroupEntry { binding: 1, resource: self.uniform.as_entire_binding() },
            ],
        });
        pass.set_bind_group(1, &group, &[]);
        if st.arrows {
            let per_row = s.k / stride + 1;
            pass.set_pipeline(&self.arrows);
            pass.draw(0..6 * per_row * per_row, 0..1);
        } else {
            pass.set_pipeline(&self.quad);
            pass.draw(0..6 * s.k * s.k, 0..1);
        }
    }
}
