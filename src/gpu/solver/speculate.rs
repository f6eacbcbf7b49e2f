//! DFSPH's solves with fewer rounds encoded than their cap (docs/model.md, on the GPU):
//! each round is three dispatches, and an empty one still costs its dispatches (about
//! 0.1 ms each on lavapipe), so a batch encodes a few more rounds than its recent solves
//! needed. The state a batch starts from is copied aside first; a solve that runs out of
//! rounds before its tolerance or its cap marks its step, and the batch is then undone
//! and taken again with every round, so the result is the same as with every round.

use super::GpuSolver;
use crate::gpu::buffers::SolverBuffers;
use crate::gpu::context::GpuError;
use crate::gpu::health;
use crate::gpu::params::HealthRecord;

/// The capped flags' bit for a solve that ran out of encoded rounds.
pub const UNFINISHED: u32 = 4;
/// The fewest rounds a batch encodes (the density solve takes two at least, and a
/// round that decides).
const FEWEST: u32 = 8;

/// Copies of what a step reads of the one before: positions, velocities and ids in
/// its order, the warm start, the clock.
pub(super) struct Snapshot {
    copies: Vec<(wgpu::Buffer, wgpu::Buffer)>,
}

impl Snapshot {
    pub(super) fn new(device: &wgpu::Device, b: &SolverBuffers) -> Self {
        let copies = [&b.pos, &b.vel, &b.id, &b.warm, &b.control]
            .into_iter()
            .map(|src| {
                let copy = device.create_buffer(&wgpu::BufferDescriptor {
                    label: Some("dfsph batch start, copied aside"),
                    size: src.size(),
                    usage: wgpu::BufferUsages::COPY_SRC | wgpu::BufferUsages::COPY_DST,
                    mapped_at_creation: false,
                });
                (src.clone(), copy)
            })
            .collect();
        Self { copies }
    }

    fn save(&self, enc: &mut wgpu::CommandEncoder) {
        for (src, copy) in &self.copies {
            enc.copy_buffer_to_buffer(src, 0, copy, 0, src.size());
        }
    }

    fn restore(&self, enc: &mut wgpu::CommandEncoder) {
        for (src, copy) in &self.copies {
            enc.copy_buffer_to_buffer(copy, 0, src, 0, src.size());
        }
    }
}

impl GpuSolver {
    /// DFSPH: `k` steps (landing on `until`), submitted and read back (awaited), with the
    /// solves' rounds cut to the recent need and taken again in full where that was not
    /// enough.
    pub(super) async fn dfsph_batch(&mut self, k: u32, until: Option<f64>) -> Result<(), GpuError> {
        let full = self.full_rounds();
        if self.log_used + k > health::SLOTS {
            self.drain_log_async().await?;
        }
        let (step, used) = (self.step, self.log_used);
        loop {
            let mut enc =
                self.ctx.device.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("dfsph steps") });
            let speculative = self.rounds < full;
            if let (true, Some(s)) = (speculative, &self.snapshot) {
                s.save(&mut enc);
            }
            self.record(&mut enc, k, false, until, self.rounds);
            self.ctx.queue.submit([enc.finish()]);
            self.step += u64::from(k);
            self.log_used += k;
            let records = self.health.read(&self.ctx, self.log_used).await?;
            let unfinished = records[used as usize..].iter().any(|r| r.capped & UNFINISHED != 0);
            if unfinished && let Some(s) = &self.snapshot {
                let mut enc = self
                    .ctx
                    .device
                    .create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("dfsph batch undone") });
                s.restore(&mut enc);
                self.ctx.queue.submit([enc.finish()]);
                (self.step, self.log_used, self.rounds) = (step, used, full);
                self.retaken += 1;
                continue;
            }
            self.rounds = rounds_after(&records[used as usize..], full);
            self.take_records(&records, self.log_from);
            self.log_used = 0;
            self.log_from = self.step;
            return Ok(());
        }
    }

    /// Batches taken again with every round because a solve ran out of rounds.
    pub fn batches_retaken(&self) -> u64 {
        self.retaken
    }

    /// Every round a solve may need: its cap, and one that decides.
    pub(super) fn full_rounds(&self) -> u32 {
        self.params.dfsph.as_ref().map_or(1, |d| d.max_iterations + 1)
    }
}

/// The rounds the first batch encodes (it is taken again if they are too few).
pub(super) fn first_rounds(full: u32) -> u32 {
    FEWEST.min(full)
}

/// The rounds the next batch encodes: twice the most a solve of this one took, and
/// four more, within [FEWEST, full].
fn rounds_after(records: &[HealthRecord], full: u32) -> u32 {
    let most = records.iter().map(|r| r.div_iterations.max(r.dens_iterations)).max().unwrap_or(full);
    (2 * most + 4).clamp(FEWEST.min(full), full)
}
