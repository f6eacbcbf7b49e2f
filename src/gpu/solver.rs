//! `GpuSolver`: the stage passes over the scene's buffers (src/gpu/buffers.rs), and
//! `Solver` for the CLI; reading back is in solver/readback.rs. Steps
//! are encoded many per submission; the timeline's values of each step sit in one
//! uniform buffer, one entry per step at a dynamic offset, so nothing is read back
//! between steps.

use super::advect::AdvectPass;
use super::buffers::SolverBuffers;
use super::context::{CAN_BLOCK, Context, GpuError, blocking};
use super::density::DensityPass;
use super::dfsph::{DfsphPass, Kind};
use super::forces::ForcesPass;
use super::grid::GridPass;
use super::health::{self, HealthPass, Reading};
use super::integrate::IntegratePass;
use super::params::{HealthRecord, Step};
use super::particles::{ParticleBinding, ParticleLayout};
use super::prefix_sum::PrefixSum;
use super::scatter::ScatterPass;
use super::shader::Specialisation;
use super::timeline::TimelinePass;
use crate::scene::Viscosity;
use crate::sim::cpu::Totals;
use crate::sim::cpu::dfsph::Solve;
use crate::sim::diagnostics::Diagnostics;
use crate::sim::health::Summary;
use crate::sim::health::log::HealthLog;
use crate::sim::params::Params;
use crate::sim::plan::{GpuPass, Plan};
use crate::sim::real::Vec3;
use crate::sim::solver::{Solver, SolverError};
use crate::sim::state::State;
use crate::sim::timeline::{Environment, Overrides};
use std::sync::Arc;

mod late;
mod readback;
mod speculate;

/// Steps encoded in one submission at most (the step uniform's entries).
pub use super::buffers::BATCH;

/// Timestamp queries around each pass.
struct Timer {
    set: wgpu::QuerySet,
    resolve: wgpu::Buffer,
}

/// The fields after the last step, by particle id, as the verify command and the
/// parity tests compare them.
#[derive(Clone, Debug, Default)]
pub struct Fields {
    pub pos: Vec<[f32; 3]>,
    pub vel: Vec<[f32; 3]>,
    pub density: Vec<f32>,
    pub pressure: Vec<f32>,
    pub accel: Vec<[f32; 3]>,
}

/// The sorted grid after the last step's `grid` stage.
#[derive(Clone, Debug, Default)]
pub struct SortedGrid {
    /// cells + 1 starts.
    pub cell_start: Vec<u32>,
    /// Cell of each sorted particle.
    pub cell_of: Vec<u32>,
    /// Id of each sorted particle.
    pub id: Vec<u32>,
    /// Sorted positions.
    pub pos: Vec<[f32; 3]>,
}

pub struct GpuSolver {
    ctx: Arc<Context>,
    params: Params,
    buffers: SolverBuffers,
    grid: GridPass,
    scan: PrefixSum,
    scatter: ScatterPass,
    density: DensityPass,
    forces: ForcesPass,
    integrate: IntegratePass,
    /// The incompressible solver's passes (DFSPH scenes).
    dfsph: Option<(DfsphPass, AdvectPass, TimelinePass)>,
    health: HealthPass,
    timer: Option<Timer>,
    binding: ParticleBinding,
    overrides: Overrides,
    /// The plan's GPU passes, in order.
    passes: Vec<GpuPass>,
    time: f64,
    step: u64,
    /// Health log slots written since the last read, for the steps after `log_from`;
    /// and the summaries read back and not yet taken.
    log_used: u32,
    log_from: u64,
    pending: HealthLog,
    /// DFSPH: the last step's dt as read back (the timeline's times of the steps
    /// encoded next are estimated from it), the run's solves and those at the cap.
    dt_last: f64,
    totals: Totals,
    capped: u64,
    /// The log read a frame late (the viewer), when asked for.
    late: Option<late::LateLog>,
    /// The last record taken (the viewer's panel shows its solves).
    last: Option<HealthRecord>,
    /// DFSPH: the rounds each solve encodes in the next batch, and the copy of a
    /// batch's start that lets a batch with too few be taken again (solver/speculate.rs).
    rounds: u32,
    snapshot: Option<speculate::Snapshot>,
    /// Batches taken again with every round.
    retaken: u64,
}

impl GpuSolver {
    pub fn new(ctx: Arc<Context>, params: Params, points: &[[f64; 3]]) -> Result<Self, GpuError> {
        Self::build(ctx, params, points, None)
    }

    /// The solver with `slots` neighbour-list slots per particle (rounded up to a multiple of 4)
    /// instead of the scene's (0: `forces` scans the cells), for the tests of both paths.
    pub fn with_neighbour_slots(
        ctx: Arc<Context>,
        params: Params,
        points: &[[f64; 3]],
        slots: u32,
    ) -> Result<Self, GpuError> {
        Self::build(ctx, params, points, Some(slots))
    }

    fn build(ctx: Arc<Context>, params: Params, points: &[[f64; 3]], slots: Option<u32>) -> Result<Self, GpuError> {
        // DFSPH's entry points bind up to 10 storage buffers each, a browser's limit
        // (docs/web.md): a device with fewer is refused by name before any pass is made.
        let max = ctx.storage_per_stage();
        if params.dfsph.is_some() && max < super::dfsph::STORAGE {
            return Err(GpuError::Bindings {
                what: "the incompressible solver (DFSPH)",
                needed: super::dfsph::STORAGE,
                max,
            });
        }
        let buffers = SolverBuffers::new(&ctx, &params, points, slots)?;
        let spec = Specialisation { neighbour_slots: buffers.slots, ..Specialisation::of(&params) };
        let scope = ctx.device.push_error_scope(wgpu::ErrorFilter::Validation);
        let grid = GridPass::new(&ctx, spec, &buffers);
        let scan = PrefixSum::new(&ctx, &buffers.count, buffers.cells + 1);
        let scatter = ScatterPass::new(&ctx, spec, &buffers);
        let density = DensityPass::new(&ctx, spec, &buffers);
        let forces = ForcesPass::new(&ctx, spec, &buffers);
        let integrate = IntegratePass::new(&ctx, spec, &buffers);
        let health = HealthPass::new(&ctx, spec, &buffers);
        let dfsph = params.dfsph.as_ref().map(|d| {
            let viscous_walls =
                params.wall_density && matches!(params.viscosity, Viscosity::Laplacian { mu } if mu != 0.0);
            (
                DfsphPass::new(&ctx, spec, &buffers, d.max_iterations, viscous_walls),
                AdvectPass::new(&ctx, spec, &buffers),
                TimelinePass::new(&ctx, spec, &buffers),
            )
        });
        if let Some(e) = super::context::scope_error(scope) {
            return Err(e);
        }
        let passes = Plan::of(&params).gpu_pass_sequence();
        let params_dt = params.dt;
        let params_rounds = params.dfsph.as_ref().map_or(1, |d| speculate::first_rounds(d.max_iterations + 1));
        let snapshot = params.dfsph.is_some().then(|| speculate::Snapshot::new(&ctx.device, &buffers));
        let timer = ctx.timestamps.then(|| {
            let count = 2 * passes.len() as u32;
            Timer {
                set: ctx.device.create_query_set(&wgpu::QuerySetDescriptor {
                    label: Some("pass timestamps"),
                    ty: wgpu::QueryType::Timestamp,
                    count,
                }),
                resolve: ctx.device.create_buffer(&wgpu::BufferDescriptor {
                    label: Some("pass timestamps resolved"),
                    size: 8 * u64::from(count),
                    usage: wgpu::BufferUsages::QUERY_RESOLVE | wgpu::BufferUsages::COPY_SRC,
                    mapped_at_creation: false,
                }),
            }
        });
        let layout = ParticleLayout::new(&ctx.device);
        let binding = ParticleBinding::new(
            &ctx.device,
            &layout,
            [&buffers.pos, &buffers.vel, &buffers.density, &buffers.pressure],
            buffers.n,
        );
        Ok(Self {
            ctx,
            params,
            buffers,
            grid,
            scan,
            scatter,
            density,
            forces,
            integrate,
            dfsph,
            health,
            timer,
            binding,
            overrides: Overrides::default(),
            passes,
            time: 0.0,
            step: 0,
            log_used: 0,
            log_from: 0,
            pending: HealthLog::default(),
            dt_last: params_dt,
            totals: Totals::default(),
            capped: 0,
            late: None,
            last: None,
            rounds: params_rounds,
            snapshot,
            retaken: 0,
        })
    }

    pub fn context(&self) -> &Context {
        &self.ctx
    }

    /// The scene's buffers and specialisation, for passes that read them (src/gpu/surface.rs).
    pub fn buffers(&self) -> &SolverBuffers {
        &self.buffers
    }

    pub fn specialisation(&self) -> Specialisation {
        Specialisation { neighbour_slots: self.buffers.slots, ..Specialisation::of(&self.params) }
    }

    /// Re-sorts the particles at their current positions (the `grid`, `prefix_sum` and
    /// `scatter` passes of a step, one compute pass): afterwards `pos_s`, `vel_s`,
    /// `id_s`, `cell_s` and the cell starts describe where the particles are now, while
    /// `pos`, `vel`, `density`, `pressure` and `accel` keep the last step's order.
    pub fn encode_sort(&self, enc: &mut wgpu::CommandEncoder) {
        let mut pass =
            enc.begin_compute_pass(&wgpu::ComputePassDescriptor { label: Some("re-sort"), timestamp_writes: None });
        self.grid.encode(&mut pass);
        self.scan.encode(&mut pass);
        self.scatter.encode(&mut pass);
    }

    /// DFSPH: the steps read back so far, their dt and both solves' iterations, and the
    /// solves that reached the cap (the CPU twin's `Solves::totals` and `capped`).
    pub fn solves(&self) -> (Totals, u64) {
        (self.totals, self.capped)
    }

    pub fn cell_count(&self) -> u32 {
        self.buffers.cells
    }

    /// The GPU passes a step encodes, in order (`timed_step` reports a time for each).
    pub fn gpu_passes(&self) -> &[GpuPass] {
        &self.passes
    }

    /// The time step `step` starts at: step × dt; for DFSPH, whose clock is on the GPU
    /// and whose `environment` pass writes the step's timeline values from it, the
    /// time read back last.
    fn start_of(&self, step: u64) -> f64 {
        if self.dfsph.is_some() { self.time } else { step as f64 * self.params.dt }
    }

    /// Writes the per-step entries of steps `self.step .. self.step + k` (k ≤ BATCH,
    /// with room for them in the health log) and records their passes, each step's
    /// `health` into its slot, into `enc`, with timestamps when `timed` (then k must
    /// be 1; the health pass is not timed). A DFSPH step lands on `until` when near and
    /// encodes `rounds` rounds of each solve.
    fn record(&self, enc: &mut wgpu::CommandEncoder, k: u32, timed: bool, until: Option<f64>, rounds: u32) {
        let b = &self.buffers;
        let mut entries = encase::DynamicUniformBuffer::new_with_alignment(Vec::new(), b.step_align);
        let offsets: Vec<u32> = (self.step..self.step + u64::from(k))
            .zip(self.log_used..)
            .map(|(step, slot)| {
                let env = self.overrides.apply(self.params.timeline.at(self.start_of(step)));
                let entry = Step::new(&self.params, &env, step == 0, slot);
                let entry = until.map_or(entry, |t| entry.until(t));
                // Writing into a Vec fails only when it cannot grow.
                entries.write(&entry).expect("growing the step entries") as u32
            })
            .collect();
        self.ctx.queue.write_buffer(&b.steps, 0, &entries.into_inner());
        for offset in offsets {
            if let Some((.., timeline)) = &self.dfsph {
                let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor {
                    label: Some("timeline"),
                    timestamp_writes: None,
                });
                timeline.encode(&mut pass, offset);
            }
            for (p, &gpu_pass) in self.passes.iter().enumerate() {
                let timestamp_writes =
                    self.timer.as_ref().filter(|_| timed).map(|t| wgpu::ComputePassTimestampWrites {
                        query_set: &t.set,
                        beginning_of_pass_write_index: Some(2 * p as u32),
                        end_of_pass_write_index: Some(2 * p as u32 + 1),
                    });
                let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor {
                    label: Some(gpu_pass.name()),
                    timestamp_writes,
                });
                match gpu_pass {
                    GpuPass::Grid => self.grid.encode(&mut pass),
                    GpuPass::PrefixSum => self.scan.encode(&mut pass),
                    GpuPass::Scatter => self.scatter.encode(&mut pass),
                    GpuPass::Density => self.density.encode(&mut pass),
                    GpuPass::Forces => {
                        self.forces.encode(&mut pass, offset);
                        if let Some((d, ..)) = &self.dfsph {
                            d.encode_wall_viscosity(&mut pass);
                        }
                    }
                    GpuPass::Integrate => self.integrate.encode(&mut pass, offset),
                    _ => self.record_dfsph(&mut pass, gpu_pass, offset, rounds),
                }
            }
            let mut pass =
                enc.begin_compute_pass(&wgpu::ComputePassDescriptor { label: Some("health"), timestamp_writes: None });
            self.health.encode(&mut pass, offset);
        }
        if let (Some(t), true) = (&self.timer, timed) {
            enc.resolve_query_set(&t.set, 0..2 * self.passes.len() as u32, &t.resolve, 0);
        }
    }

    /// The incompressible solver's passes (the plan has them only for its scenes).
    fn record_dfsph(&self, pass: &mut wgpu::ComputePass<'_>, gpu_pass: GpuPass, offset: u32, rounds: u32) {
        let Some((d, a, _)) = &self.dfsph else { return };
        match gpu_pass {
            GpuPass::Factor => d.encode_factor(pass),
            GpuPass::Divergence => d.encode_solve(pass, Kind::Divergence, rounds),
            GpuPass::TimeStep => a.encode_time_step(pass, offset),
            GpuPass::Predict => a.encode_predict(pass, offset),
            GpuPass::Pressure => d.encode_solve(pass, Kind::Density, rounds),
            GpuPass::Advect => a.encode_advect(pass, offset),
            _ => {}
        }
    }

    /// Encodes up to `k` (≤ BATCH) steps into the caller's encoder without waiting and
    /// returns how many. The per-step entries go through `queue.write_buffer`, so the
    /// caller submits `enc` before the next call. When the health log is full its slots
    /// are read back first (the steps submitted before are waited for).
    /// A DFSPH step lands on the timeline's next keyframe after the time read back last
    /// (a frame late: one the GPU has passed is no target, `clock` in advect.wgsl).
    pub fn encode_steps(&mut self, enc: &mut wgpu::CommandEncoder, k: u32) -> Result<u32, GpuError> {
        let change = self.dfsph.as_ref().and_then(|_| self.params.timeline.next_change(self.time));
        self.encode_until(enc, k, change)
    }

    /// As [`Self::encode_steps`], a DFSPH step landing on `until` when near. A DFSPH
    /// solver's time is the GPU clock's, known once the log is read.
    fn encode_until(&mut self, enc: &mut wgpu::CommandEncoder, k: u32, until: Option<f64>) -> Result<u32, GpuError> {
        let k = k.min(BATCH);
        if self.log_used + k > health::SLOTS {
            self.drain_log()?;
        }
        self.record(enc, k, false, until, self.full_rounds());
        self.step += u64::from(k);
        self.log_used += k;
        if self.dfsph.is_none() {
            self.time = self.step as f64 * self.params.dt;
        }
        Ok(k)
    }

    fn reading(&self) -> Reading {
        Reading { particles: self.buffers.n, mass: self.params.mass, dt: self.params.dt, clock: self.dfsph.is_some() }
    }

    /// Reads the health log's slots back into `pending`, after the copy a frame late
    /// in flight if there is one.
    fn drain_log(&mut self) -> Result<(), GpuError> {
        blocking(self.drain_log_async())
    }

    /// [`Self::drain_log`] awaited (in a browser the copy a frame late is taken only if
    /// it has arrived).
    async fn drain_log_async(&mut self) -> Result<(), GpuError> {
        self.poll(CAN_BLOCK)?;
        let records = self.health.read(&self.ctx, self.log_used).await?;
        self.take_records(&records, self.log_from);
        self.log_used = 0;
        self.log_from = self.step;
        Ok(())
    }

    /// The records of the steps after `from` into `pending` (and, for DFSPH, the clock
    /// and the solves into the time and the run's totals).
    fn take_records(&mut self, records: &[HealthRecord], from: u64) {
        let at = self.reading();
        for (r, step) in records.iter().zip(from + 1..) {
            let time = at.time(r, step);
            self.pending.push(at.summary(r, step, time));
            if self.dfsph.is_some() {
                self.time = time;
                self.dt_last = f64::from(r.dt);
                let solve = |iterations| Solve { iterations, ..Solve::default() };
                self.totals.add(self.dt_last, &solve(r.div_iterations), &solve(r.dens_iterations));
                self.capped += u64::from(r.capped & 1) + u64::from(r.capped >> 1 & 1);
            }
            self.last = Some(*r);
        }
    }

    /// DFSPH: the last step taken back: (divergence, density) iterations and the mean
    /// density error (ρ* − ρ0)/ρ0 it stopped at.
    pub fn last_solves(&self) -> Option<(u32, u32, f64)> {
        let r = self.last.filter(|_| self.dfsph.is_some())?;
        Some((r.div_iterations, r.dens_iterations, f64::from(r.dens_error)))
    }

    /// The time step the next steps are expected to take: the scene's, or for DFSPH
    /// the last one read back.
    pub fn step_dt(&self) -> f64 {
        if self.dfsph.is_some() { self.dt_last } else { self.params.dt }
    }

    /// Whether summaries have arrived that the health log has not yet given out.
    pub fn has_arrived(&self) -> bool {
        !self.pending.is_empty()
    }

    /// Steps to the time `t` (the whole steps that fit; DFSPH: until its GPU clock reads
    /// `t`), each batch awaited.
    pub async fn advance_to_async(&mut self, t: f64) -> Result<(), GpuError> {
        if self.dfsph.is_none() {
            let n = self.params.steps_at(t).saturating_sub(self.step);
            return self.advance_async(n).await;
        }
        self.advance_clock_to(t).await
    }

    /// DFSPH: steps until the GPU clock reads `t`. A step is at most the scene's dt, so
    /// ⌊(t − now)/dt⌋ steps never pass t; each batch's clock is read back before the next.
    /// A batch ends on the timeline's next keyframe before t, as the CPU twin's steps do.
    async fn advance_clock_to(&mut self, t: f64) -> Result<(), GpuError> {
        while self.time < t - 1e-9 {
            let before = self.time;
            let target = self.params.timeline.next_change(self.time).map_or(t, |c| c.min(t));
            let k = self.steps_before(target, BATCH);
            self.dfsph_batch(k, Some(target)).await?;
            if self.time.partial_cmp(&before) != Some(std::cmp::Ordering::Greater) {
                return Err(GpuError::Wgpu(format!("the GPU clock stopped at t = {before} s")));
            }
        }
        Ok(())
    }

    /// DFSPH: how many steps (1 to `most`) a batch may take and never pass `t`: a step
    /// is at most the scene's dt, and the last lands on `t` when near.
    fn steps_before(&self, t: f64, most: u32) -> u32 {
        ((t - self.time) / self.params.dt).floor().clamp(1.0, f64::from(most)) as u32
    }

    /// Takes the positions and velocities of `state` (of as many particles) in place of
    /// its own, before any step: a solver that holds a stored state for the surface and
    /// sensor passes (a replay's; it is never stepped).
    pub fn hold(&mut self, state: &State) -> Result<(), SolverError> {
        if self.step != 0 || state.len() != self.buffers.n as usize {
            return Err(SolverError::Invalid(format!(
                "a solver of {} particles before its first step cannot hold a state of {}",
                self.buffers.n,
                state.len()
            )));
        }
        let vec4 = |v: &[[f32; 3]]| v.iter().map(|a| [a[0], a[1], a[2], 0.0]).collect::<Vec<[f32; 4]>>();
        if !state.pos.is_empty() {
            self.ctx.queue.write_buffer(&self.buffers.pos, 0, bytemuck::cast_slice(&vec4(&state.pos)));
            self.ctx.queue.write_buffer(&self.buffers.vel, 0, bytemuck::cast_slice(&vec4(&state.vel)));
        }
        Ok(())
    }

    /// The particles' read-only bind group (see [`ParticleLayout`]).
    pub fn particles(&self) -> &ParticleBinding {
        &self.binding
    }

    pub fn particle_count(&self) -> u32 {
        self.buffers.n
    }

    /// Live changes to the scene's timeline (the viewer's toggles and turn), applied
    /// from the next encoded step on.
    pub fn set_overrides(&mut self, o: Overrides) {
        self.overrides = o;
        if let Some((.., timeline)) = &self.dfsph {
            timeline.set_overrides(&self.ctx, &self.buffers, &self.params.timeline, &o);
        }
    }

    /// The timeline's values, with the overrides, at the current time.
    pub fn environment(&self) -> Environment {
        self.overrides.apply(self.params.timeline.at(self.time))
    }

    fn advance_steps(&mut self, n: u64) -> Result<(), GpuError> {
        blocking(self.advance_async(n))
    }

    /// `n` steps, each batch awaited (the browser's `?verify`; natively the same,
    /// waited for). DFSPH reads its clock back after each batch.
    pub async fn advance_async(&mut self, n: u64) -> Result<(), GpuError> {
        if self.dfsph.is_some() {
            let mut left = n;
            while left > 0 {
                let most = left.min(u64::from(BATCH)) as u32;
                let change = self.params.timeline.next_change(self.time);
                let k = change.map_or(most, |c| self.steps_before(c, most));
                self.dfsph_batch(k, change).await?;
                left -= u64::from(k);
            }
            return Ok(());
        }
        let mut left = n;
        while left > 0 {
            let k = left.min(u64::from(BATCH)) as u32;
            if self.log_used + k > health::SLOTS {
                self.drain_log_async().await?;
            }
            let mut enc =
                self.ctx.device.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("sph steps") });
            let k = self.encode_steps(&mut enc, k)?;
            self.ctx.queue.submit([enc.finish()]);
            left -= u64::from(k);
            // Bounds the queue so the per-step entries are not rewritten too far ahead.
            self.ctx.settled().await?;
        }
        Ok(())
    }

    /// One step with a timestamp around each pass: seconds per pass, in `passes()`
    /// order; `None` when the adapter has no timestamp queries.
    pub fn timed_step(&mut self) -> Result<Option<Vec<f64>>, GpuError> {
        if self.timer.is_none() {
            self.advance_steps(1)?;
            return Ok(None);
        }
        if self.log_used + 1 > health::SLOTS {
            self.drain_log()?;
        }
        let mut enc =
            self.ctx.device.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("sph timed step") });
        self.record(&mut enc, 1, true, None, self.full_rounds());
        self.ctx.queue.submit([enc.finish()]);
        self.step += 1;
        self.log_used += 1;
        if self.dfsph.is_none() {
            self.time = self.step as f64 * self.params.dt;
        }
        let Some(t) = &self.timer else {
            return Ok(None);
        };
        let raw = self.ctx.read(&t.resolve, 0, t.resolve.size())?;
        let ticks: &[u64] = bytemuck::cast_slice(&raw);
        let period = f64::from(self.ctx.queue.get_timestamp_period()) * 1e-9;
        Ok(Some(ticks.chunks(2).map(|c| c[1].saturating_sub(c[0]) as f64 * period).collect()))
    }
}

impl GpuSolver {
    /// [`Solver::diagnostics`], its readback awaited.
    pub async fn diagnostics_async(&self) -> Result<Diagnostics, GpuError> {
        let f = self.fields_async().await?;
        let v = |a: &[[f32; 3]]| -> Vec<Vec3<f32>> { a.iter().map(|&x| Vec3::from_array(x)).collect() };
        let density: &[f32] = if self.step == 0 { &[] } else { &f.density };
        Ok(Diagnostics::of(&self.params, self.time, &v(&f.pos), &v(&f.vel), density))
    }
}

impl From<GpuError> for SolverError {
    fn from(e: GpuError) -> Self {
        SolverError::Device(e.to_string())
    }
}

impl Solver for GpuSolver {
    fn advance(&mut self, n: u64) -> Result<(), SolverError> {
        Ok(self.advance_steps(n)?)
    }
    fn advance_to(&mut self, t: f64) -> Result<(), SolverError> {
        Ok(blocking(self.advance_to_async(t))?)
    }
    fn time(&self) -> f64 {
        self.time
    }
    fn steps(&self) -> u64 {
        self.step
    }
    fn state(&mut self) -> Result<State, SolverError> {
        let f = self.fields()?;
        Ok(State {
            dim: self.params.dim,
            time: self.time,
            step: self.step,
            pos: f.pos,
            vel: f.vel,
            density: f.density,
            pressure: f.pressure,
        })
    }
    fn diagnostics(&mut self) -> Result<Diagnostics, SolverError> {
        Ok(blocking(self.diagnostics_async())?)
    }
    fn health(&mut self) -> Result<Summary, SolverError> {
        // The current state into the slot outside the steps', under the gravity now.
        let env = self.environment();
        let b = &self.buffers;
        let mut entry = encase::DynamicUniformBuffer::new_with_alignment(Vec::new(), b.step_align);
        entry.write(&Step::new(&self.params, &env, false, HealthPass::NOW)).expect("growing the step entry");
        self.ctx.queue.write_buffer(&b.steps, 0, &entry.into_inner());
        let mut enc = self.ctx.device.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("health") });
        {
            let mut pass =
                enc.begin_compute_pass(&wgpu::ComputePassDescriptor { label: Some("health"), timestamp_writes: None });
            self.health.encode(&mut pass, 0);
        }
        self.ctx.queue.submit([enc.finish()]);
        Ok(self.health.read_now(&self.ctx, self.step, self.time, self.reading())?)
    }
    fn health_log(&mut self) -> Result<(Vec<Summary>, bool), SolverError> {
        if self.late.is_some() {
            self.poll(false)?;
        } else {
            self.drain_log()?;
        }
        Ok(self.pending.take())
    }
    fn set_velocities(&mut self, vel: &[[f64; 3]]) -> Result<(), SolverError> {
        if self.step != 0 || vel.len() != self.buffers.n as usize {
            return Err(SolverError::Invalid(format!(
                "initial velocities need {} values before the first step",
                self.buffers.n
            )));
        }
        // Before the first step the buffers are in id order.
        let v4: Vec<[f32; 4]> = vel.iter().map(|v| [v[0] as f32, v[1] as f32, v[2] as f32, 0.0]).collect();
        if !v4.is_empty() {
            self.ctx.queue.write_buffer(&self.buffers.vel, 0, bytemuck::cast_slice(&v4));
        }
        Ok(())
    }
    fn describe(&self) -> String {
        format!("gpu (f32, {})", self.ctx.describe())
    }
    fn report(&self) -> Vec<String> {
        self.totals.describe(self.capped)
    }
    fn params(&self) -> &Params {
        &self.params
    }
}
