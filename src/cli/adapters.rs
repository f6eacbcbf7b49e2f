//! `sphview adapters`: the adapters wgpu sees, and the one the environment picks.

use crate::gpu::{Context, context};
use clap::Args;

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
