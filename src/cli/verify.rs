//! `sphview verify`: prints the GPU-against-CPU comparison of `study::verify` and exits
//! non-zero when a stated bound is exceeded.

use super::load_scene;
use crate::gpu::Context;
use crate::study::verify::{self, Verification};
use clap::Args;
use std::path::PathBuf;
use std::sync::Arc;

#[derive(Args, Debug)]
pub struct VerifyArgs {
    /// Scene file (TOML); the built-in default scene when left out.
    pub scene: Option<PathBuf>,
    /// Steps for the drift of the integrals (1 to 10⁶).
    #[arg(long, allow_negative_numbers = true, default_value_t = 500, value_parser = super::bounds::count::<u64>(1..=1_000_000))]
    pub steps: u64,
}

pub fn verify(a: &VerifyArgs) -> anyhow::Result<()> {
    let scene = load_scene(a.scene.as_ref())?;
    let ctx = Arc::new(Context::new()?);
    outln!("scene      {}", scene.title)?;
    outln!("gpu        {}", ctx.describe())?;
    let v = verify::verify(ctx, &scene, a.steps)?;
    outln!("particles  {}", v.particles)?;
    print(&v)?;
    let failed = v.failures();
    if failed.is_empty() {
        outln!("\nall within bounds")?;
        Ok(())
    } else {
        anyhow::bail!("beyond the bounds: {}", failed.join(", "))
    }
}

fn print(v: &Verification) -> anyhow::Result<()> {
    outln!("\nafter 1 step: GPU f32 and CPU f32 against CPU f64, relative to the scale;")?;
    outln!("bound: 8 × the CPU f32's error (f32 summed in another order), at least the floor")?;
    outln!(
        "{:<10} {:<18} {:>12} {:>12} {:>12} {:>10} {:>10}",
        "pass",
        "field",
        "max abs",
        "gpu rel",
        "cpu f32 rel",
        "bound",
        "floor"
    )?;
    for r in &v.fields {
        outln!(
            "{:<10} {:<18} {:>12.3e} {:>12.3e} {:>12.3e} {:>10.2e} {:>10.0e}",
            r.pass,
            r.field,
            r.abs,
            r.rel(r.abs),
            r.rel(r.cpu32),
            r.rel(r.bound()),
            r.floor
        )?;
    }
    outln!("\nafter {} steps", v.steps)?;
    outln!("{:<28} {:>14} {:>14} {:>12} {:>10}", "integral", "gpu", "cpu", "|diff|", "bound")?;
    for r in &v.drift {
        outln!("{:<28} {:>14.6e} {:>14.6e} {:>12.3e} {:>10.2e}", r.name, r.gpu, r.cpu, r.diff(), r.bound)?;
    }
    outln!("outside container  gpu {}  cpu {}", v.outside.0, v.outside.1)?;
    Ok(())
}
