//! The particles as the renderer (and any later pass) reads them: one bind group
//! layout of four read-only storage buffers, the same for a live solver and for a
//! replayed state, so both share one render path (docs/viewer.md).
//!
//! Bindings, in this order: 0 `pos: array<vec4<f32>>` (xyz, w unused),
//! 1 `vel: array<vec4<f32>>`, 2 `density: array<f32>`, 3 `pressure: array<f32>`.
//! Index i is the same particle in all four.

use crate::sim::state::State;
use wgpu::util::DeviceExt;

/// The bind group layout of the particle buffers.
pub struct ParticleLayout {
    pub layout: wgpu::BindGroupLayout,
}

impl ParticleLayout {
    /// wgpu deduplicates identical layouts, so a pipeline built on one `ParticleLayout`
    /// accepts a binding made on another.
    pub fn new(device: &wgpu::Device) -> Self {
        let entry = |binding: u32| wgpu::BindGroupLayoutEntry {
            binding,
            visibility: wgpu::ShaderStages::VERTEX | wgpu::ShaderStages::FRAGMENT | wgpu::ShaderStages::COMPUTE,
            ty: wgpu::BindingType::Buffer {
                ty: wgpu::BufferBindingType::Storage { read_only: true },
                has_dynamic_offset: false,
                min_binding_size: None,
            },
            count: None,
        };
        let entries = [entry(0), entry(1), entry(2), entry(3)];
        Self {
            layout: device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
                label: Some("particles (pos, vel, density, pressure)"),
                entries: &entries,
            }),
        }
    }
}

/// A bind group over four particle buffers, and how many particles they hold.
pub struct ParticleBinding {
    pub group: wgpu::BindGroup,
    pub count: u32,
}

impl ParticleBinding {
    /// Binds `[pos, vel, density, pressure]`.
    pub fn new(device: &wgpu::Device, layout: &ParticleLayout, buffers: [&wgpu::Buffer; 4], count: u32) -> Self {
        let entries: Vec<_> = buffers
            .iter()
            .enumerate()
            .map(|(i, b)| wgpu::BindGroupEntry { binding: i as u32, resource: b.as_entire_binding() })
            .collect();
        let group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("particles"),
            layout: &layout.layout,
            entries: &entries,
        });
        Self { group, count }
    }
}

/// A stored state uploaded into buffers of the particle layout (replay).
pub struct UploadedState {
    buffers: [wgpu::Buffer; 4],
    binding: ParticleBinding,
}

impl UploadedState {
    pub fn new(device: &wgpu::Device, layout: &ParticleLayout, s: &State) -> Self {
        let [pos, vel, density, pressure] = columns(s);
        let usage = wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_DST;
        let init = |label: &str, contents: &[u8]| {
            device.create_buffer_init(&wgpu::util::BufferInitDescriptor { label: Some(label), contents, usage })
        };
        let buffers = [
            init("replay pos", &pos),
            init("replay vel", &vel),
            init("replay density", &density),
            init("replay pressure", &pressure),
        ];
        let binding =
            ParticleBinding::new(device, layout, [&buffers[0], &buffers[1], &buffers[2], &buffers[3]], s.len() as u32);
        Self { buffers, binding }
    }

    /// Writes another state with the same particle count into the same buffers.
    pub fn write(&self, queue: &wgpu::Queue, s: &State) -> bool {
        if s.len() as u32 != self.binding.count {
            return false;
        }
        for (b, bytes) in self.buffers.iter().zip(columns(s)) {
            queue.write_buffer(b, 0, &bytes);
        }
        true
    }

    pub fn binding(&self) -> &ParticleBinding {
        &self.binding
    }
}

/// The state's fields as the layout's bytes (one element at least: empty buffers
/// cannot be bound).
fn columns(s: &State) -> [Vec<u8>; 4] {
    let vec4 = |a: &[[f32; 3]]| -> Vec<u8> {
        let mut v: Vec<[f32; 4]> = a.iter().map(|p| [p[0], p[1], p[2], 0.0]).collect();
        if v.is_empty() {
            v.push([0.0; 4]);
        }
        bytemuck::cast_slice(&v).to_vec()
    };
    let word = |a: &[f32]| -> Vec<u8> {
        let mut v = a.to_vec();
        v.resize(s.len().max(1), 0.0);
        bytemuck::cast_slice(&v).to_vec()
    };
    [vec4(&s.pos), vec4(&s.vel), word(&s.density), word(&s.pressure)]
}
