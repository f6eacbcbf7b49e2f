//! The command line: `sphview run`, `sphview check`.

mod check;
mod run;

use crate::scene::Scene;
use clap::{Parser, Subcommand};
use std::path::PathBuf;

#[derive(Parser, Debug)]
#[command(
    name = "sphview",
    version,
    about = "SPH fluids on the GPU and CPU: simulate, check, store"
)]
pub struct Cli {
    #[command(subcommand)]
    command: Option<Command>,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Simulate a scene headless and print a summary.
    Run(run::RunArgs),
    /// Validate a scene and print its resolved parameters, time-step limits and passes.
    Check(check::CheckArgs),
}

/// Loads the scene at `path`, or the built-in default when there is none.
pub fn load_scene(path: Option<&PathBuf>) -> anyhow::Result<Scene> {
    Ok(match path {
        Some(p) => Scene::load(p)?,
        None => Scene::builtin_default(),
    })
}

/// Runs the program; the error, if any, is printed by `main` on one line.
pub fn main() -> anyhow::Result<()> {
    let cli = Cli::parse();
    match cli.command {
        Some(Command::Run(a)) => run::run(&a),
        Some(Command::Check(a)) => check::check(&a),
        None => run::run(&run::RunArgs::default()),
    }
}
