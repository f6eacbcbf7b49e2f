//! What `sphview view` starts from: a scene (simulated live, at a particle count the
//! adapter can play) or a stored run (replayed), both opened by [`Source`].

use super::ViewError;
use super::calibrate::{self, Calibration};
use super::controller::Controller;
use crate::drive::{Source, Watch};
use crate::gpu::Context;
use crate::scene::Scene;
use crate::scene::init;
use std::sync::Arc;

/// The scene at `particles` when given, else as calibrated on `ctx`.
pub fn choose(ctx: &Arc<Context>, scene: &Scene, particles: Option<usize>) -> Result<Calibration, ViewError> {
    match particles {
        Some(n) => {
            if n == 0 {
                return Err(ViewError::Input("--particles must be ≥ 1".into()));
            }
            let s = scene.with_particles(n)?;
            let got = init::particle_count(&s);
            // Measured like the calibration, so the pacing aims at what the adapter can.
            let story = calibrate::wall_per_second(ctx, &s, calibrate::MEASURED)? * s.duration;
            let target_ratio = calibrate::target_ratio(s.duration, story);
            Ok(Calibration { note: format!("{got} particles (asked for {n})"), scene: s, particles: got, target_ratio })
        }
        None => calibrate::calibrate(ctx, scene, calibrate::STORY_BUDGET),
    }
}

/// The controller for `source`: a replay of its intact, healthy states (what is wrong
/// with the rest goes to `watch`), or a live run of the chosen scene; and the note
/// saying which.
pub fn controller(
    ctx: Arc<Context>,
    source: &Source,
    particles: Option<usize>,
    watch: &mut dyn Watch,
) -> Result<(Controller, String), ViewError> {
    match source {
        Source::Stored { header, scene, .. } => {
            if particles.is_some() {
                return Err(ViewError::Input(format!(
                    "--particles applies to a scene; {} is a stored run of {} particles",
                    source.name(),
                    header.particles
                )));
            }
            let states = source.stored_states(watch)?;
            let note = format!("replay: {} states of {} particles", states.entries().len(), header.particles);
            Ok((Controller::replay(ctx, scene.clone(), states)?, note))
        }
        Source::Scene { scene, .. } => {
            let c = choose(&ctx, scene, particles)?;
            let mut controller = Controller::new_live(ctx, c.scene)?;
            controller.set_target_ratio(c.target_ratio);
            Ok((controller, c.note))
        }
    }
}
