//! Studies: what accuracy each numerical choice buys and what it costs (`error`), with
//! the scene variations they sweep (`vary`) and their plots (`plot`); the stability
//! matrix (`stability`); validation against experiment and theory (`validate`); the
//! GPU checked against the CPU reference (`verify`).

pub mod bench;
pub mod error;
pub mod plot;
pub mod stability;
pub mod validate;
pub mod vary;
pub mod verify;

use crate::gpu::{Context, GpuSolver};
use crate::sim::cpu::CpuSolver;
use crate::sim::params::Params;
use crate::sim::solver::Solver;
use std::sync::Arc;

/// Why a study could not run or write its results.
#[derive(Debug, thiserror::Error)]
pub enum StudyError {
    #[error(transparent)]
    Scene(#[from] crate::scene::SceneError),
    #[error("{case}: {message}")]
    Run { case: String, message: String },
    #[error("the GPU cases need an adapter: {0}")]
    NoGpu(String),
    #[error("cannot write {path}: {message}")]
    Write { path: String, message: String },
    #[error("{0}")]
    Invalid(String),
}

/// The solver a case runs on.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Engine {
    CpuF32,
    CpuF64,
    Gpu,
}

impl Engine {
    pub fn name(self) -> &'static str {
        match self {
            Engine::CpuF32 => "cpu f32",
            Engine::CpuF64 => "cpu f64",
            Engine::Gpu => "gpu f32",
        }
    }

    /// A solver for `params` from `points`; the GPU engine needs `ctx`.
    pub fn solver(
        self,
        params: Params,
        points: &[[f64; 3]],
        ctx: Option<&Arc<Context>>,
    ) -> Result<Box<dyn Solver>, StudyError> {
        Ok(match self {
            Engine::CpuF32 => Box::new(CpuSolver::<f32>::new(params, points)),
            Engine::CpuF64 => Box::new(CpuSolver::<f64>::new(params, points)),
            Engine::Gpu => {
                let ctx = ctx.ok_or_else(|| StudyError::NoGpu("none was opened".into()))?;
                let s = GpuSolver::new(ctx.clone(), params, points)
                    .map_err(|e| StudyError::Run { case: "gpu".into(), message: e.to_string() })?;
                Box::new(s)
            }
        })
    }
}
