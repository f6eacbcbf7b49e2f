//! `sphview pov`: one POV-Ray scene per state, from a stored run or a live simulation
//! (the frames `render` draws).

use super::progress::Progress;
use crate::drive::{Choice, Engine, SimulateWith, Source};
use crate::io::manifest::Manifest;
use crate::io::pov::{self, View};
use crate::io::render::image_path;
use anyhow::bail;
use clap::Args;
use std::path::{Path, PathBuf};

#[derive(Args, Debug)]
pub struct PovArgs {
    /// A stored run (its folder or its run.sphrun file), or a scene file (TOML) to
    /// simulate live with the CPU backend (f32).
    pub input: PathBuf,
    /// Folder for the .pov files and the materials include.
    #[arg(long)]
    pub out: PathBuf,
    #[command(flatten)]
    pub frames: FrameArgs,
}

/// Which states become frames, and how they look.
#[derive(Args, Debug, Clone, Default)]
pub struct FrameArgs {
    /// Also draw each particle as a green sphere of radius 0.2 h.
    #[arg(long)]
    pub particles: bool,
    /// Use every K-th state only.
    #[arg(long, allow_negative_numbers = true, default_value_t = 1, value_name = "K", value_parser = super::bounds::count::<usize>(1..=usize::MAX as u64))]
    pub every: usize,
    /// Only the states up to this time, s (a scene: simulate until it; default: the
    /// scene's duration, or all of a stored run).
    #[arg(long, allow_negative_numbers = true, value_parser = super::bounds::time)]
    pub until: Option<f64>,
    /// No progress bar.
    #[arg(long)]
    pub quiet: bool,
    /// Go on, with a warning, past a broken physics rule of the health check
    /// (docs/health.md, "Physics rules"; the scene field `allow_unphysical`).
    #[arg(long)]
    pub allow_unphysical: bool,
}

/// The frames written, and the frame rate that plays them in real time (the states'
/// own rate, 1 / (output interval · dt), not the scene's rounded output rate).
pub struct Frames {
    pub paths: Vec<PathBuf>,
    pub fps: f64,
    /// How many of them changed (the others already held the same scene).
    pub changed: usize,
}

/// Writes `frame_NNNNNN.pov` for the chosen states, and the materials include.
pub fn write_frames(source: &Source, out: &Path, a: &FrameArgs) -> anyhow::Result<Frames> {
    crate::io::output::create_folder(out)?;
    pov::write_materials(out)?;
    let mut paths = Vec::new();
    let mut changed = 0;
    let mut fps = 0.0;
    let mut view: Option<View> = None;
    // A scene is simulated on the CPU in f32: the frames are the same on every machine.
    let sim = SimulateWith { choice: Choice::Only(Engine::CpuF32), gpu: None };
    let made = source.states(a.every, a.until, sim, &mut Progress::interruptible(a.quiet), |i, params, s| {
        let view = view.get_or_insert_with(|| View::new(params));
        fps = params.stored_rate() / a.every as f64;
        let angle = params.timeline.at(s.time).angle_deg;
        let path = pov::frame_path(out, i);
        let caption = format!("sphview {}: frame {i} (state {})", env!("CARGO_PKG_VERSION"), i * a.every);
        if pov::write_frame_file(&path, view, s, angle, a.particles, &caption)? {
            changed += 1;
        }
        paths.push(path);
        Ok(())
    });
    let mut manifest = Manifest::load(out)?;
    // Frames cut short (Ctrl-C, a failed write) are still listed, so a later set or
    // run into the folder removes them.
    if let Err(e) = made {
        paths.iter().for_each(|p| manifest.add(p, false));
        manifest.save()?;
        return Err(e.into());
    }
    if paths.is_empty() {
        bail!("no states to write frames of");
    }
    // The frames and images of an earlier, longer set are not these frames' (`render`
    // of the folder would take them for more); those of these frames are kept to resume.
    let ours: Vec<PathBuf> = paths.iter().flat_map(|p| [p.clone(), image_path(p)]).collect();
    let is_frame = |name: &str| name.starts_with("frame_") && (name.ends_with(".pov") || name.ends_with(".png"));
    let removed = manifest.remove_except(&ours, &is_frame)?;
    if removed > 0 {
        note!("note: removed {removed} frames and images an earlier sphview run wrote into {}", out.display());
    }
    ours.iter().for_each(|p| manifest.add(p, false));
    manifest.save()?;
    Ok(Frames { paths, fps, changed })
}

pub fn pov(a: &PovArgs) -> anyhow::Result<()> {
    let frames =
        write_frames(&Source::open(Some(&a.input))?.allowing_unphysical(a.frames.allow_unphysical), &a.out, &a.frames)?;
    outln!(
        "frames     {} in {} ({} new or changed, {:.6} fps)",
        frames.paths.len(),
        a.out.display(),
        frames.changed,
        frames.fps
    )?;
    Ok(())
}
