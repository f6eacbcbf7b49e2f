//! Choosing a particle count the adapter can play: a short measured run of the scene
//! (and of a coarse copy when the full one is too slow) gives its wall seconds per
//! simulated second, times the coarsening factor s is fitted as a + b·N (steps are s
//! times longer in a copy coarsened by s), and the largest count whose
//! whole story fits the budget is kept (docs/viewer.md, "Watchable on every machine").

use super::ViewError;
use crate::drive::start_gpu;
use crate::gpu::Context;
use crate::gpu::context::blocking;
use crate::scene::Scene;
use crate::scene::init;
use crate::sim::solver::Solver;
use std::sync::Arc;
use web_time::Instant;

/// Wall seconds of simulation the whole scene may take: ten minutes, less a share for
/// drawing the frames.
pub const STORY_BUDGET: f64 = 300.0;
/// Wall seconds the whole scene should play in.
pub const STORY_WALL: f64 = 540.0;
/// Fewer particles than this no longer show a fluid.
pub const MIN_PARTICLES: usize = 400;

/// The scene chosen, and why.
#[derive(Clone, Debug)]
pub struct Calibration {
    pub scene: Scene,
    pub particles: usize,
    /// One line for stdout and the HUD.
    pub note: String,
    /// Simulated seconds per wall second to aim at: real time when the adapter can,
    /// else enough for the whole scene in [`STORY_WALL`] (or what it can).
    pub target_ratio: f64,
}

/// The pacing target for a scene whose simulation alone takes `story` wall seconds.
pub fn target_ratio(duration: f64, story: f64) -> f64 {
    (0.8 * duration / story.max(1e-9)).max(duration / STORY_WALL).min(1.0)
}

/// Steps run before a measurement, and measured (here and in the page's, docs/web.md).
pub const WARM_UP: u64 = 2;
pub const MEASURED: u64 = 8;

/// Wall seconds per simulated second of `scene` on `ctx`, over `steps` steps after
/// [`WARM_UP`]: measured on the time the solver reports, so a solver whose step varies
/// is measured right.
pub fn wall_per_second(ctx: &Arc<Context>, scene: &Scene, steps: u64) -> Result<f64, ViewError> {
    blocking(wall_per_second_async(ctx, scene, steps))
}

/// [`wall_per_second`] with each batch awaited (the page's calibration, docs/web.md).
pub async fn wall_per_second_async(ctx: &Arc<Context>, scene: &Scene, steps: u64) -> Result<f64, ViewError> {
    let mut s = start_gpu(scene, ctx)?.solver;
    s.advance_async(WARM_UP).await?;
    let (t0, time0) = (Instant::now(), s.time());
    s.advance_async(steps.max(1)).await?;
    Ok(t0.elapsed().as_secs_f64() / (s.time() - time0))
}

/// The scene as given when it fits the budget, else scaled down (never below
/// [`MIN_PARTICLES`]).
pub fn calibrate(ctx: &Arc<Context>, scene: &Scene, budget: f64) -> Result<Calibration, ViewError> {
    let w_full = wall_per_second(ctx, scene, MEASURED)?;
    choose(scene, budget, w_full, |small| wall_per_second(ctx, small, MEASURED))
}

/// The rule of [`calibrate`] on measurements: `w_full` wall seconds per simulated second
/// of the scene, and `measure` of a smaller copy when the scene does not fit.
pub fn choose(
    scene: &Scene,
    budget: f64,
    w_full: f64,
    measure: impl FnOnce(&Scene) -> Result<f64, ViewError>,
) -> Result<Calibration, ViewError> {
    let n_full = init::particle_count(scene);
    let story = |wall_per_s: f64| wall_per_s * scene.duration;
    if plays_as_is(scene, budget, w_full) {
        let note = format!(
            "{n_full} particles: {:.3} simulated s per wall s measured, the {} s scene plays in about {:.0} s",
            1.0 / w_full,
            scene.duration,
            story(w_full)
        );
        let target_ratio = target_ratio(scene.duration, story(w_full));
        return Ok(Calibration { scene: scene.clone(), particles: n_full, note, target_ratio });
    }
    let small = smaller(scene)?;
    let n_small = init::particle_count(&small);
    // A copy coarsened by s takes steps s times as long (dt × s), so a simulated second
    // costs (a + b·N)/s: the fit is on wall seconds per simulated second times s.
    let s_small = small.fluid.spacing / scene.fluid.spacing;
    let (c_full, c_small) = (w_full, measure(&small)? * s_small);
    let b = ((c_full - c_small) / (n_full as f64 - n_small as f64)).max(0.0);
    let a = (c_small - b * n_small as f64).max(0.0);
    let dim = f64::from(scene.dimension);
    let scale = |n: f64| (n_full as f64 / n).powf(1.0 / dim);
    let fits = |n: f64| story((a + b * n) / scale(n)) <= budget;
    let mut n = n_full as f64;
    while n > MIN_PARTICLES as f64 && !fits(n) {
        n *= 0.9;
    }
    let chosen = scene.with_particles((n as usize).max(MIN_PARTICLES))?;
    let particles = init::particle_count(&chosen);
    let predicted = story((a + b * particles as f64) / scale(particles as f64));
    let note = format!(
        "slow adapter ({:.3} simulated s per wall s at {n_full} particles): {particles} particles (about \
         {predicted:.0} s of simulation for the {} s scene); --particles N overrides",
        1.0 / w_full,
        scene.duration
    );
    Ok(Calibration { scene: chosen, particles, note, target_ratio: target_ratio(scene.duration, predicted) })
}

/// Whether the scene is kept as it is (it fits the budget, or is as small as allowed).
pub fn plays_as_is(scene: &Scene, budget: f64, w_full: f64) -> bool {
    w_full * scene.duration <= budget || init::particle_count(scene) <= MIN_PARTICLES
}

/// The smaller copy measured when a scene does not fit: 1/16 of its particles.
pub fn smaller(scene: &Scene) -> Result<Scene, ViewError> {
    Ok(scene.with_particles((init::particle_count(scene) / 16).max(MIN_PARTICLES))?)
}
