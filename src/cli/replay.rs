//! `sphview replay`: a stored run read back and summarised state by state (the headless
//! stand-in for the viewer replaying stored states). A damaged run is an error, after
//! the intact states have been shown.

use super::pov::run_params;
use crate::io::run_file::{self, RunReader};
use crate::sim::diagnostics::Diagnostics;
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
    #[arg(long)]
    pub log_every: Option<f64>,
}

pub fn replay(a: &ReplayArgs) -> anyhow::Result<()> {
    let path = run_file::locate(&a.run);
    if let Some(t) = a.log_every
        && !(t.is_finite() && t > 0.0)
    {
        bail!("--log-every must be a time > 0, got {t}");
    }
    let mut reader = RunReader::open(&path)?;
    let h = reader.header().clone();
    let (scene, params) = run_params(&path, &h)?;
    println!("run        {}", path.display());
    println!("written by sphview {}", h.program_version);
    println!("scene      {}", if scene.title.is_empty() { "(untitled)" } else { &scene.title });
    println!("particles  {} ({}D)", h.particles, h.dim);
    let mut count = 0;
    let mut next_log = 0.0;
    let mut last = None;
    let damage = loop {
        match reader.next_state() {
            Ok(Some(s)) => {
                let vec = |v: &[[f32; 3]]| v.iter().map(|&x| Vec3::from_array(x)).collect::<Vec<_>>();
                let density: &[f32] = if s.step == 0 { &[] } else { &s.density };
                let d = Diagnostics::of(&params, s.time, &vec(&s.pos), &vec(&s.vel), density);
                if s.time >= next_log - 1e-9 {
                    print_line(count, s.step, &d);
                    next_log = a.log_every.map_or(f64::NEG_INFINITY, |e| s.time + e);
                }
                count += 1;
                last = Some((s.step, d));
            }
            Ok(None) => break None,
            Err(e) => break Some(e),
        }
    };
    match last {
        Some((step, d)) => println!(
            "states     {count}, up to t = {:.4} s (step {step}); outside container {}, non-finite {}",
            d.time, d.outside, d.non_finite
        ),
        None => println!("states     0"),
    }
    if let Some(e) = damage {
        bail!("{e:#} ({count} intact states before it)");
    }
    Ok(())
}

fn print_line(index: usize, step: u64, d: &Diagnostics) {
    let c = d.centre_of_mass;
    println!(
        "state {index:6}  t {:9.4}  step {step:8}  KE {:.4e}  com [{:.4}, {:.4}, {:.4}]  compression max {:.2} %  vmax {:.3}",
        d.time,
        d.kinetic_energy,
        c[0],
        c[1],
        c[2],
        100.0 * d.max_compression,
        d.max_speed
    );
}
