//! The command line: `sphview` (the live window), `view`, `snapshot`, `run`, `check`,
//! `validate`, `replay`, `pov`, `render`, `export`, `surface`, `study`.
//!
//! Output goes through `outln!` (stdout: an error, not a panic, when stdout is closed or
//! full) and `note!` (stderr: best effort, never a panic).

/// `println!` that returns the write error (with `?`) instead of panicking.
macro_rules! outln {
    ($($arg:tt)*) => {{
        use std::io::Write as _;
        writeln!(std::io::stdout(), $($arg)*).map_err(|e| anyhow::Error::new(e).context("cannot write to stdout"))
    }};
}

/// `eprintln!` that ignores a closed or full stderr (there is nowhere left to say it).
macro_rules! note {
    ($($arg:tt)*) => {{
        use std::io::Write as _;
        let _ = writeln!(std::io::stderr(), $($arg)*);
    }};
}

mod adapters;
mod bench;
mod bounds;
mod check;
mod export;
mod formats;
pub mod interrupt;
mod pov;
mod progress;
mod render;
mod replay;
mod run;
mod snapshot;
mod study;
mod surface;
mod validate;
mod verify;
mod view;

use crate::drive::Source;
use crate::scene::Scene;
use anyhow::Context;
use clap::{Parser, Subcommand};
use std::path::PathBuf;

#[derive(Parser, Debug)]
#[command(name = "sphview", version, about = "SPH fluids on the GPU and CPU: watch live, simulate, check, store")]
pub struct Cli {
    #[command(subcommand)]
    command: Option<Command>,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Open the live viewer on a scene (simulated on the GPU) or a stored run (replayed);
    /// `sphview` alone does this for the built-in default scene.
    View(view::ViewArgs),
    /// Render the viewer's picture of a scene or stored run at a time, offscreen, to PNG.
    Snapshot(snapshot::SnapshotArgs),
    /// Simulate a scene headless and print a summary.
    Run(run::RunArgs),
    /// Validate a scene and print its resolved parameters, time-step limits and passes.
    Check(check::CheckArgs),
    /// List the GPU adapters and the one the environment (WGPU_BACKEND, WGPU_ADAPTER_NAME) picks.
    Adapters(adapters::AdaptersArgs),
    /// Compare the GPU with the CPU reference (f64): per pass after one step, integrals after N.
    Verify(verify::VerifyArgs),
    /// Validation studies: the 2D dam break against experiment, a hydrostatic tank.
    Validate(validate::ValidateArgs),
    /// Steps/s of the CPU and GPU backends at several sizes, with per-pass GPU times.
    Bench(bench::BenchArgs),
    /// Read a stored run back and print its states' diagnostics.
    Replay(replay::ReplayArgs),
    /// Write one POV-Ray scene per state of a stored run or a live simulation.
    Pov(pov::PovArgs),
    /// Render POV-Ray frames to images in parallel (resumable) and assemble a video.
    Render(render::RenderArgs),
    /// Export a stored run's states as VTK, VTU, PLY or CSV files.
    Export(export::ExportArgs),
    /// The surface of one state: surfels (CPU and GPU), a marching-cubes reference, quality and timings.
    Surface(surface::SurfaceArgs),
    /// Studies: error against run time over a sweep of numerical choices.
    Study(study::StudyArgs),
}

/// Loads the scene at `path`, or the built-in default when there is none; a stored
/// run is refused (the command needs a scene).
pub fn load_scene(path: Option<&PathBuf>) -> anyhow::Result<Scene> {
    match Source::open(path.map(PathBuf::as_path))? {
        Source::Scene { scene, .. } => Ok(scene),
        s @ Source::Stored { .. } => anyhow::bail!("{}: a stored run, not a scene file", s.name()),
    }
}

/// Runs the program; the error, if any, is printed by `main` on one line.
pub fn main() -> anyhow::Result<()> {
    // clap's own `parse` ignores a failed write of --help or --version; these report it.
    // A usage error is one line on stderr, with clap's exit status (2).
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) if e.use_stderr() => {
            note!("{}", bounds::one_line(&e.render().to_string()));
            std::process::exit(e.exit_code());
        }
        Err(e) => return e.print().context("cannot write to stdout"),
    };
    match cli.command {
        Some(Command::View(a)) => view::view(&a),
        Some(Command::Snapshot(a)) => snapshot::snapshot(&a),
        Some(Command::Run(a)) => run::run(&a),
        Some(Command::Check(a)) => check::check(&a),
        Some(Command::Adapters(a)) => adapters::adapters(&a),
        Some(Command::Verify(a)) => verify::verify(&a),
        Some(Command::Validate(a)) => validate::validate(&a),
        Some(Command::Bench(a)) => bench::bench(&a),
        Some(Command::Replay(a)) => replay::replay(&a),
        Some(Command::Pov(a)) => pov::pov(&a),
        Some(Command::Render(a)) => render::render(&a),
        Some(Command::Export(a)) => export::export(&a),
        Some(Command::Surface(a)) => surface::surface(&a),
        Some(Command::Study(a)) => study::study(&a),
        None => view::view(&view::ViewArgs::default()),
    }
}
