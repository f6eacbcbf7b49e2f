//! Rendering POV-Ray frames to PNG images in parallel, and assembling them into a video.
//!
//! Each `frame_NNNNNN.pov` renders to `frame_NNNNNN.png` beside it, through a temporary
//! `.frame_NNNNNN.partial.png` put into place (by the rule of `output`) when POV-Ray has
//! finished, so an image that exists is complete. A frame whose image exists, is not
//! older than its .pov file and has the requested size is skipped: a render that was
//! interrupted resumes where it stopped.

use crate::io::{IoError, os, output};
use indicatif::{ProgressBar, ProgressStyle};
use rayon::prelude::*;
use std::io::Read;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::atomic::{AtomicUsize, Ordering};

/// Results of this module.
type Result<T, E = IoError> = std::result::Result<T, E>;

/// How to render.
#[derive(Clone, Debug)]
pub struct RenderOptions {
    pub width: u32,
    pub height: u32,
    /// POV-Ray processes at once.
    pub jobs: usize,
    /// Render every frame, even those whose image is current.
    pub force: bool,
    /// POV-Ray's adaptive anti-aliasing threshold (`+A`); 0 turns it off.
    pub antialias: f64,
    /// No progress bar.
    pub quiet: bool,
}

/// What a render did.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct RenderReport {
    pub rendered: usize,
    pub skipped: usize,
}

/// The image a frame renders to.
pub fn image_path(pov: &Path) -> PathBuf {
    pov.with_extension("png")
}

fn partial_path(pov: &Path) -> PathBuf {
    let stem = pov.file_stem().unwrap_or_default().to_string_lossy();
    pov.with_file_name(format!(".{stem}.partial.png"))
}

/// Fails with the Debian package to install when `program` cannot be run; `probe` is an
/// argument that makes it print its version and exit.
pub fn require_tool(program: &str, probe: &str, package: &str) -> Result<()> {
    match Command::new(program).arg(probe).output() {
        Ok(_) => Ok(()),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
            Err(IoError::Tool(format!("{program} is not installed (on Debian or Ubuntu: apt-get install {package})")))
        }
        Err(e) => Err(IoError::Tool(format!("cannot run {program}: {e}"))),
    }
}

/// Whether the frame's image is complete, current and of the requested size.
fn is_current(pov: &Path, width: u32, height: u32) -> bool {
    let png = image_path(pov);
    // Only a regular file is read: a FIFO there would block.
    let modified = |p: &Path| std::fs::metadata(p).ok().filter(|m| m.is_file()).and_then(|m| m.modified().ok());
    let (Some(img), Some(src)) = (modified(&png), modified(pov)) else {
        return false;
    };
    img >= src && png_size(&png) == Some((width, height))
}

/// Width and height from a PNG's IHDR chunk.
fn png_size(path: &Path) -> Option<(u32, u32)> {
    let mut head = [0u8; 24];
    std::fs::File::open(path).ok()?.read_exact(&mut head).ok()?;
    if &head[..8] != b"\x89PNG\r\n\x1a\n" || &head[12..16] != b"IHDR" {
        return None;
    }
    let be = |o: usize| u32::from_be_bytes(head[o..o + 4].try_into().expect("4 bytes"));
    Some((be(16), be(20)))
}

/// Renders the frames (each a .pov path) that are not current.
pub fn render_frames(frames: &[PathBuf], o: &RenderOptions) -> Result<RenderReport> {
    if o.width == 0 || o.height == 0 {
        return Err(IoError::Invalid("the image size must be at least 1×1".into()));
    }
    if !(o.antialias.is_finite() && o.antialias >= 0.0) {
        return Err(IoError::Invalid(format!("the anti-aliasing threshold must be ≥ 0, got {}", o.antialias)));
    }
    let todo: Vec<&PathBuf> = frames.iter().filter(|p| o.force || !is_current(p, o.width, o.height)).collect();
    let skipped = frames.len() - todo.len();
    if todo.is_empty() {
        return Ok(RenderReport { rendered: 0, skipped });
    }
    require_tool("povray", "--version", "povray")?;
    let jobs = o.jobs.max(1);
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    let threads = (cores / jobs).max(1);
    let bar = if o.quiet { ProgressBar::hidden() } else { ProgressBar::new(todo.len() as u64) };
    bar.set_style(
        ProgressStyle::with_template(
            "{bar:40} {pos}/{len} frames  {elapsed_precise} elapsed  eta {eta_precise}  {msg}",
        )
        .expect("a valid progress template"),
    );
    if skipped > 0 {
        bar.set_message(format!("({skipped} already rendered)"));
    }
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(jobs)
        .build()
        .map_err(|e| IoError::Tool(format!("cannot start render threads: {e}")))?;
    let done = AtomicUsize::new(0);
    pool.install(|| {
        todo.par_iter().try_for_each(|pov| {
            render_one(pov, o, threads)?;
            done.fetch_add(1, Ordering::Relaxed);
            bar.inc(1);
            Ok::<(), IoError>(())
        })
    })?;
    bar.finish_and_clear();
    Ok(RenderReport { rendered: done.into_inner(), skipped })
}

fn render_one(pov: &Path, o: &RenderOptions, threads: usize) -> Result<()> {
    let dir = folder_of(pov);
    let no_name = || IoError::Invalid(format!("{}: a frame path needs a file name", pov.display()));
    let name = pov.file_name().ok_or_else(no_name)?;
    let partial = partial_path(pov);
    let partial_name = partial.file_name().ok_or_else(no_name)?;
    // Named bare: POV-Ray runs in the frame's folder, where its includes are and where
    // its file security lets it write.
    let out = Command::new("povray")
        .current_dir(dir)
        .arg(format!("+I{}", name.to_string_lossy()))
        .arg(format!("+O{}", partial_name.to_string_lossy()))
        .arg(format!("+W{}", o.width))
        .arg(format!("+H{}", o.height))
        .args(["+FN", "-D", "-V", "-GA"])
        .arg(if o.antialias > 0.0 { format!("+A{}", o.antialias) } else { "-A".into() })
        .arg(format!("+WT{threads}"))
        .output()
        .map_err(os("run", "povray"))?;
    if !out.status.success() || png_size(&partial) != Some((o.width, o.height)) {
        let _ = std::fs::remove_file(&partial);
        let err = String::from_utf8_lossy(&out.stderr);
        let why = err
            .lines()
            .map(str::trim)
            .filter(|l| !l.is_empty() && !l.contains("povray.conf"))
            .find(|l| l.contains("Error"))
            .or_else(|| err.lines().rev().map(str::trim).find(|l| !l.is_empty()))
            .unwrap_or("no message");
        return Err(IoError::Tool(format!("povray failed on {}: {why}", pov.display())));
    }
    output::put(&partial, &image_path(pov))
}

fn folder_of(path: &Path) -> &Path {
    path.parent().filter(|d| !d.as_os_str().is_empty()).unwrap_or(Path::new("."))
}

/// A frame rate as ffmpeg's rational `NUM/DEN`: the closest fraction with a
/// denominator up to 100 000 (continued fractions), so that e.g. 1/(60 · 0.0007 s) =
/// 500/21 fps is passed exactly and the video keeps real time over its whole length.
pub fn frame_rate_arg(fps: f64) -> String {
    let (mut h0, mut h1, mut k0, mut k1) = (0u64, 1u64, 1u64, 0u64);
    let mut x = fps;
    for _ in 0..64 {
        let a = x.floor();
        if !(a.is_finite() && a < 1e12) {
            break;
        }
        let a = a as u64;
        let (h, k) = (a * h1 + h0, a * k1 + k0);
        if k > 100_000 {
            break;
        }
        (h0, h1, k0, k1) = (h1, h, k1, k);
        let frac = x - a as f64;
        if frac < 1e-9 || (h1 as f64 / k1 as f64 - fps).abs() <= 1e-12 * fps {
            break;
        }
        x = 1.0 / frac;
    }
    if h1 == 0 || k1 == 0 { format!("{fps}") } else { format!("{h1}/{k1}") }
}

/// Assembles `dir/frame_%06d.png` (frames 0 .. count) into a video at `fps` with ffmpeg
/// (H.264 in the container the extension of `out` names), written by the rule of
/// [`output`].
pub fn assemble_video(dir: &Path, count: usize, fps: f64, out: &Path) -> Result<()> {
    if count == 0 {
        return Err(IoError::Invalid("no frames to make a video of".into()));
    }
    if !(fps.is_finite() && fps > 0.0) {
        return Err(IoError::Invalid(format!("the video frame rate must be > 0, got {fps}")));
    }
    require_tool("ffmpeg", "-version", "ffmpeg")?;
    let ext = out.extension().map(|e| e.to_string_lossy().into_owned()).unwrap_or_else(|| "mp4".into());
    // In the frames' folder (ours), not beside `out`, which may be a device's.
    let partial = dir.join(format!(".video.partial.{ext}"));
    let result = Command::new("ffmpeg")
        .args(["-y", "-loglevel", "error", "-framerate"])
        .arg(frame_rate_arg(fps))
        .arg("-i")
        .arg(dir.join("frame_%06d.png"))
        .arg("-frames:v")
        .arg(count.to_string())
        .args(["-vf", "pad=ceil(iw/2)*2:ceil(ih/2)*2", "-c:v", "libx264", "-pix_fmt", "yuv420p", "-r"])
        .arg(frame_rate_arg(fps))
        .arg(&partial)
        .output()
        .map_err(os("run", "ffmpeg"))?;
    if !result.status.success() {
        let _ = std::fs::remove_file(&partial);
        let err = String::from_utf8_lossy(&result.stderr);
        let why = err.lines().map(str::trim).find(|l| !l.is_empty());
        return Err(IoError::Tool(format!(
            "ffmpeg failed to write {}: {}",
            out.display(),
            why.unwrap_or("no message")
        )));
    }
    output::put(&partial, out)
}
