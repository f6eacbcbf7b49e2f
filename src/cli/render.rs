//! `sphview render`: POV-Ray frames to PNG images (in parallel, resumable), then a video.

use super::pov::{FrameArgs, write_frames};
use crate::drive::Source;
use crate::io::pov;
use crate::io::render::{self, RenderOptions};
use anyhow::bail;
use clap::Args;
use std::path::{Path, PathBuf};

#[derive(Args, Debug)]
pub struct RenderArgs {
    /// A stored run (its folder or its run.sphrun file), a scene file (TOML) to simulate
    /// live, or a folder of frame_NNNNNN.pov files written by `sphview pov`.
    pub input: PathBuf,
    /// Folder for the .pov files and images (default: the input, when it is a folder of
    /// .pov files).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Image size, WIDTHxHEIGHT.
    #[arg(long, default_value = "640x480", value_parser = parse_size)]
    pub size: (u32, u32),
    /// POV-Ray processes at once (default: one per core).
    #[arg(long, allow_negative_numbers = true, value_parser = super::bounds::count::<usize>(1..=1024))]
    pub jobs: Option<usize>,
    /// Assemble the images into this video file (H.264; .mp4, .mkv, …).
    #[arg(long)]
    pub video: Option<PathBuf>,
    /// Video frame rate (default: the stored states' own rate, 1 / (output interval · dt),
    /// over --every, so the video runs in real time; 24 for a folder
    /// of .pov files).
    #[arg(long, allow_negative_numbers = true, value_parser = super::bounds::closed(1e-3, 1000.0))]
    pub fps: Option<f64>,
    /// Render every frame again, even those whose image is current.
    #[arg(long)]
    pub force: bool,
    /// Anti-aliasing threshold (POV-Ray's +A; smaller is smoother and slower); 0 turns
    /// it off, for quick drafts; POV-Ray takes 0 to 3.
    #[arg(long, allow_negative_numbers = true, default_value_t = 0.3, value_name = "THRESHOLD", value_parser = super::bounds::closed(0.0, 3.0))]
    pub antialias: f64,
    #[command(flatten)]
    pub frames: FrameArgs,
}

fn parse_size(s: &str) -> Result<(u32, u32), String> {
    let err = || format!("expected WIDTHxHEIGHT such as 640x480, got {s:?}");
    let (w, h) = s.split_once(['x', 'X']).ok_or_else(err)?;
    let (w, h): (u32, u32) = (w.parse().map_err(|_| err())?, h.parse().map_err(|_| err())?);
    if w == 0 || h == 0 {
        return Err(err());
    }
    Ok((w, h))
}

/// The numbered .pov files already in a folder, in order; empty when there are none.
fn existing_frames(dir: &Path) -> Vec<PathBuf> {
    (0..).map(|i| pov::frame_path(dir, i)).take_while(|p| p.is_file()).collect()
}

pub fn render(a: &RenderArgs) -> anyhow::Result<()> {
    if let Some(video) = &a.video {
        render::require_tool("ffmpeg", "-version", "ffmpeg")?;
        // Before the frames are written, not after: a video that cannot be written
        // fails at once.
        if let Some(parent) = video.parent().filter(|p| !p.as_os_str().is_empty()) {
            crate::io::output::create_folder(parent)?;
        }
    }
    let pov_dir = a.input.is_dir() && !a.input.join(crate::io::run_file::FILE_NAME).exists();
    let (dir, paths, fps) = if pov_dir {
        let frames = existing_frames(&a.input);
        if frames.is_empty() {
            bail!(
                "{}: no run.sphrun and no frame_000000.pov: not a stored run nor a folder of frames",
                a.input.display()
            );
        }
        if a.out.as_ref().is_some_and(|o| o != &a.input) {
            bail!("a folder of .pov files renders in place: leave out --out");
        }
        (a.input.clone(), frames, 24.0)
    } else {
        let Some(out) = &a.out else {
            bail!("--out DIR is needed for the frames of a run or a scene");
        };
        let f = write_frames(
            &Source::open(Some(&a.input))?.allowing_unphysical(a.frames.allow_unphysical),
            out,
            &a.frames,
        )?;
        (out.clone(), f.paths, f.fps)
    };
    let fps = a.fps.unwrap_or(fps);
    let jobs = match a.jobs {
        Some(j) => j,
        None => std::thread::available_parallelism().map_or(1, |n| n.get()),
    };
    let options = RenderOptions {
        width: a.size.0,
        height: a.size.1,
        jobs,
        force: a.force,
        antialias: a.antialias,
        quiet: a.frames.quiet,
    };
    let report = render::render_frames(&paths, &options)?;
    outln!(
        "images     {} rendered, {} already current, {}x{} in {}",
        report.rendered,
        report.skipped,
        a.size.0,
        a.size.1,
        dir.display()
    )?;
    if let Some(video) = &a.video {
        render::assemble_video(&dir, paths.len(), fps, video)?;
        outln!(
            "video      {} ({} frames at {} = {fps:.6} fps)",
            video.display(),
            paths.len(),
            render::frame_rate_arg(fps)
        )?;
    }
    Ok(())
}
