//! Stage `health` (shaders/health.wgsl + container.wgsl): the health check's summary of
//! the particles as one reduction in one workgroup, read back as 32 bytes. Its CPU twin
//! is [`crate::sim::health::Summary::of`].

use super::buffers::SolverBuffers;
use super::context::{Context, GpuError};
use super::pipeline::{Bind, bind, pipeline};
use super::shader::{COMMON, CONTAINER, ShaderSource, Specialisation};
use crate::sim::health::Summary;

pub const SHADER: ShaderSource = ShaderSource {
    name: "health.wgsl",
    includes: &[&COMMON, &CONTAINER],
    body: include_str!("../../shaders/health.wgsl"),
};

/// Bytes of the result: eight u32 words.
const RESULT: u64 = 32;

pub struct HealthPass {
    pipe: wgpu::ComputePipeline,
    bg: wgpu::BindGroup,
    pub result: wgpu::Buffer,
}

impl HealthPass {
    pub fn new(ctx: &Context, spec: Specialisation, b: &SolverBuffers) -> Self {
        use Bind::*;
        let result = ctx.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("health result"),
            size: RESULT,
            usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC,
            mapped_at_creation: false,
        });
        let (bgl, bg) =
            bind(ctx, "health", &[Uniform(&b.sim), Read(&b.pos), Read(&b.vel), Read(&b.id), ReadWrite(&result)]);
        Self { pipe: pipeline(ctx, &SHADER, "main", spec, &bgl), bg, result }
    }

    /// Records the reduction: a single workgroup, whatever the particle count.
    pub fn encode(&self, pass: &mut wgpu::ComputePass<'_>) {
        pass.set_pipeline(&self.pipe);
        pass.set_bind_group(0, &self.bg, &[]);
        pass.dispatch_workgroups(1, 1, 1);
    }

    /// Runs the pass and reads its result back as a [`Summary`] (mass from `mass`).
    pub fn run(&self, ctx: &Context, n: u32, mass: f64, step: u64, time: f64) -> Result<Summary, GpuError> {
        let mut enc = ctx.device.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("health") });
        {
            let mut pass =
                enc.begin_compute_pass(&wgpu::ComputePassDescriptor { label: Some("health"), timestamp_writes: None });
            self.encode(&mut pass);
        }
        ctx.queue.submit([enc.finish()]);
        let raw = ctx.read(&self.result, 0, RESULT)?;
        let w: &[u32] = bytemuck::cast_slice(&raw);
        let v2 = f64::from(f32::from_bits(w[5]));
        Ok(Summary {
            step,
            time,
            particles: n,
            non_finite: w[0],
            first_non_finite: w[1],
            outside: w[2],
            first_outside: w[3],
            fastest: if w[4] == u32::MAX { 0 } else { w[4] },
            max_speed: v2.sqrt(),
            kinetic_energy: 0.5 * mass * f64::from(f32::from_bits(w[6])),
            at_cap: w[7],
            capped_run: None,
        })
    }
}
