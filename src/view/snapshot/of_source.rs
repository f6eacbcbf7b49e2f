//! `sphview snapshot`'s picture of a scene or a stored run at a time (a desktop
//! command: stored runs are files on disk).

use super::{FORMAT, capture};
use crate::drive::{Source, Watch, advance_to, start_gpu};
use crate::gpu::particles::{ParticleBinding, ParticleLayout, UploadedState};
use crate::gpu::{Context, GpuSolver};
use crate::sim::solver::Solver;
use crate::view::ViewError;
use crate::view::render::{Frame, Renderer};
use crate::view::surface::{SurfaceView, sensor_params};
use crate::view::ui::UiState;
use std::sync::Arc;

/// The picture of `source` at time `at` (the state at `at` by the rule of
/// [`crate::drive::source`]: a stored run's, or the scene simulated on the GPU with its
/// health checked, progress and interruption through `watch`), drawn with the view's
/// defaults changed by `adjust`; and the time of the state drawn.
pub fn of_source(
    ctx: &Arc<Context>,
    source: &Source,
    at: f64,
    size: [u32; 2],
    watch: &mut dyn Watch,
    adjust: impl FnOnce(&mut UiState),
) -> Result<(image::RgbaImage, f64), ViewError> {
    let params = source.params();
    let mut ui = UiState::new(&params);
    adjust(&mut ui);
    let mut renderer = Renderer::new(&ctx.device, FORMAT, &params);
    let mut producer = SurfaceView::new(&params);
    let sensor = ui.sensor.on.then(|| sensor_params(&ui.sensor.style, ui.sensor.quantity));
    let extracts = ui.options.show.surfels() || sensor.is_some();
    let mut draw = |renderer: &mut Renderer,
                    particles: &ParticleBinding,
                    time: f64,
                    live: Option<&GpuSolver>|
     -> Result<(image::RgbaImage, f64), ViewError> {
        producer.update(live.map(|s| (s, 0, s.steps())), ui.options.show.surfels(), ui.options.surface, sensor)?;
        // The slice's range fitted to it, as the window's first frame of it (src/view/sensor.rs).
        producer.fit_sensor(ctx, &mut ui.sensor)?;
        let (surfels, droplets) = (producer.surfels(), producer.droplets());
        let slice = ui.sensor.on.then(|| producer.sensor(ui.sensor.style)).flatten();
        let frame = Frame {
            particles,
            camera: &ui.camera,
            angle_deg: params.timeline.at(time).angle_deg,
            options: &ui.options,
            surfels: surfels.as_ref(),
            droplets: droplets.as_ref(),
            sensor: slice.as_ref(),
        };
        Ok((capture(ctx, renderer, &frame, size)?, time))
    };
    match source {
        Source::Stored { .. } => {
            let (_, s) = source.stored_at(at, watch)?;
            if extracts {
                // The surface and sensor passes run on a solver: one holding the stored
                // state (its positions and velocities), never stepped.
                let points: Vec<[f64; 3]> = s.pos.iter().map(|q| q.map(f64::from)).collect();
                let vel: Vec<[f64; 3]> = s.vel.iter().map(|v| v.map(f64::from)).collect();
                let mut holder = GpuSolver::new(ctx.clone(), params.clone(), &points)?;
                holder.set_velocities(&vel).map_err(ViewError::sim)?;
                return draw(&mut renderer, holder.particles(), s.time, Some(&holder));
            }
            let up = UploadedState::new(&ctx.device, &ParticleLayout::new(&ctx.device), &s);
            draw(&mut renderer, up.binding(), s.time, None)
        }
        Source::Scene { .. } => {
            let mut run = start_gpu(source.live_scene(at)?, ctx)?;
            advance_to(&mut run, at, watch)?;
            draw(&mut renderer, run.solver.particles(), run.solver.time(), Some(&run.solver))
        }
    }
}
