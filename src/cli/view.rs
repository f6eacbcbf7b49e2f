//! `sphview view [SCENE|RUN_DIR]` (and `sphview` alone): the live window, or the
//! headless fallback without a display.

use super::bounds;
use super::progress::Progress;
use super::snapshot::ViewKind;
use crate::drive::Source;
use crate::gpu::Context;
use crate::scene::MAX_PARTICLES;
use crate::view::controller::Event;
use crate::view::headless;
use crate::view::launch;
use crate::view::window::{self, WindowEnd, WindowOptions};
use clap::Args;
use std::path::PathBuf;
use std::sync::Arc;
use std::time::Duration;

#[derive(Args, Debug, Default)]
pub struct ViewArgs {
    /// A scene file (simulated live) or a stored run (folder or run.sphrun, replayed);
    /// the built-in default scene when left out.
    pub source: Option<PathBuf>,
    /// Particle count (the scene scaled to it); default: the scene's own, or fewer when
    /// a short measured run says the adapter cannot play it in about ten minutes.
    #[arg(long, allow_negative_numbers = true, value_parser = bounds::count::<usize>(1..=MAX_PARTICLES))]
    pub particles: Option<usize>,
    /// Close after this many frames (window or headless); at least 1.
    #[arg(long, allow_negative_numbers = true, value_parser = bounds::count::<u64>(1..=u64::MAX))]
    pub exit_after_frames: Option<u64>,
    /// Start paused (space runs it): frames/s of drawing alone, for benchmarks.
    #[arg(long)]
    pub paused: bool,
    /// What the window shows first (the panel and the keys change it).
    #[arg(long, value_enum, default_value_t = ViewKind::Particles)]
    pub view: ViewKind,
    /// Where the headless fallback writes its picture (default sphview-headless.png).
    #[arg(long)]
    pub headless_out: Option<PathBuf>,
    /// Go on, with a warning, past a broken physics rule of the health check
    /// (docs/health.md, "Physics rules"; the scene field `allow_unphysical`).
    #[arg(long)]
    pub allow_unphysical: bool,
}

pub fn view(a: &ViewArgs) -> anyhow::Result<()> {
    let source = Source::open(a.source.as_deref())?.allowing_unphysical(a.allow_unphysical);
    if a.particles.is_some() && matches!(source, Source::Stored { .. }) {
        anyhow::bail!("--particles scales a scene; a stored run replays the particles it stored");
    }
    let title = match (&a.source, source.scene().title.as_str()) {
        (Some(p), _) => format!("sphview — {}", p.display()),
        (None, t) => format!("sphview — {t}"),
    };
    let (particles, paused) = (a.particles, a.paused);
    let out = a.headless_out.clone().unwrap_or_else(|| PathBuf::from("sphview-headless.png"));
    let make: window::MakeController = Box::new(move |ctx: Arc<Context>| {
        let (mut c, note) = launch::controller(ctx, &source, particles, &mut Progress::new(true))?;
        if paused {
            c.handle(Event::TogglePause)?;
        }
        // A closed stdout does not stop the window.
        let _ = outln!("{note}");
        Ok((c, note))
    });
    let opts = WindowOptions {
        title,
        exit_after_frames: a.exit_after_frames,
        screenshot_dir: PathBuf::from("."),
        show: a.view.show(),
    };
    let stopped = match window::run(opts, make)? {
        WindowEnd::Closed(s) => {
            outln!(
                "window closed after {} frames; from the first: {:.1} s, {:.1} frames/s, {:.0} steps/s, {:.4} simulated s \
             per wall s, {} particles",
                s.frames + 1,
                s.wall,
                s.fps(),
                s.steps as f64 / s.wall.max(1e-9),
                s.simulated / s.wall.max(1e-9),
                s.particles
            )?;
            s.stopped
        }
        WindowEnd::NoWindow(why, make) => {
            outln!("{why}: running headless, writing {}", out.display())?;
            let ctx = Arc::new(Context::new()?);
            let (controller, _) = make(ctx)?;
            let r = headless::run(controller, a.exit_after_frames, Duration::from_secs(60), &out, [1280, 720])?;
            if r.stopped.is_none() {
                outln!(
                    "wrote {} (t = {:.2} s, {} frames); for pictures and videos without a window see `sphview \
                     snapshot`, `sphview run` and `sphview render`",
                    out.display(),
                    r.time,
                    r.frames
                )?;
            }
            r.stopped
        }
    };
    match stopped {
        Some(why) => anyhow::bail!("the simulation was stopped by its health check: {why}"),
        None => Ok(()),
    }
}
