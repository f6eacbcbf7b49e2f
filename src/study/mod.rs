//! Studies that run scenes and compare them with experiment or theory.

pub mod validate;

/// Why a study could not run.
#[derive(Debug, thiserror::Error)]
pub enum StudyError {
    #[error("{0}")]
    Scene(&'static str),
    #[error("the simulation diverged (a particle non-finite or outside) at t = {time:.4} s")]
    Diverged { time: f64 },
    #[error("cannot write the plot: {0}")]
    Plot(String),
}
