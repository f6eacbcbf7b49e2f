//! A stored run played back in the viewer (docs/viewer.md): its states indexed, one read
//! from the file at a time as the playback clock reaches it. Desktop only: a browser
//! has no stored runs on disk.

use super::ViewError;
use super::controller::{Controller, Playback};
use crate::drive::stored::StoredStates;
use crate::gpu::particles::{ParticleBinding, ParticleLayout, UploadedState};
use crate::gpu::{Context, GpuSolver};
use crate::scene::Scene;
use crate::sim::params::Params;
use crate::sim::state::State;
use std::sync::Arc;

struct Replay {
    ctx: Arc<Context>,
    params: Params,
    states: StoredStates,
    /// The state shown.
    index: usize,
    /// Playback time, s.
    clock: f64,
    upload: UploadedState,
    /// The state shown again, kept for the holder.
    shown: State,
    /// A solver holding the state shown, for the surface and sensor passes: made the
    /// first time they are asked for, then given each state as it is shown.
    holder: Option<GpuSolver>,
    /// The index of the state the holder holds.
    held: Option<usize>,
}

impl Controller {
    /// Stored states played back, one read from the file at a time (their run's scene
    /// gives the box and the timeline's angle).
    pub fn replay(ctx: Arc<Context>, scene: Scene, mut states: StoredStates) -> Result<Self, ViewError> {
        let first = states.read(0)?;
        let upload = UploadedState::new(&ctx.device, &ParticleLayout::new(&ctx.device), &first);
        let clock = first.time;
        let params = Params::new(&scene);
        let replay = Replay {
            ctx: ctx.clone(),
            params,
            states,
            index: 0,
            clock,
            upload,
            shown: first,
            holder: None,
            held: None,
        };
        Ok(Controller::playing(ctx, scene, Box::new(replay)))
    }
}

impl Playback for Replay {
    fn step(&mut self) {
        let e = self.states.entries();
        self.clock = e[(self.index + 1).min(e.len() - 1)].time;
    }

    fn restart(&mut self) {
        self.clock = self.states.entries()[0].time;
    }

    fn seek(&mut self, t: f64) {
        self.clock = t;
    }

    fn advance(&mut self, queue: &wgpu::Queue, dt: f64) -> Result<(), ViewError> {
        let e = self.states.entries();
        let last = e.len() - 1;
        self.clock = (self.clock + dt).clamp(e[0].time, e[last].time);
        let at = e.partition_point(|s| s.time <= self.clock + 1e-9).saturating_sub(1).min(last);
        if at != self.index {
            let state = self.states.read(at)?;
            self.index = at;
            self.upload.write(queue, &state);
            self.shown = state;
        }
        Ok(())
    }

    fn shown_index(&self) -> u64 {
        self.index as u64
    }

    fn holder(&mut self) -> Result<&GpuSolver, ViewError> {
        if self.holder.is_none() {
            let points: Vec<[f64; 3]> = self.shown.pos.iter().map(|q| q.map(f64::from)).collect();
            self.holder = Some(GpuSolver::new(self.ctx.clone(), self.params.clone(), &points)?);
        }
        let holder = self.holder.as_mut().expect("made above");
        if self.held != Some(self.index) {
            holder.hold(&self.shown).map_err(ViewError::sim)?;
            self.held = Some(self.index);
        }
        Ok(holder)
    }

    fn binding(&self) -> &ParticleBinding {
        self.upload.binding()
    }

    fn shown(&self) -> (f64, u64) {
        let s = &self.states.entries()[self.index];
        (s.time, s.step)
    }

    fn span(&self) -> [f64; 2] {
        let e = self.states.entries();
        [e[0].time, e[e.len() - 1].time]
    }

    fn clock(&self) -> f64 {
        self.clock
    }
}
