//! `sphview verify`: the CPU reference (f64) and the GPU (f32) side by side: per pass
//! and field after one step, then the drift of the integrals after N steps. Exits
//! non-zero when a stated bound is exceeded.

use super::load_scene;
use crate::gpu::{Context, GpuSolver};
use crate::sim::cpu::CpuSolver;
use crate::sim::diagnostics::Diagnostics;
use crate::sim::init;
use crate::sim::params::Params;
use crate::sim::solver::Solver;
use clap::Args;
use std::path::PathBuf;
use std::sync::Arc;

#[derive(Args, Debug)]
pub struct VerifyArgs {
    /// Scene file (TOML); the built-in default scene when left out.
    pub scene: Option<PathBuf>,
    /// Steps for the drift of the integrals.
    #[arg(long, default_value_t = 500)]
    pub steps: u64,
}

/// One compared field: max abs error, the scale it is relative to, and the bound on
/// their ratio.
struct Row {
    pass: &'static str,
    field: &'static str,
    abs: f64,
    scale: f64,
    bound: f64,
}

fn vec_err(a: &[[f32; 3]], b: &[[f64; 3]]) -> (f64, f64) {
    let norm = |v: [f64; 3]| (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
    a.iter().zip(b).fold((0.0, 0.0), |(e, s), (x, y)| {
        let d = [x[0] as f64 - y[0], x[1] as f64 - y[1], x[2] as f64 - y[2]];
        (f64::max(e, norm(d)), f64::max(s, norm(*y)))
    })
}

fn scalar_err(a: &[f32], b: &[f64]) -> (f64, f64) {
    a.iter().zip(b).fold((0.0, 0.0), |(e, s), (x, y)| (f64::max(e, (*x as f64 - y).abs()), f64::max(s, y.abs())))
}

/// The CPU's fields of the last step by id: pos, vel, density, pressure, accel.
type CpuFields = (Vec<[f64; 3]>, Vec<[f64; 3]>, Vec<f64>, Vec<f64>, Vec<[f64; 3]>);

fn cpu_fields(cpu: &CpuSolver<f64>) -> CpuFields {
    let p = &cpu.particles;
    let n = p.pos.len();
    let mut f: CpuFields = (vec![[0.0; 3]; n], vec![[0.0; 3]; n], vec![0.0; n], vec![0.0; n], vec![[0.0; 3]; n]);
    for (i, &id) in p.id.iter().enumerate() {
        let k = id as usize;
        f.0[k] = p.pos[i].to_f64();
        f.1[k] = p.vel[i].to_f64();
        f.2[k] = p.density[i];
        f.3[k] = p.pressure[i];
        f.4[k] = p.accel[i].to_f64();
    }
    f
}

pub fn verify(a: &VerifyArgs) -> anyhow::Result<()> {
    let scene = load_scene(a.scene.as_ref())?;
    let params = Params::new(&scene);
    let points = init::lattice_points(&scene);
    let ctx = Arc::new(Context::new()?);
    println!("scene      {}", scene.title);
    println!("particles  {}", points.len());
    println!("gpu        {}", ctx.describe());
    let mut gpu = GpuSolver::new(ctx, params.clone(), &points)?;
    let mut cpu = CpuSolver::<f64>::new(params.clone(), &points);
    gpu.advance(1)?;
    cpu.step();
    let g = gpu.fields()?;
    let c = cpu_fields(&cpu);
    let box_size = params.container.half.to_f64().iter().fold(0.0, |m: f64, h| m.max(2.0 * h));
    let (e_rho, _) = scalar_err(&g.density, &c.2);
    let (e_p, s_p) = scalar_err(&g.pressure, &c.3);
    // A fluid near rest has |p| ≈ 0 (and clamped); then the pressure of 1 % compression
    // (c² ρ0 / 100) is the scale.
    let s_p = s_p.max(0.01 * params.speed_of_sound.powi(2) * params.rest_density);
    let (e_a, s_a) = vec_err(&g.accel, &c.4);
    let (e_v, s_v) = vec_err(&g.vel, &c.1);
    let (e_x, _) = vec_err(&g.pos, &c.0);
    // Bounds: see tests/gpu_parity.rs for why (f32 rounding over the neighbour sums).
    let rows = [
        Row { pass: "density", field: "density / ρ0", abs: e_rho, scale: params.rest_density, bound: 1e-5 },
        Row { pass: "density", field: "pressure / p scale", abs: e_p, scale: s_p, bound: 1e-3 },
        Row { pass: "forces", field: "accel / max|a|", abs: e_a, scale: s_a, bound: 1e-3 },
        Row { pass: "integrate", field: "vel / max|v|", abs: e_v, scale: s_v, bound: 1e-4 },
        Row { pass: "integrate", field: "pos / box size", abs: e_x, scale: box_size, bound: 1e-6 },
    ];
    let mut failed = Vec::new();
    println!("\nafter 1 step (GPU f32 vs CPU f64)");
    println!("{:<10} {:<18} {:>12} {:>12} {:>10}", "pass", "field", "max abs", "relative", "bound");
    for r in &rows {
        let rel = if r.scale > 0.0 { r.abs / r.scale } else { r.abs };
        println!("{:<10} {:<18} {:>12.3e} {:>12.3e} {:>10.0e}", r.pass, r.field, r.abs, rel, r.bound);
        if rel > r.bound || !rel.is_finite() {
            failed.push(format!("{} {}", r.pass, r.field));
        }
    }
    let more = a.steps.saturating_sub(1);
    gpu.advance(more)?;
    cpu.advance(more)?;
    let dg = gpu.diagnostics()?;
    let dc = Solver::diagnostics(&mut cpu)?;
    failed.extend(drift(&dg, &dc, a.steps.max(1), box_size, params.mass));
    if failed.is_empty() {
        println!("\nall within bounds");
        Ok(())
    } else {
        anyhow::bail!("beyond the bounds: {}", failed.join(", "))
    }
}

/// Prints and checks the drift of the integrals after `steps` steps. Bounds: mass
/// identical; centre of mass within 1e-3 of the box size; kinetic energy within 2 %
/// (+ 1e-9 J); momentum within 2 % of m·N·max speed; max density error within 0.5
/// percentage points — f32 rounding grows along the trajectories, slowly while the
/// flow is smooth (the 500-step thesis-3d run measures ≈ 1e-6 … 1e-4).
fn drift(g: &Diagnostics, c: &Diagnostics, steps: u64, box_size: f64, mass: f64) -> Vec<String> {
    let dist =
        |a: [f64; 3], b: [f64; 3]| ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt();
    let p_scale = mass * c.particles as f64 * c.max_speed.max(1e-12);
    let rows: [(&str, f64, f64, f64); 5] = [
        ("mass", g.mass, c.mass, 0.0),
        ("centre of mass", dist(g.centre_of_mass, c.centre_of_mass), 0.0, 1e-3 * box_size),
        ("kinetic energy", g.kinetic_energy, c.kinetic_energy, 0.02 * c.kinetic_energy.abs() + 1e-9),
        ("momentum", dist(g.momentum, c.momentum), 0.0, 0.02 * p_scale),
        ("max compression", g.max_compression, c.max_compression, 0.005),
    ];
    println!("\nafter {steps} steps");
    println!("{:<18} {:>14} {:>14} {:>12} {:>10}", "integral", "gpu", "cpu", "|diff|", "bound");
    let mut failed = Vec::new();
    for (name, gv, cv, bound) in rows {
        let diff = (gv - cv).abs();
        println!("{name:<18} {gv:>14.6e} {cv:>14.6e} {diff:>12.3e} {bound:>10.2e}");
        if diff > bound || !diff.is_finite() {
            failed.push(name.to_string());
        }
    }
    println!("outside container  gpu {}  cpu {}", g.outside, c.outside);
    if g.outside > 0 || g.non_finite > 0 {
        failed.push("particles outside or non-finite".into());
    }
    failed
}
