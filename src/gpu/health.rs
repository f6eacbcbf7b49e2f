//! Stage `health` (shaders/health.wgsl + container.wgsl): the health check's summary of
//! the particles after every step, one reduction in one workgroup into the step's slot
//! of the health log, read back a block of slots at a time. Its CPU twin is
//! [`crate::sim::health::Summary::of`].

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

/// Words of one slot (`WORDS` in health.wgsl).
const WORDS: u64 = 10;
/// Slots for steps; one more, [`HealthPass::NOW`], for a summary asked for between steps.
pub const SLOTS: u32 = 1024;

pub struct HealthPass {
    pipe: wgpu::ComputePipeline,
    bg: wgpu::BindGroup,
    log: wgpu::Buffer,
}

impl HealthPass {
    /// The slot of a summary of the current state, outside the steps' slots.
    pub const NOW: u32 = SLOTS;

    pub fn new(ctx: &Context, spec: Specialisation, b: &SolverBuffers) -> Self {
        use Bind::*;
        let log = ctx.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("health log"),
            size: 4 * WORDS * u64::from(SLOTS + 1),
            usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC,
            mapped_at_creation: false,
        });
        let (bgl, bg) = bind(
            ctx,
            "health",
            &[
                Uniform(&b.sim),
                StepUniform(&b.steps, b.step_size),
                Read(&b.pos),
                Read(&b.vel),
                Read(&b.id),
                Read(&b.density),
                ReadWrite(&log),
            ],
        );
        Self { pipe: pipeline(ctx, &SHADER, "main", spec, &bgl), bg, log }
    }

    /// Records the reduction for the step whose entry is at `offset` (into the slot the
    /// entry names): a single workgroup, whatever the particle count.
    pub fn encode(&self, pass: &mut wgpu::ComputePass<'_>, offset: u32) {
        pass.set_pipeline(&self.pipe);
        pass.set_bind_group(0, &self.bg, &[offset]);
        pass.dispatch_workgroups(1, 1, 1);
    }

    /// Reads back slots `0..count`, the summaries of steps `first + 1 ..= first + count`
    /// (times from `dt`).
    pub fn read(&self, ctx: &Context, count: u32, first: u64, at: Reading) -> Result<Vec<Summary>, GpuError> {
        if count == 0 {
            return Ok(Vec::new());
        }
        let raw = ctx.read(&self.log, 0, 4 * WORDS * u64::from(count))?;
        let words: &[u32] = bytemuck::cast_slice(&raw);
        Ok(words
            .chunks(WORDS as usize)
            .zip(first + 1..)
            .map(|(w, step)| at.summary(w, step, step as f64 * at.dt))
            .collect())
    }

    /// Reads back the slot [`Self::NOW`], written by a pass the caller submitted.
    pub fn read_now(&self, ctx: &Context, step: u64, time: f64, at: Reading) -> Result<Summary, GpuError> {
        let raw = ctx.read(&self.log, 4 * WORDS * u64::from(Self::NOW), 4 * WORDS)?;
        Ok(at.summary(bytemuck::cast_slice(&raw), step, time))
    }
}

/// What a slot's words need to become a [`Summary`].
#[derive(Clone, Copy, Debug)]
pub struct Reading {
    pub particles: u32,
    pub mass: f64,
    pub dt: f64,
}

impl Reading {
    fn summary(&self, w: &[u32], step: u64, time: f64) -> Summary {
        let f = |k: usize| f64::from(f32::from_bits(w[k]));
        Summary {
            step,
            time,
            particles: self.particles,
            non_finite: w[0],
            first_non_finite: w[1],
            outside: w[2],
            first_outside: w[3],
            fastest: if w[4] == u32::MAX { 0 } else { w[4] },
            max_speed: f(5).sqrt(),
            kinetic_energy: 0.5 * self.mass * f(6),
            at_cap: w[7],
            potential_energy: self.mass * f(8),
            internal_energy: self.mass * f(9),
            density_capped: false,
        }
    }
}
