//! The rounded container (shaders/view/container.wgsl): a glass shell meshed from the
//! box's own geometry (the inner box grown by the corner radius) and its outline: the
//! twelve edges' middle lines joined by arcs over the corner spheres; in 2D the rounded
//! rectangle and its fill.

use super::{PipelineContext, PipelineDesc, VIEW_COMMON};
use crate::gpu::shader::ShaderSource;
use crate::sim::container::RoundedBox;
use glam::Vec3;
use wgpu::util::DeviceExt;

pub const SHADER: ShaderSource = ShaderSource {
    name: "view/container.wgsl",
    includes: &[&VIEW_COMMON],
    body: include_str!("../../../shaders/view/container.wgsl"),
};

/// Subdivisions of a quarter circle.
const ARC: usize = 8;

/// Triangles (position, normal) and line segments of a container.
#[derive(Clone, Debug, Default)]
pub struct ContainerMesh {
    pub triangles: Vec<[f32; 6]>,
    pub lines: Vec<[f32; 3]>,
}

impl ContainerMesh {
    pub fn of(b: &RoundedBox<f64>) -> Self {
        let v = |a: [f64; 3]| Vec3::new(a[0] as f32, a[1] as f32, a[2] as f32);
        let (c, half, inner, r) = (v(b.centre.to_f64()), v(b.half.to_f64()), v(b.inner().to_f64()), b.radius as f32);
        if b.dim == 2 { rect(c, inner, r) } else { shell(c, half, inner, r) }
    }
}

fn rect(c: Vec3, inner: Vec3, r: f32) -> ContainerMesh {
    let mut ring = Vec::new();
    for (k, (sx, sy)) in [(1.0, 1.0), (-1.0, 1.0), (-1.0, -1.0), (1.0, -1.0)].into_iter().enumerate() {
        let corner = c + Vec3::new(sx * inner.x, sy * inner.y, 0.0);
        for i in 0..=ARC {
            let a = (k as f32 + i as f32 / ARC as f32) * std::f32::consts::FRAC_PI_2;
            ring.push(corner + r * Vec3::new(a.cos(), a.sin(), 0.0));
        }
    }
    let mut m = ContainerMesh::default();
    for i in 0..ring.len() {
        let (a, b) = (ring[i], ring[(i + 1) % ring.len()]);
        m.lines.extend([a.to_array(), b.to_array()]);
        for p in [c, a, b] {
            m.triangles.push([p.x, p.y, p.z, 0.0, 0.0, 1.0]);
        }
    }
    m
}

fn shell(c: Vec3, half: Vec3, inner: Vec3, r: f32) -> ContainerMesh {
    let mut m = ContainerMesh::default();
    // Coordinates along one axis: the rounded zone at each end subdivided, the flat middle one quad.
    let ticks = |h: f32, i: f32| -> Vec<f32> {
        let end: Vec<f32> = (0..=ARC).map(|k| i + (h - i) * k as f32 / ARC as f32).collect();
        end.iter().rev().map(|x| -x).chain(end.iter().copied()).collect()
    };
    let surface = |q: Vec3| -> [f32; 6] {
        let cl = q.clamp(-inner, inner);
        let n = (q - cl).normalize_or(Vec3::Z);
        let p = c + cl + r * n;
        [p.x, p.y, p.z, n.x, n.y, n.z]
    };
    for axis in 0..3 {
        let (u, w) = ((axis + 1) % 3, (axis + 2) % 3);
        for s in [-1.0f32, 1.0] {
            let (tu, tw) = (ticks(half[u], inner[u]), ticks(half[w], inner[w]));
            let at = |i: usize, j: usize| {
                let mut q = Vec3::ZERO;
                q[axis] = s * half[axis];
                q[u] = tu[i];
                q[w] = tw[j];
                surface(q)
            };
            for i in 0..tu.len() - 1 {
                for j in 0..tw.len() - 1 {
                    let (a, b, cc, d) = (at(i, j), at(i + 1, j), at(i + 1, j + 1), at(i, j + 1));
                    m.triangles.extend([a, b, cc, a, cc, d]);
                }
            }
        }
    }
    let d = std::f32::consts::FRAC_1_SQRT_2;
    for axis in 0..3 {
        let (u, w) = ((axis + 1) % 3, (axis + 2) % 3);
        for (su, sw) in [(1.0f32, 1.0f32), (-1.0, 1.0), (-1.0, -1.0), (1.0, -1.0)] {
            let mut a = Vec3::ZERO;
            a[u] = su * (inner[u] + r * d);
            a[w] = sw * (inner[w] + r * d);
            let mut b = a;
            a[axis] = -inner[axis];
            b[axis] = inner[axis];
            m.lines.extend([(c + a).to_array(), (c + b).to_array()]);
        }
    }
    // Arcs over each corner sphere between the ends of the three edges meeting there.
    for corner in 0..8 {
        let sgn = Vec3::new(
            if corner & 1 == 0 { -1.0 } else { 1.0 },
            if corner & 2 == 0 { -1.0 } else { 1.0 },
            if corner & 4 == 0 { -1.0 } else { 1.0 },
        );
        let centre = c + sgn * inner;
        let ends: Vec<Vec3> = (0..3)
            .map(|axis| {
                let mut e = sgn * d;
                e[axis] = 0.0;
                e
            })
            .collect();
        for k in 0..3 {
            let (p, q) = (ends[k], ends[(k + 1) % 3]);
            for i in 0..ARC {
                let at = |t: f32| centre + r * p.lerp(q, t).normalize();
                let (t0, t1) = (i as f32 / ARC as f32, (i + 1) as f32 / ARC as f32);
                m.lines.extend([at(t0).to_array(), at(t1).to_array()]);
            }
        }
    }
    m
}

pub struct ContainerPass {
    glass: wgpu::RenderPipeline,
    outline: wgpu::RenderPipeline,
    triangles: (wgpu::Buffer, u32),
    lines: (wgpu::Buffer, u32),
}

impl ContainerPass {
    pub fn new(ctx: &PipelineContext, b: &RoundedBox<f64>) -> Self {
        let module = ctx.module(&SHADER);
        let layout = ctx.layout("container", &[]);
        let glass_attrs = wgpu::vertex_attr_array![0 => Float32x3, 1 => Float32x3];
        let line_attrs = wgpu::vertex_attr_array![0 => Float32x3];
        let glass = ctx.pipeline(PipelineDesc {
            label: "container glass",
            module: &module,
            layout: &layout,
            vs: "glass_vs",
            fs: "glass_fs",
            buffers: &[Some(wgpu::VertexBufferLayout {
                array_stride: 24,
                step_mode: wgpu::VertexStepMode::Vertex,
                attributes: &glass_attrs,
            })],
            topology: wgpu::PrimitiveTopology::TriangleList,
            blend: true,
        });
        let outline = ctx.pipeline(PipelineDesc {
            label: "container outline",
            module: &module,
            layout: &layout,
            vs: "line_vs",
            fs: "line_fs",
            buffers: &[Some(wgpu::VertexBufferLayout {
                array_stride: 12,
                step_mode: wgpu::VertexStepMode::Vertex,
                attributes: &line_attrs,
            })],
            topology: wgpu::PrimitiveTopology::LineList,
            blend: true,
        });
        let mesh = ContainerMesh::of(b);
        let buffer = |label: &str, bytes: &[u8]| {
            ctx.device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some(label),
                contents: bytes,
                usage: wgpu::BufferUsages::VERTEX,
            })
        };
        Self {
            glass,
            outline,
            triangles: (buffer("container glass", bytemuck::cast_slice(&mesh.triangles)), mesh.triangles.len() as u32),
            lines: (buffer("container outline", bytemuck::cast_slice(&mesh.lines)), mesh.lines.len() as u32),
        }
    }

    pub fn draw(&self, pass: &mut wgpu::RenderPass<'_>) {
        pass.set_pipeline(&self.glass);
        pass.set_vertex_buffer(0, self.triangles.0.slice(..));
        pass.draw(0..self.triangles.1, 0..1);
        self.draw_outline(pass);
    }

    /// The outline alone (over the water, which hides the glass behind it).
    pub fn draw_outline(&self, pass: &mut wgpu::RenderPass<'_>) {
        pass.set_pipeline(&self.outline);
        pass.set_vertex_buffer(0, self.lines.0.slice(..));
        pass.draw(0..self.lines.1, 0..1);
    }
}
