//! The surface and sensor producers joined to the view: the GPU surface passes
//! (src/gpu/surface.rs) run after each frame's steps when surfels or the sensor are
//! shown, and the renderer draws their buffers in place (indirect draw, no readback).
//! A new state is extracted at most as often as its cost allows: the passes take at
//! most a [`SHARE`] of the wall time, so that the steps keep theirs (docs/viewer.md).

use super::ViewError;
use super::render::sensor::{SensorSource, SensorStyle};
use super::render::splats::SurfelSource;
use super::sensor::SensorUi;
use crate::gpu::GpuSolver;
use crate::gpu::surface::{Options, SurfacePasses};
use crate::sim::params::Params;
use crate::surface::Preset;
use crate::surface::sensor::{Quantity, SensorParams};
use web_time::Instant;

/// Sensor corners per side − 1.
pub const SENSOR_K: u32 = 100;

/// The largest share of the wall time the extraction of new states takes, by default.
pub const SHARE: f64 = 0.25;

/// How often the extraction's cost is timed again, s: timing waits for the GPU, which a
/// fast adapter extracting every frame should not do every frame.
const RETIME: f64 = 1.0;

pub struct SurfaceView {
    passes: Option<SurfacePasses>,
    /// The solver generation, whether a sensor, and the surface the passes were built for.
    built: Option<(u64, bool, Preset)>,
    /// What the passes' buffers hold: the state's version, whether surfels, the slice.
    /// A frame of the same state (paused, or a replay between states) extracts nothing.
    extracted: Option<(u64, bool, Option<SensorParams>)>,
    /// When the last extraction was submitted (or ended, when it was timed).
    last: Option<Instant>,
    /// When the extraction was last timed and what it cost, s (timed where the GPU can be
    /// waited for; in a browser every new state is extracted).
    cost: Option<(Instant, f64)>,
    /// The largest share of the wall time extraction takes (1: every new state).
    share: f64,
    sensor: Option<SensorParams>,
    lo: [f32; 3],
    hi: [f32; 3],
}

/// The producer's sensor parameters for the panel's choice.
pub fn sensor_params(style: &SensorStyle, quantity: Quantity) -> SensorParams {
    SensorParams { axis: style.axis, offset: Some(f64::from(style.offset)), k: SENSOR_K, quantity }
}

impl SurfaceView {
    pub fn new(p: &Params) -> Self {
        let (lo, hi) = p.container.bounds();
        let f = |v: [f64; 3]| v.map(|x| x as f32);
        Self {
            passes: None,
            built: None,
            extracted: None,
            last: None,
            cost: None,
            share: SHARE,
            sensor: None,
            lo: f(lo),
            hi: f(hi),
        }
    }

    /// The largest share of the wall time the extraction of new states may take, in
    /// (0, 1]: 1 extracts every new state whatever it costs.
    pub fn set_share(&mut self, share: f64) {
        self.share = share.clamp(1e-9, 1.0);
    }

    /// Encodes and submits this frame's passes after the steps: surfels only when
    /// `surfels` (marching spheres are the expensive part), of the surface `preset`; the
    /// slice when `sensor` is given. `live` is the controller's solver, its generation and
    /// the version of the state it holds (its steps; a replay's state shown): when that,
    /// the surfels and the slice are as the last frame's, nothing is extracted again.
    pub fn update(
        &mut self,
        live: Option<(&GpuSolver, u64, u64)>,
        surfels: bool,
        preset: Preset,
        sensor: Option<SensorParams>,
    ) -> Result<(), ViewError> {
        let Some((solver, generation, version)) = live else {
            self.passes = None;
            self.extracted = None;
            return Ok(());
        };
        if !surfels && sensor.is_none() {
            return Ok(());
        }
        let key = (generation, sensor.is_some(), preset);
        if self.built != Some(key) {
            let opts = Options { capacity: None, guard: 0, sensor };
            self.passes = Some(SurfacePasses::new(solver, &preset.params(), &opts)?);
            self.built = Some(key);
            self.sensor = sensor;
            self.extracted = None;
        }
        let now = (version, surfels, sensor);
        if self.extracted == Some(now) || self.too_soon(now) {
            return Ok(());
        }
        let Some(passes) = &self.passes else { return Ok(()) };
        let ctx = solver.context();
        if let Some(sp) = sensor
            && self.sensor != Some(sp)
        {
            passes.set_sensor(ctx, &sp)?;
            self.sensor = Some(sp);
        }
        let mut enc =
            ctx.device.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("frame surface") });
        passes.encode(&mut enc, solver, surfels);
        // Timed: the frame's steps first, so that the wait after the passes times them alone.
        let timed =
            crate::gpu::context::CAN_BLOCK && self.cost.is_none_or(|(at, _)| at.elapsed().as_secs_f64() >= RETIME);
        if timed {
            ctx.wait()?;
        }
        let t0 = Instant::now();
        ctx.queue.submit([enc.finish()]);
        if timed {
            ctx.wait()?;
            self.cost = Some((Instant::now(), t0.elapsed().as_secs_f64()));
        }
        self.last = Some(Instant::now());
        self.extracted = Some(now);
        Ok(())
    }

    /// Whether `now` differs from the state extracted only by its version and comes
    /// before the extraction's cost allows another: after an extraction of cost c the
    /// next waits (1/share − 1) c.
    fn too_soon(&self, now: (u64, bool, Option<SensorParams>)) -> bool {
        let same_view = self.extracted.is_some_and(|(_, s, sp)| (s, sp) == (now.1, now.2));
        let (Some(last), Some((_, cost))) = (self.last, self.cost) else { return false };
        same_view && last.elapsed().as_secs_f64() < (1.0 / self.share - 1.0) * cost
    }

    pub fn surfels(&self) -> Option<SurfelSource<'_>> {
        self.passes.as_ref().map(|p| SurfelSource { surfels: p.surfels(), indirect: p.indirect() })
    }

    /// The spray's droplets, drawn as the surfels are.
    pub fn droplets(&self) -> Option<SurfelSource<'_>> {
        self.passes.as_ref().map(|p| SurfelSource { surfels: p.droplets(), indirect: p.droplet_indirect() })
    }

    /// The slice's samples, read back (a one-off: a fit); `None`
    /// when no slice is produced.
    pub fn read_sensor(&self, ctx: &crate::gpu::Context) -> Result<Option<Vec<[f32; 4]>>, ViewError> {
        match &self.passes {
            Some(p) if p.samples().is_some() => Ok(Some(p.read_samples(ctx)?)),
            _ => Ok(None),
        }
    }

    /// Fits the sensor's range and arrows to the slice when a fit is due
    /// ([`SensorUi::wants_fit`]; one readback), before the frame draws it.
    pub fn fit_sensor(&self, ctx: &crate::gpu::Context, s: &mut SensorUi) -> Result<(), ViewError> {
        // In a browser the range stays as set (no blocking readback there).
        if !s.wants_fit() || !crate::gpu::context::CAN_BLOCK {
            return Ok(());
        }
        let Some(gap) = self.sensor(s.style).map(|src| src.arrow_gap()) else { return Ok(()) };
        if let Some(samples) = self.read_sensor(ctx)? {
            s.fit_to(&samples, gap);
        }
        Ok(())
    }

    pub fn sensor(&self, style: SensorStyle) -> Option<SensorSource<'_>> {
        let p = self.passes.as_ref()?;
        Some(SensorSource { samples: p.samples()?, k: p.k()?, lo: self.lo, hi: self.hi, style })
    }
}
