//! `sphview replay`: a stored run read back and summarised state by state (the headless
//! stand-in for the viewer replaying stored states), every state put through the
//! health check of `run`. It exits non-zero, after showing the intact states, when the
//! run is damaged, was cut short (no end record), stopped early (its health check or an
//! interrupt) or holds a state that fails the health check.

use crate::drive::stored::run_scene;
use crate::io::run_file::{self, Ending, RunReader};
use crate::sim::diagnostics::Diagnostics;
use crate::sim::health::{Health, HealthError, Summary};
use crate::sim::params::Params;
use crate::sim::real::Vec3;
use anyhow::bail;
use clap::Args;
use std::path::PathBuf;

#[derive(Args, Debug)]
pub struct ReplayArgs {
    /// A stored run: its folder or its run.sphrun file.
    pub run: PathBuf,
    /// Print a line of diagnostics every this many simulated seconds (default: each
    /// state).
    #[arg(long, allow_negative_numbers = true, value_parser = super::bounds::positive)]
    pub log_every: Option<f64>,
}

pub fn replay(a: &ReplayArgs) -> anyhow::Result<()> {
    let path = run_file::locate(&a.run);
    let mut reader = RunReader::open(&path)?;
    let h = reader.header().clone();
    let scene = run_scene(&path, &h)?;
    let params = Params::new(&scene);
    let health = Health::new(&params, h.particles as usize);
    outln!("run        {}", path.display())?;
    outln!("written by sphview {}", h.program_version)?;
    outln!("scene      {}", if scene.title.is_empty() { "(untitled)" } else { &scene.title })?;
    outln!("particles  {} ({}D)", h.particles, h.dim)?;
    let mut count = 0;
    let mut next_log = 0.0;
    let mut last = None;
    // Over every state: the most particles outside and non-finite in one state, and
    // the first state that fails the health check.
    let (mut outside, mut non_finite) = (0, 0);
    let mut unhealthy: Option<(usize, HealthError)> = None;
    let damage = loop {
        match reader.next_state() {
            Ok(Some(s)) => {
                let vec = |v: &[[f32; 3]]| v.iter().map(|&x| Vec3::from_array(x)).collect::<Vec<_>>();
                let density: &[f32] = if s.step == 0 { &[] } else { &s.density };
                let d = Diagnostics::of(&params, s.time, &vec(&s.pos), &vec(&s.vel), density);
                let summary = Summary::of_state(&params, &s);
                outside = outside.max(summary.outside);
                non_finite = non_finite.max(summary.non_finite);
                if let (None, Err(e)) = (&unhealthy, health.check(&summary)) {
                    unhealthy = Some((count, e));
                }
                if s.time >= next_log - 1e-9 {
                    print_line(count, s.step, &d)?;
                    next_log = a.log_every.map_or(f64::NEG_INFINITY, |e| s.time + e);
                }
                count += 1;
                last = Some((s.step, s.time));
            }
            Ok(None) => break None,
            Err(e) => break Some(e),
        }
    };
    match last {
        Some((step, time)) => outln!(
            "states     {count}, up to t = {time:.4} s (step {step}); outside container {outside}, non-finite {non_finite} (most in one state)"
        )?,
        None => outln!("states     0")?,
    }
    if let Some(end) = reader.end() {
        outln!("end        the run {}", end.describe())?;
    }
    if let Some(e) = damage {
        bail!("{e:#} ({count} intact states before it)");
    }
    if let Some(why) = reader.cut_short() {
        bail!("{why}");
    }
    if let Some((i, e)) = unhealthy {
        bail!("state {i} fails the health check: {e}");
    }
    match reader.end().map(|e| &e.ending) {
        Some(Ending::Stopped(why)) => bail!("the run was stopped by its health check: {why}"),
        Some(Ending::Interrupted) => bail!("the run was interrupted"),
        _ => Ok(()),
    }
}

fn print_line(index: usize, step: u64, d: &Diagnostics) -> anyhow::Result<()> {
    let c = d.centre_of_mass;
    outln!(
        "state {index:6}  t {:9.4}  step {step:8}  KE {:.4e}  com [{:.4}, {:.4}, {:.4}]  compression max {:.2} %  vmax {:.3}",
        d.time,
        d.kinetic_energy,
        c[0],
        c[1],
        c[2],
        100.0 * d.max_compression,
        d.max_speed
    )
}
