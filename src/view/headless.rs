//! Without a window: the live loop runs the same controller frame by frame, then
//! writes the last frame as a PNG (docs/viewer.md, "No display").

use super::ViewError;
use super::controller::Controller;
use super::render::{Frame, Renderer};
use super::snapshot;
use super::ui::UiState;
use std::path::Path;
use std::time::{Duration, Instant};

/// What the headless loop did.
pub struct HeadlessRun {
    pub frames: u64,
    pub time: f64,
    /// Why the health check stopped the live simulation, if it did.
    pub stopped: Option<String>,
}

/// Runs `frames` frames (or, without a count, until the timeline's first central force
/// ends, so the ball has formed, or `wall` has passed), then writes `out` at `size`.
pub fn run(
    mut controller: Controller,
    frames: Option<u64>,
    wall: Duration,
    out: &Path,
    size: [u32; 2],
) -> Result<HeadlessRun, ViewError> {
    let ctx = controller.context().clone();
    let goal = controller.params().timeline.central_forces().first().map_or(1.0, |c| c.end);
    let t0 = Instant::now();
    let mut n = 0;
    loop {
        let done = match frames {
            Some(k) => n >= k,
            None => controller.time() >= goal || t0.elapsed() >= wall,
        };
        if done || controller.stopped().is_some() {
            break;
        }
        controller.advance()?;
        // No present to pace the frames: each waits for its steps.
        ctx.wait()?;
        n += 1;
    }
    if let Some(why) = controller.stopped() {
        // As `snapshot`: no picture of a state the health check refused.
        return Ok(HeadlessRun { frames: n, time: controller.time(), stopped: Some(why.to_string()) });
    }
    let ui = UiState::new(controller.params());
    let mut renderer = Renderer::new(&ctx.device, snapshot::FORMAT, controller.params());
    let frame = Frame {
        particles: controller.particles(),
        camera: &ui.camera,
        angle_deg: controller.angle_deg(),
        options: &ui.options,
        surfels: None,
        droplets: None,
        sensor: None,
    };
    let img = snapshot::capture(&ctx, &mut renderer, &frame, size)?;
    snapshot::save(&img, out)?;
    Ok(HeadlessRun { frames: n, time: controller.time(), stopped: None })
}
