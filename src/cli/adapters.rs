//! `sphview adapters`: the adapters wgpu sees, and the one the environment picks; and
//! opening the GPU backend for the other commands.

use super::run::Backend;
use crate::gpu::{Context, GpuSolver, context};
use crate::sim::params::Params;
use clap::Args;
use std::sync::Arc;

#[derive(Args, Debug)]
pub struct AdaptersArgs {}

pub fn adapters(_: &AdaptersArgs) -> anyhow::Result<()> {
    let all = context::adapters();
    if all.is_empty() {
        outln!("no adapters")?;
    }
    for a in &all {
        outln!("{} ({:?}, {:?}, driver {} {})", a.name, a.backend, a.device_type, a.driver, a.driver_info)?;
    }
    let chosen = Context::new()?;
    outln!("chosen: {}", chosen.describe())?;
    Ok(())
}

/// The GPU solver for `run`: required with `--backend gpu`; by default tried first,
/// and when there is no adapter, the environment names none, or the scene does not fit
/// the device (or f64 is asked for), `None` with a note, so the CPU backend runs
/// instead.
pub fn gpu_for_run(
    backend: Option<Backend>,
    f64_precision: bool,
    params: &Params,
    points: &[[f64; 3]],
) -> anyhow::Result<Option<GpuSolver>> {
    match backend {
        Some(Backend::Cpu) => Ok(None),
        Some(Backend::Gpu) if f64_precision => anyhow::bail!("the GPU backend computes in f32 only"),
        Some(Backend::Gpu) => Ok(Some(GpuSolver::new(Arc::new(Context::new()?), params.clone(), points)?)),
        None if f64_precision => Ok(None),
        None => match Context::new()
            .map_err(anyhow::Error::from)
            .and_then(|ctx| Ok(GpuSolver::new(Arc::new(ctx), params.clone(), points)?))
        {
            Ok(g) => Ok(Some(g)),
            Err(e) => {
                note!("note: running on the CPU: {e:#}");
                Ok(None)
            }
        },
    }
}
