//! Test hook for tests/gpu/kernels.rs: one dispatch of the container code
//! (shaders/container.wgsl's `intersect` and `advance`, the code the `integrate` stage
//! runs) over a batch of segments, each with its own box, through shaders/collide.wgsl.
//! The solver does not use it.

use super::context::{Context, GpuError};
use super::pipeline::{Bind, bind, dispatch, pipeline};
use super::shader::{COMMON, CONTAINER, ShaderSource, Specialisation};
use super::shareable::{Vec4, read_storage, storage_bytes};
use encase::{ShaderSize, ShaderType};
use wgpu::util::DeviceExt;

pub const SHADER: ShaderSource = ShaderSource {
    name: "collide.wgsl",
    includes: &[&COMMON, &CONTAINER],
    body: include_str!("../../shaders/collide.wgsl"),
};

/// `struct Segment` in collide.wgsl: one box and one move a → a + v dt.
#[derive(Clone, Copy, Debug, Default, PartialEq, ShaderType)]
pub struct Segment {
    /// xyz: box centre; w: corner radius.
    pub centre: Vec4<f32>,
    /// xyz: inner box half extents (half − r); w: pushback after a contact.
    pub inner: Vec4<f32>,
    /// xyz: start a; w: the wall factor.
    pub a: Vec4<f32>,
    /// xyz: velocity v; w: dt.
    pub v: Vec4<f32>,
}

/// `struct Collision` in collide.wgsl.
#[derive(Clone, Copy, Debug, Default, PartialEq, ShaderType)]
pub struct Collision {
    /// xyz: the contact point of `intersect`; w: 1 on a contact, else 0.
    pub point: Vec4<f32>,
    /// xyz: the contact normal.
    pub normal: Vec4<f32>,
    /// xyz: the position after `advance`.
    pub pos: Vec4<f32>,
    /// xyz: the velocity after `advance`.
    pub vel: Vec4<f32>,
}

/// Runs the container code on every segment in one dispatch (`dim` 2 or 3).
pub fn collide(ctx: &Context, dim: u32, segments: &[Segment]) -> Result<Vec<Collision>, GpuError> {
    let d = &ctx.device;
    let n = segments.len().max(1) as u64;
    ctx.check_storage("collision test segments", n * Segment::SHADER_SIZE.get())?;
    let mut input = segments.to_vec();
    input.resize(n as usize, Segment::default());
    let segs = d.create_buffer_init(&wgpu::util::BufferInitDescriptor {
        label: Some("collide segments"),
        contents: &storage_bytes(&input),
        usage: wgpu::BufferUsages::STORAGE,
    });
    let out = d.create_buffer(&wgpu::BufferDescriptor {
        label: Some("collide outcomes"),
        size: n * Collision::SHADER_SIZE.get(),
        usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC,
        mapped_at_creation: false,
    });
    let (bgl, bg) = bind(ctx, "collide", &[Bind::Read(&segs), Bind::ReadWrite(&out)]);
    let pipe = pipeline(ctx, &SHADER, "main", Specialisation::plain(dim), &bgl);
    let mut enc = d.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("collide") });
    {
        let mut pass =
            enc.begin_compute_pass(&wgpu::ComputePassDescriptor { label: Some("collide"), timestamp_writes: None });
        dispatch(&mut pass, &pipe, &bg, &[], n as u32);
    }
    ctx.queue.submit([enc.finish()]);
    let raw = ctx.read(&out, 0, n * Collision::SHADER_SIZE.get())?;
    let mut outcomes: Vec<Collision> = read_storage(&raw);
    outcomes.truncate(segments.len());
    Ok(outcomes)
}
