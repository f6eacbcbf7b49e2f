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
    let [a, b] = verify::FIELDS_NOTE;
    outln!("\n{a}\n{b}")?;
    let field = |c: &[String]| {
        format!("{:<10} {:<18} {:>12} {:>12} {:>12} {:>10} {:>10}", c[0], c[1], c[2], c[3], c[4], c[5], c[6])
    };
    outln!("{}", field(&verify::FIELD_COLUMNS.map(String::from)))?;
    for r in &v.fields {
        outln!("{}", field(&r.cells()))?;
    }
    outln!("\nafter {} steps", v.steps)?;
    let drift = |c: &[String]| format!("{:<28} {:>14} {:>14} {:>12} {:>10}", c[0], c[1], c[2], c[3], c[4]);
    outln!("{}", drift(&verify::DRIFT_COLUMNS.map(String::from)))?;
    for r in &v.drift {
        outln!("{}", drift(&r.cells()))?;
    }
    outln!("outside container  gpu {}  cpu {}", v.outside.0, v.outside.1)?;
    Ok(())
}
