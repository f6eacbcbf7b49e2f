//! `sphview study error`: error against run time over a sweep of numerical choices.

use crate::gpu::Context;
use crate::scene::Scene;
use crate::study::error::{self, ErrorStudy, Knob, Row, order, report};
use crate::study::{plot, stability};
use clap::{Args, Subcommand, ValueEnum};
use std::ops::ControlFlow;
use std::path::PathBuf;
use std::sync::Arc;

/// The study's default base scene: the shipped 2D dam break (cheap enough to sweep).
const DAM_BREAK_2D: &str = include_str!("../../scenes/dam-break-2d.toml");

#[derive(Args, Debug)]
pub struct StudyArgs {
    #[command(subcommand)]
    pub study: Study,
}

#[derive(Subcommand, Debug)]
pub enum Study {
    /// Error against wall time for dt, resolution, kernel, precision, backend and solver.
    Error(ErrorArgs),
    /// A matrix of stiff and extreme cases: what holds and what breaks, and where.
    Stability(StabilityArgs),
}

#[derive(Args, Debug)]
pub struct StabilityArgs {
    /// Folder for stability.csv, stability.md and stability.png.
    #[arg(long, default_value = "study-stability")]
    pub out: PathBuf,
    /// Also run a million particles on the GPU (a few steps).
    #[arg(long)]
    pub large: bool,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum KnobArg {
    Dt,
    Resolution,
    Kernel,
    Precision,
    Backend,
    Solver,
}

#[derive(Args, Debug)]
pub struct ErrorArgs {
    /// Base scene (default: the shipped 2D dam break).
    pub scene: Option<PathBuf>,
    /// Folder for error.csv, error.md and error.png.
    #[arg(long, default_value = "study-error")]
    pub out: PathBuf,
    /// Simulated time of every case, s.
    #[arg(long, allow_negative_numbers = true, default_value_t = 0.4, value_parser = super::bounds::positive)]
    pub until: f64,
    /// Sample times in (0, until] (1 to 1000).
    #[arg(long, allow_negative_numbers = true, default_value_t = 8, value_parser = super::bounds::count::<usize>(1..=1000))]
    pub samples: usize,
    /// Knobs to sweep, comma-separated (default: all; backend needs a GPU adapter).
    #[arg(long, value_enum, value_delimiter = ',')]
    pub knobs: Vec<KnobArg>,
    /// Time-step factors of the dt series.
    #[arg(long, allow_negative_numbers = true, value_delimiter = ',', default_value = "1,0.5,0.25", value_parser = super::bounds::closed(1e-3, 10.0))]
    pub dt_factors: Vec<f64>,
    /// Spacing factors of the resolution series (≥ 1; each spacing must divide the fluid's blocks).
    #[arg(long, allow_negative_numbers = true, value_delimiter = ',', default_value = "2,1.25,1", value_parser = super::bounds::closed(1.0, 16.0))]
    pub spacing_factors: Vec<f64>,
    /// EOS stiffness factors of the solver series' WCSPH cases (DFSPH runs at each one's density error).
    #[arg(long, allow_negative_numbers = true, value_delimiter = ',', default_value = "1,4", value_parser = super::bounds::closed(1.0, 100.0))]
    pub stiffness_factors: Vec<f64>,
}

pub fn study(a: &StudyArgs) -> anyhow::Result<()> {
    match &a.study {
        Study::Error(e) => error_study(e),
        Study::Stability(s) => stability_study(s),
    }
}

fn error_study(a: &ErrorArgs) -> anyhow::Result<()> {
    let base = match &a.scene {
        Some(p) => Scene::load(p)?,
        None => Scene::parse(DAM_BREAK_2D, "<built-in dam-break-2d.toml>")?,
    };
    let mut study = ErrorStudy::new(base, a.until);
    study.samples = a.samples;
    study.dt_factors = a.dt_factors.clone();
    study.spacing_factors = a.spacing_factors.clone();
    study.stiffness_factors = a.stiffness_factors.clone();
    if !a.knobs.is_empty() {
        study.knobs = a
            .knobs
            .iter()
            .map(|k| match k {
                KnobArg::Dt => Knob::Dt,
                KnobArg::Resolution => Knob::Resolution,
                KnobArg::Kernel => Knob::Kernel,
                KnobArg::Precision => Knob::Precision,
                KnobArg::Backend => Knob::Backend,
                KnobArg::Solver => Knob::Solver,
            })
            .collect();
    }
    let ctx = if study.knobs.contains(&Knob::Backend) {
        match Context::new() {
            Ok(c) => Some(Arc::new(c)),
            Err(e) => {
                outln!("note: {e}; the backend series is left out")?;
                study.knobs.retain(|&k| k != Knob::Backend);
                None
            }
        }
    } else {
        None
    };
    crate::io::output::create_folder(&a.out)?;
    outln!(
        "compression: the case's own mean max(ρ/ρ0 − 1, 0); against the reference: com and profile RMS in m, \
         density the difference in mean compression"
    )?;
    outln!(
        "{:<12} {:<44} {:>9} {:>9} {:>11} {:>11} {:>11} {:>11}",
        "knob",
        "case",
        "particles",
        "wall s",
        "compression",
        "com m",
        "profile m",
        "density"
    )?;
    // A failed write of a row (a closed stdout) stops the study; it is reported after.
    let mut failed_write = None;
    let rows = error::run(&study, ctx.as_ref(), &mut |r: &Row| {
        let line = outln!(
            "{:<12} {:<44} {:>9} {:>9.2} {:>11.3e} {:>11.3e} {:>11.3e} {:>11.3e}{}",
            r.knob,
            r.label,
            r.particles,
            r.wall_s,
            r.compression,
            r.com,
            r.profile,
            r.density,
            r.unstable.as_ref().map_or(String::new(), |w| format!("  unstable {w}"))
        );
        match line {
            Ok(()) => ControlFlow::Continue(()),
            Err(e) => {
                failed_write = Some(e);
                ControlFlow::Break(())
            }
        }
    })?;
    if let Some(e) = failed_write {
        return Err(e);
    }
    for (title, lines) in [
        ("observed order of convergence", report::order_lines(&order::orders(&rows))),
        ("solvers at equal density error (wcsph / dfsph)", report::solver_lines(&rows)),
    ] {
        if !lines.is_empty() {
            outln!("{title}:")?;
            for l in lines {
                outln!("  {l}")?;
            }
        }
    }
    write(&a.out, "error", error::csv(&rows), error::markdown(&rows))?;
    plot::work_precision(&rows, &study.base.title)?.save(&a.out.join("error.png"))?;
    outln!("wrote {}/error.csv, error.md, error.png", a.out.display())?;
    Ok(())
}

fn stability_study(a: &StabilityArgs) -> anyhow::Result<()> {
    let ctx = if a.large {
        match Context::new() {
            Ok(c) => Some(Arc::new(c)),
            Err(e) => {
                outln!("note: {e}; the million-particle GPU case is left out")?;
                None
            }
        }
    } else {
        None
    };
    let cases = stability::matrix(a.large, ctx.is_some())?;
    crate::io::output::create_folder(&a.out)?;
    outln!(
        "{} cases; unstable: stopped by the run's health check; nonphysical: density beyond {} ρ0 or energy growth \
         beyond {} of the available",
        cases.len(),
        stability::MAX_DENSITY_RATIO,
        stability::ENERGY_GROWTH
    )?;
    // As in the error study: a failed write of a row stops it and is reported after.
    let mut failed_write = None;
    let rows = stability::run(&cases, ctx.as_ref(), &mut |o| {
        let result = match (&o.failure, &o.nonphysical) {
            (Some((step, t, why)), _) => format!("UNSTABLE at step {step} (t = {t:.4} s): {why}"),
            (None, Some((step, t, why))) => format!("stable, nonphysical from step {step} (t = {t:.4} s): {why}"),
            (None, None) => "stable".to_string(),
        };
        let line = outln!(
            "{:<14} {:<22} {:>8} particles {:>6} steps {:>7.2} s  {result}",
            o.group,
            o.label,
            o.particles,
            o.steps,
            o.wall_s
        );
        match line {
            Ok(()) => ControlFlow::Continue(()),
            Err(e) => {
                failed_write = Some(e);
                ControlFlow::Break(())
            }
        }
    })?;
    if let Some(e) = failed_write {
        return Err(e);
    }
    write(&a.out, "stability", stability::csv(&rows), stability::markdown(&rows))?;
    plot::stability_matrix(&rows, &stability::base().title)?.save(&a.out.join("stability.png"))?;
    let stable = rows.iter().filter(|o| o.stable()).count();
    outln!("{stable} of {} stable; wrote {}/stability.csv, stability.md, stability.png", rows.len(), a.out.display())?;
    Ok(())
}

/// Writes a study's `NAME.csv` and `NAME.md` into `dir`.
fn write(dir: &std::path::Path, name: &str, csv: String, md: String) -> anyhow::Result<()> {
    for (ext, text) in [("csv", csv), ("md", md)] {
        let p = dir.join(format!("{name}.{ext}"));
        crate::io::output::write_atomic(&p, |w| w.write_all(text.as_bytes()))?;
    }
    Ok(())
}
