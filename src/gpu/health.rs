//! Stage `health` (shaders/health.wgsl + container.wgsl): the health check's summary of
//! the particles after every step, reduced per chunk of particles (`partial`) and over
//! the chunks (`finish`) into the step's slot of the health log, read back a block of
//! slots at a time. Its CPU twin is [`crate::sim::health::Summary::of`].

use super::buffers::SolverBuffers;
use super::context::{Context, GpuError};
use super::params::HealthRecord;
use super::pipeline::{Bind, bind, pipeline};
use super::shader::{COMMON, CONTAINER, ShaderSource, Specialisation};
use super::shareable::read_storage;
use crate::sim::health::{CHUNK, Summary};
use encase::ShaderSize;

pub const SHADER: ShaderSource = ShaderSource {
    name: "health.wgsl",
    includes: &[&COMMON, &CONTAINER],
    body: include_str!("../../shaders/health.wgsl"),
};

/// Bytes of one record.
const RECORD: u64 = HealthRecord::SHADER_SIZE.get();
/// Slots for steps; one more, [`HealthPass::NOW`], for a summary asked for between steps.
pub const SLOTS: u32 = 1024;

pub struct HealthPass {
    partial: wgpu::ComputePipeline,
    finish: wgpu::ComputePipeline,
    bg: wgpu::BindGroup,
    log: wgpu::Buffer,
    /// Workgroups of `partial`: one per chunk.
    groups: u32,
}

impl HealthPass {
    /// The slot of a summary of the current state, outside the steps' slots.
    pub const NOW: u32 = SLOTS;

    pub fn new(ctx: &Context, spec: Specialisation, b: &SolverBuffers) -> Self {
        use Bind::*;
        let log = ctx.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("health log"),
            size: RECORD * u64::from(SLOTS + 1),
            usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC,
            mapped_at_creation: false,
        });
        let groups = b.n.div_ceil(CHUNK as u32).max(1);
        let partials = ctx.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("health partials"),
            size: RECORD * u64::from(groups),
            usage: wgpu::BufferUsages::STORAGE,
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
                ReadWrite(&partials),
                ReadWrite(&log),
                Read(&b.control),
            ],
        );
        Self {
            partial: pipeline(ctx, &SHADER, "partial", spec, &bgl),
            finish: pipeline(ctx, &SHADER, "finish", spec, &bgl),
            bg,
            log,
            groups,
        }
    }

    /// Records the reduction for the step whose entry is at `offset` (into the slot the
    /// entry names): a workgroup per chunk, then one over the chunks.
    pub fn encode(&self, pass: &mut wgpu::ComputePass<'_>, offset: u32) {
        pass.set_bind_group(0, &self.bg, &[offset]);
        pass.set_pipeline(&self.partial);
        let (x, y) = (self.groups.min(65_535), self.groups.div_ceil(65_535));
        pass.dispatch_workgroups(x, y, 1);
        pass.set_pipeline(&self.finish);
        pass.dispatch_workgroups(1, 1, 1);
    }

    /// The log buffer, for copies of its slots.
    pub fn log(&self) -> &wgpu::Buffer {
        &self.log
    }

    /// Bytes of `slots` slots.
    pub fn bytes_of(&self, slots: u32) -> u64 {
        RECORD * u64::from(slots)
    }

    /// Bytes of the steps' slots.
    pub fn log_bytes(&self) -> u64 {
        self.bytes_of(SLOTS)
    }

    /// Reads back slots `0..count`, the records of the steps since the last read.
    pub async fn read(&self, ctx: &Context, count: u32) -> Result<Vec<HealthRecord>, GpuError> {
        if count == 0 {
            return Ok(Vec::new());
        }
        Ok(read_storage(&ctx.read_async(&self.log, 0, RECORD * u64::from(count)).await?))
    }

    /// Reads back the slot [`Self::NOW`], written by a pass the caller submitted.
    pub fn read_now(&self, ctx: &Context, step: u64, time: f64, at: Reading) -> Result<Summary, GpuError> {
        let raw = ctx.read(&self.log, RECORD * u64::from(Self::NOW), RECORD)?;
        let r = read_storage::<HealthRecord>(&raw).first().copied().unwrap_or_default();
        Ok(at.summary(&r, step, time))
    }
}

/// What a slot's words need to become a [`Summary`].
#[derive(Clone, Copy, Debug)]
pub struct Reading {
    pub particles: u32,
    pub mass: f64,
    pub dt: f64,
    /// The time is the GPU clock's (DFSPH), not step × dt.
    pub clock: bool,
}

impl Reading {
    /// The time after `step`, whose record is `r`.
    pub fn time(&self, r: &HealthRecord, step: u64) -> f64 {
        if self.clock { f64::from(r.time_hi) + f64::from(r.time_lo) } else { step as f64 * self.dt }
    }

    pub fn summary(&self, r: &HealthRecord, step: u64, time: f64) -> Summary {
        Summary {
            step,
            time,
            particles: self.particles,
            non_finite: r.nf,
            first_non_finite: r.nf_id,
            outside: r.out,
            first_outside: r.out_id,
            fastest: if r.fast == u32::MAX { 0 } else { r.fast },
            max_speed: f64::from(r.v2).sqrt(),
            kinetic_energy: 0.5 * self.mass * f64::from(r.ke),
            at_cap: r.cap,
            potential_energy: self.mass * f64::from(r.pe),
            internal_energy: self.mass * f64::from(r.u),
            density_capped: r.capped & 2 != 0,
        }
    }
}
