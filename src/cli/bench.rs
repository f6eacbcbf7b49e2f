//! `sphview bench`: steps/s and particle-steps/s of each backend at each size (a 3D
//! block of water, Müller kernels, h = 2 × spacing), in the same run, the GPU/CPU
//! ratio, and per-pass GPU times from timestamp queries where the adapter has them.

use crate::gpu::solver::PASSES;
use crate::gpu::{Context, GpuSolver};
use crate::scene::Scene;
use crate::sim::cpu::CpuSolver;
use crate::sim::init;
use crate::sim::params::Params;
use crate::sim::solver::Solver;
use anyhow::bail;
use clap::Args;
use std::sync::Arc;
use std::time::Instant;

#[derive(Args, Debug)]
pub struct BenchArgs {
    /// Backends to time, comma-separated.
    #[arg(long, value_delimiter = ',', default_value = "cpu,gpu")]
    pub backend: Vec<super::run::Backend>,
    /// Particle counts (approximate: the block is filled on a lattice).
    #[arg(long, value_delimiter = ',', default_value = "1000,10000,100000,1000000")]
    pub sizes: Vec<u64>,
    /// Seconds of timing per backend and size (at least 2 steps are timed).
    #[arg(long, default_value_t = 2.0)]
    pub seconds: f64,
}

/// A block of ≈ n particles of water in a unit box.
pub fn bench_scene(n: u64) -> anyhow::Result<Scene> {
    let volume = 0.9 * 0.9 * 0.4;
    let s = (volume / n.max(1) as f64).cbrt();
    let h = 2.0 * s;
    let text = format!(
        "title = \"bench {n}\"\ndimension = 3\nduration = 1.0\ndt = {dt}\nv_max = 10.0\n\
         [container]\nmin = [0.0, 0.0, 0.0]\nmax = [1.0, 1.0, 1.0]\ncorner_radius = 0.05\n\
         [fluid]\nspacing = {s}\nrest_density = 1000.0\n\
         [[fluid.block]]\nmin = [0.05, 0.05, 0.05]\nmax = [0.95, 0.95, 0.45]\n\
         [sph]\nh = {h}\nkernel = \"muller\"\neos = {{ kind = \"linear\", k = 400.0 }}\n\
         viscosity = {{ kind = \"laplacian\", mu = 0.5 }}\n\
         [wall]\nstiffness = 500000.0\ndamping_ratio = 0.2\n\
         [timeline]\ngravity = [[0.0, 9.81]]\n",
        dt = 0.2 * h / 20.0
    );
    Ok(Scene::parse(&text, "bench")?)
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
    if let Some(c) = &ctx {
        outln!("gpu: {}{}", c.describe(), if c.timestamps { "" } else { " (no timestamp queries)" })?;
    }
    outln!("cpu: {} threads, f32", rayon::current_num_threads())?;
    outln!(
        "{:>9} {:>8} {:>10} {:>14} {:>9}  per pass (ms): {}",
        "particles",
        "backend",
        "steps/s",
        "particle-st/s",
        "gpu/cpu",
        PASSES.join(" ")
    )?;
    for &size in &a.sizes {
        let scene = bench_scene(size)?;
        let params = Params::new(&scene);
        let points = init::lattice_points(&scene);
        let n = points.len();
        let mut cpu_rate = None;
        for b in &a.backend {
            let (rate, passes) = match (b, &ctx) {
                (Backend::Cpu, _) => {
                    let mut s = CpuSolver::<f32>::new(params.clone(), &points);
                    (time_steps(&mut s, a.seconds)?, String::new())
                }
                (Backend::Gpu, Some(c)) => {
                    let mut s = GpuSolver::new(c.clone(), params.clone(), &points)?;
                    let rate = time_steps(&mut s, a.seconds)?;
                    (rate, pass_times(&mut s)?)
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
                "{n:>9} {:>8} {rate:>10.2} {:>14.4e} {ratio:>9}  {passes}",
                format!("{b:?}").to_lowercase(),
                rate * n as f64
            )?;
        }
    }
    Ok(())
}

/// Mean per-pass times over a few timed steps, in ms.
fn pass_times(s: &mut GpuSolver) -> anyhow::Result<String> {
    let mut sum = [0.0; PASSES.len()];
    let runs = 3;
    for _ in 0..runs {
        match s.timed_step()? {
            Some(t) => t.iter().zip(sum.iter_mut()).for_each(|(x, acc)| *acc += x),
            None => return Ok("(no timestamps)".into()),
        }
    }
    Ok(sum.iter().map(|t| format!("{:.3}", 1e3 * t / runs as f64)).collect::<Vec<_>>().join(" "))
}
