//! The one way to start and drive a run (README, "Runs and states"): every command,
//! study and the viewer go through here.
//!
//! - [`engine`]: the engines (CPU f32, CPU f64, GPU) and [`start`], which turns a scene
//!   into a ready solver — its lattice, its initial velocities, its health check armed;
//! - [`stepping`]: the health-checked loop that advances a started run by simulated
//!   time, output time to output time, stores its states into a run file and reports
//!   progress, stopping at an interrupt or at the first state that breaks the health
//!   check (docs/health.md);
//! - [`stored`]: a stored run read back, checked, streamed or indexed;
//! - [`source`]: where states come from — a scene simulated or a stored run read back,
//!   streamed — under one rule for "the state at T".

pub mod engine;
// Runs driven to their output times and stored, and stored runs read back: files on
// disk, which a browser has not (the viewer there starts its run with `engine`).
#[cfg(feature = "desktop")]
pub mod source;
#[cfg(feature = "desktop")]
pub mod stepping;
#[cfg(feature = "desktop")]
pub mod stored;

pub use engine::{Choice, Engine, Initial, Started, start, start_cpu, start_from, start_gpu};
#[cfg(feature = "desktop")]
pub use source::{SimulateWith, Source, is_stored_run};
#[cfg(feature = "desktop")]
pub use stepping::{Driven, Outputs, Quiet, Stop, Tick, Watch, advance_to, check_steps, drive};

use crate::gpu::context::GpuError;
use crate::io::IoError;
use crate::scene::SceneError;
use crate::sim::health::HealthError;
use crate::sim::solver::SolverError;
use thiserror::Error;

/// Why a run could not be started or driven; each message is one line.
#[derive(Debug, Error)]
pub enum DriveError {
    #[error(transparent)]
    Scene(#[from] SceneError),
    #[error(transparent)]
    Io(#[from] IoError),
    #[error(transparent)]
    Gpu(#[from] GpuError),
    #[error(transparent)]
    Solver(#[from] SolverError),
    /// A state broke the health check where the caller cannot go on without it.
    #[error("the simulation failed its health check: {0}")]
    Health(HealthError),
    /// Ctrl-C or SIGTERM, after the last complete state.
    #[error("interrupted at t = {time:.4} s")]
    Interrupted { time: f64 },
    /// The caller's own step in the loop failed (writing its files, printing).
    #[error(transparent)]
    Caller(Box<dyn std::error::Error + Send + Sync>),
    /// A request that does not fit the source (a time past its end, a bad count).
    #[error("{0}")]
    Invalid(String),
}
