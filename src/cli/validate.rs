//! `sphview validate`: the validation studies (src/study/validate.rs) — the 2D dam
//! break against Martin & Moyce and Koshizuka & Oka, and the hydrostatic tank.

use crate::scene::Scene;
use crate::study::plot;
use crate::study::validate::{self, DAM_BREAK_SCENE, TANK_SCENE};
use clap::Args;
use std::path::PathBuf;

#[derive(Args, Debug)]
pub struct ValidateArgs {
    /// Dam-break scene (default: the shipped scenes/validation-dam-break-2d.toml).
    #[arg(long)]
    pub dam_break: Option<PathBuf>,
    /// Hydrostatic tank scene (default: the shipped scenes/validation-tank-2d.toml).
    #[arg(long)]
    pub tank: Option<PathBuf>,
    /// Write a PNG plot of the front against the data here (none unless asked: a
    /// default name would replace a file of that name in the working directory).
    #[arg(long)]
    pub plot: Option<PathBuf>,
    /// Run until this T = t √(2g/a).
    #[arg(long, allow_negative_numbers = true, default_value_t = 3.0, value_parser = super::bounds::positive)]
    pub until: f64,
}

fn scene(path: Option<&PathBuf>, builtin: &str, name: &str) -> anyhow::Result<Scene> {
    Ok(match path {
        Some(p) => Scene::load(p)?,
        None => Scene::parse(builtin, name)?,
    })
}

pub fn validate(a: &ValidateArgs) -> anyhow::Result<()> {
    // Both scenes read before either runs: a bad tank file fails at once.
    let dam = scene(a.dam_break.as_ref(), DAM_BREAK_SCENE, "<built-in validation-dam-break-2d.toml>")?;
    let tank = scene(a.tank.as_ref(), TANK_SCENE, "<built-in validation-tank-2d.toml>")?;
    let r = validate::dam_break(&dam, a.until, 20)?;
    outln!("dam break  {} ({} particles, a = {} m)", dam.title, r.particles, r.a)?;
    outln!("{:>8} {:>8} {:>12}", "T", "Z", "ΔE/E0")?;
    for s in r.samples.iter().step_by(5) {
        outln!("{:>8.3} {:>8.3} {:>12.3e}", s.t, s.z, s.energy_gain)?;
    }
    outln!("front RMS error for T ≤ {:.3} (units of a):", r.compared_to)?;
    outln!("  Martin & Moyce (1952)    {:.3}", r.rms_martin_moyce)?;
    outln!("  Koshizuka & Oka (1996)   {:.3}", r.rms_koshizuka_oka)?;
    outln!("largest energy gain (KE + PE − E0)/E0  {:.3e}", r.max_energy_gain)?;
    if let Some(path) = &a.plot {
        plot::dam_break_front(&r, &dam.title)?.save(path)?;
        outln!(
            "plot       {} (blue: simulation, red circles: Martin & Moyce, black triangles: Koshizuka & Oka)",
            path.display()
        )?;
    }
    let window = 0.2 * tank.duration;
    let t = validate::tank(&tank, tank.duration - window, window)?;
    outln!(
        "\ntank       {} ({} particles, {} s, averaged over the last {window:.2} s)",
        tank.title,
        t.particles,
        tank.duration
    )?;
    outln!(
        "height     initial {:.4} m, settled {:.4} m ({:+.2} %)",
        t.initial_height,
        t.settled_height,
        100.0 * (t.settled_height / t.initial_height - 1.0)
    )?;
    outln!(
        "floor      bottom layer's pressure {:.1} Pa against ρ0 g H = {:.1} Pa ({:+.2} %), against ρ0 g (H − y) at the layer {:.1} Pa ({:+.2} %)",
        t.floor_pressure,
        t.floor_pressure_expected,
        100.0 * (t.floor_pressure / t.floor_pressure_expected - 1.0),
        t.layer_pressure_expected,
        100.0 * (t.floor_pressure / t.layer_pressure_expected - 1.0)
    )?;
    outln!("interior   RMS of p − ρ0 g (H − y): {:.2} % of ρ0 g H", 100.0 * t.interior_pressure_rms)?;
    outln!("compression  mean {:.3} %, max {:.3} %", 100.0 * t.mean_compression, 100.0 * t.max_compression)?;
    Ok(())
}
