//! `sphview bench`: steps/s and particle-steps/s of each backend at each size (a 3D
//! block of water, Müller kernels, h = 2 × spacing; or a scene file scaled to each
//! size), in the same run, the GPU/CPU ratio, and per-pass GPU times from timestamp
//! queries where the adapter has them.

use crate::drive::{start_cpu, start_gpu};
use crate::gpu::{Context, GpuSolver};
use crate::scene::init;
use crate::sim::params::Params;
use crate::sim::plan::Plan;
use crate::sim::solver::Solver;
use crate::study::bench::{self, block};
use anyhow::bail;
use clap::Args;
use std::sync::Arc;
use web_time::Instant;

#[derive(Args, Debug)]
pub struct BenchArgs {
    /// Backends to time, comma-separated.
    #[arg(long, value_delimiter = ',', default_value = "cpu,gpu")]
    pub backend: Vec<super::run::Backend>,
    /// Particle counts (approximate: the block is filled on a lattice).
    #[arg(long, allow_negative_numbers = true, value_delimiter = ',', default_value = "1000,10000,100000,1000000",
          value_parser = super::bounds::count::<u64>(1..=crate::scene::MAX_PARTICLES))]
    pub sizes: Vec<u64>,
    /// Seconds of timing per backend and size (at least 2 steps are timed).
    #[arg(long, allow_negative_numbers = true, default_value_t = 2.0, value_parser = super::bounds::closed(1e-3, 3600.0))]
    pub seconds: f64,
    /// Time this scene, scaled to each size, instead of the block (a DFSPH scene's
    /// steps vary in dt: steps/s then say less than its run's simulated s per wall s).
    #[arg(long)]
    pub scene: Option<std::path::PathBuf>,
}

/// Steps per second, timing whole submissions of steps for about `seconds`.
fn time_steps(solver: &mut dyn Solver, seconds: f64) -> anyhow::Result<f64> {
    solver.advance(1)?;
    solver.diagnostics()?;
    let start = Instant::now();
    let mut steps = 0u64;
    let mut batch = 1u64;
    loop {
        solver.advance(batch)?;
        // A readback makes sure the device has finished the timed steps.
        solver.diagnostics()?;
        steps += batch;
        let t = start.elapsed().as_secs_f64();
        if t >= seconds && steps >= 2 {
            return Ok(steps as f64 / t);
        }
        let rate = steps as f64 / t.max(1e-9);
        batch = ((seconds - t).max(0.0) * rate).clamp(1.0, 1000.0) as u64;
    }
}

pub fn bench(a: &BenchArgs) -> anyhow::Result<()> {
    use super::run::Backend;
    if a.backend.is_empty() || a.sizes.is_empty() {
        bail!("--backend and --sizes need at least one value each");
    }
    let ctx = if a.backend.contains(&Backend::Gpu) { Some(Arc::new(Context::new()?)) } else { None };
    let bandwidth = match &ctx {
        Some(c) => {
            outln!("gpu: {}{}", c.describe(), if c.timestamps { "" } else { " (no timestamp queries)" })?;
            let bw = bench::copy_bandwidth(c)?;
            outln!("gpu: copy bandwidth {:.1} GB/s (one 64 MiB buffer copy, read + write)", bw / 1e9)?;
            let nominal = bench::nominal_bandwidth(&c.info.name);
            if let Some((nbw, card)) = nominal {
                outln!("gpu: nominal memory bandwidth {:.0} GB/s ({card}, from the adapter's name)", nbw / 1e9)?;
            }
            Bandwidth { copy: bw, nominal: nominal.map(|(b, _)| b) }
        }
        None => Bandwidth { copy: 0.0, nominal: None },
    };
    outln!("cpu: {} threads, f32", rayon::current_num_threads())?;
    let limit_head = if bandwidth.nominal.is_some() { "limit % (copy, nominal)" } else { "limit % (copy)" };
    let w = limit_head.len();
    outln!(
        "{:>9} {:>8} {:>10} {:>14} {:>9}  {}  per pass, ms (% of copy bandwidth): {}",
        "particles",
        "backend",
        "steps/s",
        "particle-st/s",
        "gpu/cpu",
        limit_head,
        Plan::of(&Params::new(&sized(a, 1000)?)).gpu_passes().join(" ")
    )?;
    for &size in &a.sizes {
        let scene = sized(a, size)?;
        let n = init::particle_count(&scene);
        let mut cpu_rate = None;
        for b in &a.backend {
            let (rate, limit, passes) = match (b, &ctx) {
                (Backend::Cpu, _) => {
                    let mut s = start_cpu::<f32>(&scene)?.solver;
                    (time_steps(s.as_mut(), a.seconds)?, "-".into(), String::new())
                }
                (Backend::Gpu, Some(c)) => {
                    let mut s = start_gpu(&scene, c)?.solver;
                    let rate = time_steps(s.as_mut(), a.seconds)?;
                    (rate, step_limit(&s, rate, &bandwidth)?, pass_times(&mut s, bandwidth.copy)?)
                }
                (Backend::Gpu, None) => continue,
            };
            if *b == Backend::Cpu {
                cpu_rate = Some(rate);
            }
            let ratio = match (b, cpu_rate) {
                (Backend::Gpu, Some(c)) => format!("{:.2}", rate / c),
                _ => "-".into(),
            };
            outln!(
                "{n:>9} {:>8} {rate:>10.2} {:>14.4e} {ratio:>9}  {limit:>w$}  {passes}",
                format!("{b:?}").to_lowercase(),
                rate * n as f64
            )?;
        }
    }
    Ok(())
}

/// The scene timed at about `n` particles: the block, or the scene file scaled.
fn sized(a: &BenchArgs, n: u64) -> anyhow::Result<crate::scene::Scene> {
    Ok(match &a.scene {
        None => block(n)?,
        Some(path) => crate::scene::Scene::load(path)?.with_particles(n as usize)?,
    })
}

/// The measured and, where the card is known, the nominal memory bandwidth, bytes/s.
struct Bandwidth {
    copy: f64,
    nominal: Option<f64>,
}

/// How close the whole step comes to its memory-bound limit: the step's compulsory
/// bytes over each bandwidth, divided by the measured time per step, in percent.
fn step_limit(s: &GpuSolver, rate: f64, bw: &Bandwidth) -> anyhow::Result<String> {
    let (n, cells, listed) = (u64::from(s.particle_count()), u64::from(s.cell_count()), s.neighbour_entries()?);
    let bytes = bench::step_bytes(s.gpu_passes().iter().copied(), n, cells, listed);
    let pct = |b: f64| 100.0 * bytes as f64 / b.max(1.0) * rate;
    Ok(match bw.nominal {
        Some(n) => format!("{:.1}, {:.1}", pct(bw.copy), pct(n)),
        None => format!("{:.1}", pct(bw.copy)),
    })
}

/// Mean per-pass times over a few timed steps, in ms, each with the fraction of the
/// copy bandwidth its compulsory traffic achieves, in percent.
fn pass_times(s: &mut GpuSolver, bandwidth: f64) -> anyhow::Result<String> {
    let mut sum = vec![0.0; s.gpu_passes().len()];
    let runs = 3;
    for _ in 0..runs {
        match s.timed_step()? {
            Some(t) => t.iter().zip(sum.iter_mut()).for_each(|(x, acc)| *acc += x),
            None => return Ok("(no timestamps)".into()),
        }
    }
    let (n, cells, listed) = (u64::from(s.particle_count()), u64::from(s.cell_count()), s.neighbour_entries()?);
    let cols: Vec<String> = s
        .gpu_passes()
        .iter()
        .zip(&sum)
        .map(|(&pass, t)| {
            let t = t / runs as f64;
            let frac = bench::compulsory_bytes(pass, n, cells, listed) as f64 / t.max(1e-12) / bandwidth.max(1.0);
            format!("{:.3} ({:.0}%)", 1e3 * t, 100.0 * frac)
        })
        .collect();
    Ok(cols.join(" "))
}
