//! The health log read a frame late (the viewer's, and the web build's, one readback
//! mechanism): the log's slots written so far are copied into a staging buffer at the
//! end of a submission, mapped asynchronously once it is submitted, and taken when a
//! later frame's poll finds the mapping done; the next submission never waits for it.
//! The records carry, for DFSPH, the GPU clock's time, the solves and their errors.

use super::GpuSolver;
use crate::gpu::context::GpuError;
use std::sync::Arc;
use std::sync::atomic::{AtomicU8, Ordering};

/// Where the staging copy is: none, encoded (its submission pending), mapping, or
/// mapped (set by the mapping's callback); or its mapping failed.
const IDLE: u8 = 0;
const ENCODED: u8 = 1;
const MAPPING: u8 = 2;
const MAPPED: u8 = 3;
const FAILED: u8 = 4;

/// One staging copy of the log's first `slots` slots, the steps after `from`.
pub(super) struct LateLog {
    staging: wgpu::Buffer,
    state: Arc<AtomicU8>,
    slots: u32,
    from: u64,
}

impl LateLog {
    pub(super) fn new(device: &wgpu::Device, bytes: u64) -> Self {
        let staging = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("health log, read a frame late"),
            size: bytes,
            usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        Self { staging, state: Arc::new(AtomicU8::new(IDLE)), slots: 0, from: 0 }
    }
}

impl GpuSolver {
    /// Reads the health log a frame late from now on: `encode_late_read` before each
    /// submission of steps, `submitted` after it, `poll` once a frame; the health log
    /// then returns the summaries that have arrived, without waiting.
    pub fn read_frame_late(&mut self) {
        self.late = Some(LateLog::new(&self.ctx.device, self.health.log_bytes()));
    }

    /// Copies the slots written so far into the staging buffer at the end of `enc`,
    /// when no copy is in flight.
    pub fn encode_late_read(&mut self, enc: &mut wgpu::CommandEncoder) {
        let Some(late) = &mut self.late else { return };
        if self.log_used == 0 || late.state.load(Ordering::Acquire) != IDLE {
            return;
        }
        enc.copy_buffer_to_buffer(self.health.log(), 0, &late.staging, 0, self.health.bytes_of(self.log_used));
        (late.slots, late.from) = (self.log_used, self.log_from);
        late.state.store(ENCODED, Ordering::Release);
        // The steps after these write the slots from the first again (in queue order).
        self.log_used = 0;
        self.log_from = self.step;
    }

    /// After the submission that holds the copy: asks for its mapping.
    pub fn submitted(&mut self) {
        let Some(late) = &self.late else { return };
        if late.state.load(Ordering::Acquire) != ENCODED {
            return;
        }
        late.state.store(MAPPING, Ordering::Release);
        let state = late.state.clone();
        late.staging.map_async(wgpu::MapMode::Read, .., move |r| {
            state.store(if r.is_ok() { MAPPED } else { FAILED }, Ordering::Release);
        });
    }

    /// Takes the copy's summaries if its mapping is done (`wait`: waits for it).
    pub fn poll(&mut self, wait: bool) -> Result<(), GpuError> {
        let Some(late) = &self.late else { return Ok(()) };
        if matches!(late.state.load(Ordering::Acquire), IDLE | ENCODED) {
            return Ok(());
        }
        let how = if wait { wgpu::PollType::wait_indefinitely() } else { wgpu::PollType::Poll };
        self.ctx.device.poll(how).map_err(|e| GpuError::Wgpu(e.to_string()))?;
        match late.state.load(Ordering::Acquire) {
            MAPPED => {}
            FAILED => return Err(GpuError::Wgpu("mapping the health log failed".into())),
            _ => return Ok(()),
        }
        let (slots, from) = (late.slots, late.from);
        let raw = {
            let view = late.staging.get_mapped_range(..).map_err(|e| GpuError::Wgpu(format!("{e:?}")))?;
            view[..self.health.bytes_of(slots) as usize].to_vec()
        };
        late.staging.unmap();
        late.state.store(IDLE, Ordering::Release);
        self.take_records(&crate::gpu::shareable::read_storage(&raw), from);
        Ok(())
    }
}
