//! Test hook for tests/gpu_kernels.rs: one dispatch of the container code
//! (shaders/container.wgsl's `intersect` and `advance`, the code the `integrate` stage
//! runs) over a batch of segments, each with its own box, through shaders/collide.wgsl.
//! The solver does not use it.

use super::context::GpuError;
use super::{Bind, Context, ShaderSource, Specialisation, bind_group, dispatch, layout, pipeline};
use bytemuck::{Pod, Zeroable};
use wgpu::util::DeviceExt;

pub const SHADER: ShaderSource = ShaderSource {
    name: "collide.wgsl",
    includes: &["container.wgsl"],
    body: include_str!("../../shaders/collide.wgsl"),
};

/// `struct Segment` in collide.wgsl: one box and one move a → a + v dt.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, Pod, Zeroable)]
pub struct Segment {
    /// xyz: box centre; w: corner radius.
    pub centre: [f32; 4],
    /// xyz: inner box half extents (half − r); w: pushback after a contact.
    pub inner: [f32; 4],
    /// xyz: start a; w: the wall factor.
    pub a: [f32; 4],
    /// xyz: velocity v; w: dt.
    pub v: [f32; 4],
}

/// `struct Outcome` in collide.wgsl.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, Pod, Zeroable)]
pub struct Outcome {
    /// xyz: the contact point of `intersect`; w: 1 on a contact, else 0.
    pub point: [f32; 4],
    /// xyz: the contact normal.
    pub normal: [f32; 4],
    /// xyz: the position after `advance`.
    pub pos: [f32; 4],
    /// xyz: the velocity after `advance`.
    pub vel: [f32; 4],
}

/// Runs the container code on every segment in one dispatch (`dim` 2 or 3).
pub fn collide(ctx: &Context, dim: u32, segments: &[Segment]) -> Result<Vec<Outcome>, GpuError> {
    let d = &ctx.device;
    let n = segments.len().max(1) as u64;
    ctx.check_storage("collision test segments", n * size_of::<Segment>() as u64)?;
    let mut input = segments.to_vec();
    input.resize(n as usize, Segment::default());
    let segs = d.create_buffer_init(&wgpu::util::BufferInitDescriptor {
        label: Some("collide segments"),
        contents: bytemuck::cast_slice(&input),
        usage: wgpu::BufferUsages::STORAGE,
    });
    let out = d.create_buffer(&wgpu::BufferDescriptor {
        label: Some("collide outcomes"),
        size: n * size_of::<Outcome>() as u64,
        usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC,
        mapped_at_creation: false,
    });
    let bgl = layout(ctx, "collide", &[Bind::Read, Bind::ReadWrite]);
    let spec = Specialisation::plain(dim);
    let pipe = pipeline(ctx, &SHADER, "main", spec, &bgl);
    let bg = bind_group(ctx, "collide", &bgl, &[(&segs, None), (&out, None)]);
    let mut enc = d.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("collide") });
    {
        let mut pass =
            enc.begin_compute_pass(&wgpu::ComputePassDescriptor { label: Some("collide"), timestamp_writes: None });
        dispatch(&mut pass, &pipe, &bg, &[], n as u32);
    }
    ctx.queue.submit([enc.finish()]);
    let raw = ctx.read(&out, 0, n * size_of::<Outcome>() as u64)?;
    let mut outcomes: Vec<Outcome> = bytemuck::cast_slice(&raw).to_vec();
    outcomes.truncate(segments.len());
    Ok(outcomes)
}
