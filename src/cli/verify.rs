//! `sphview verify`: the CPU reference (f64) and the GPU (f32) side by side: per pass
//! and field after one step, bounded by what f32 gives on the CPU (the CPU f32 solver's
//! own error against f64), then the drift of the integrals after N steps. Exits
//! non-zero when a stated bound is exceeded.

use super::load_scene;
use crate::gpu::{Context, GpuSolver};
use crate::sim::cpu::CpuSolver;
use crate::sim::diagnostics::Diagnostics;
use crate::sim::init;
use crate::sim::params::Params;
use crate::sim::real::Real;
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

/// One compared field: the GPU's max abs error, the CPU f32's max abs error (both
/// against the CPU f64), the scale they are relative to, and the bound on the GPU's.
struct Row {
    pass: &'static str,
    field: &'static str,
    abs: f64,
    cpu32: f64,
    scale: f64,
    /// The floor of the bound, relative to `scale`.
    floor: f64,
}

impl Row {
    /// The GPU may differ from the f64 reference by what f32 arithmetic gives on the CPU,
    /// summed in another order: up to 8 × the CPU f32's own error, and never less than
    /// the floor (a CPU f32 that happens to agree exactly is no bound).
    fn bound(&self) -> f64 {
        (8.0 * self.cpu32).max(self.floor * self.scale)
    }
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

/// A CPU solver's fields of the last step by id, widened to f64: pos, vel, density,
/// pressure, accel.
type CpuFields = (Vec<[f64; 3]>, Vec<[f64; 3]>, Vec<f64>, Vec<f64>, Vec<[f64; 3]>);

fn cpu_fields<R: Real>(cpu: &CpuSolver<R>) -> CpuFields {
    let p = &cpu.particles;
    let n = p.pos.len();
    let mut f: CpuFields = (vec![[0.0; 3]; n], vec![[0.0; 3]; n], vec![0.0; n], vec![0.0; n], vec![[0.0; 3]; n]);
    for (i, &id) in p.id.iter().enumerate() {
        let k = id as usize;
        f.0[k] = p.pos[i].to_f64();
        f.1[k] = p.vel[i].to_f64();
        f.2[k] = p.density[i].f64();
        f.3[k] = p.pressure[i].f64();
        f.4[k] = p.accel[i].to_f64();
    }
    f
}

pub fn verify(a: &VerifyArgs) -> anyhow::Result<()> {
    let scene = load_scene(a.scene.as_ref())?;
    let params = Params::new(&scene);
    let points = init::lattice_points(&scene);
    let ctx = Arc::new(Context::new()?);
    outln!("scene      {}", scene.title)?;
    outln!("particles  {}", points.len())?;
    outln!("gpu        {}", ctx.describe())?;
    let mut gpu = GpuSolver::new(ctx, params.clone(), &points)?;
    let mut cpu = CpuSolver::<f64>::new(params.clone(), &points);
    let mut cpu32 = CpuSolver::<f32>::new(params.clone(), &points);
    if init::starts_moving(&scene) {
        let v = init::initial_velocities(&scene);
        gpu.set_velocities(&v)?;
        cpu.set_velocities(&v)?;
        cpu32.set_velocities(&v)?;
    }
    gpu.advance(1)?;
    cpu.step();
    cpu32.step();
    let g = gpu.fields()?;
    let c = cpu_fields(&cpu);
    let f = cpu_fields(&cpu32);
    let narrow = |v: &[[f64; 3]]| v.iter().map(|x| x.map(|c| c as f32)).collect::<Vec<_>>();
    let narrow1 = |v: &[f64]| v.iter().map(|&x| x as f32).collect::<Vec<_>>();
    let box_size = params.container.half.to_f64().iter().fold(0.0, |m: f64, h| m.max(2.0 * h));
    let (e_rho, _) = scalar_err(&g.density, &c.2);
    let (e_p, s_p) = scalar_err(&g.pressure, &c.3);
    // A fluid near rest has |p| ≈ 0 (and clamped); then the pressure of 1 % compression
    // (c² ρ0 / 100) is the scale.
    let s_p = s_p.max(0.01 * params.speed_of_sound.powi(2) * params.rest_density);
    let (e_a, s_a) = vec_err(&g.accel, &c.4);
    let (e_v, s_v) = vec_err(&g.vel, &c.1);
    let (e_x, _) = vec_err(&g.pos, &c.0);
    // After one step from rest v = a dt/2, so velocity and acceleration share a floor.
    let rows = [
        Row {
            pass: "density",
            field: "density / ρ0",
            abs: e_rho,
            cpu32: scalar_err(&narrow1(&f.2), &c.2).0,
            scale: params.rest_density,
            floor: 1e-5,
        },
        Row {
            pass: "density",
            field: "pressure / p scale",
            abs: e_p,
            cpu32: scalar_err(&narrow1(&f.3), &c.3).0,
            scale: s_p,
            floor: 1e-3,
        },
        Row {
            pass: "forces",
            field: "accel / max|a|",
            abs: e_a,
            cpu32: vec_err(&narrow(&f.4), &c.4).0,
            scale: s_a,
            floor: 1e-3,
        },
        Row {
            pass: "integrate",
            field: "vel / max|v|",
            abs: e_v,
            cpu32: vec_err(&narrow(&f.1), &c.1).0,
            scale: s_v,
            floor: 1e-3,
        },
        Row {
            pass: "integrate",
            field: "pos / box size",
            abs: e_x,
            cpu32: vec_err(&narrow(&f.0), &c.0).0,
            scale: box_size,
            floor: 1e-6,
        },
    ];
    let mut failed = Vec::new();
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
    for r in &rows {
        let rel = |x: f64| if r.scale > 0.0 { x / r.scale } else { x };
        outln!(
            "{:<10} {:<18} {:>12.3e} {:>12.3e} {:>12.3e} {:>10.2e} {:>10.0e}",
            r.pass,
            r.field,
            r.abs,
            rel(r.abs),
            rel(r.cpu32),
            rel(r.bound()),
            r.floor
        )?;
        if r.abs > r.bound() || !r.abs.is_finite() {
            failed.push(format!("{} {}", r.pass, r.field));
        }
    }
    let more = a.steps.saturating_sub(1);
    gpu.advance(more)?;
    cpu.advance(more)?;
    let dg = gpu.diagnostics()?;
    let dc = Solver::diagnostics(&mut cpu)?;
    failed.extend(drift(&dg, &dc, a.steps.max(1), box_size, params.mass)?);
    if failed.is_empty() {
        outln!("\nall within bounds")?;
        Ok(())
    } else {
        anyhow::bail!("beyond the bounds: {}", failed.join(", "))
    }
}

/// Prints and checks the drift of the integrals after `steps` steps. Bounds: mass
/// identical; centre of mass within 1e-3 of the box size; kinetic energy within 2 %
/// (+ 1e-9 J); momentum within 2 % of m·N·max speed; max compression within 0.5
/// percentage points — f32 rounding grows along the trajectories, slowly while the
/// flow is smooth (the 500-step thesis-3d run measures ≈ 1e-6 … 1e-4).
fn drift(g: &Diagnostics, c: &Diagnostics, steps: u64, box_size: f64, mass: f64) -> anyhow::Result<Vec<String>> {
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
    outln!("\nafter {steps} steps")?;
    outln!("{:<18} {:>14} {:>14} {:>12} {:>10}", "integral", "gpu", "cpu", "|diff|", "bound")?;
    let mut failed = Vec::new();
    for (name, gv, cv, bound) in rows {
        let diff = (gv - cv).abs();
        outln!("{name:<18} {gv:>14.6e} {cv:>14.6e} {diff:>12.3e} {bound:>10.2e}")?;
        if diff > bound || !diff.is_finite() {
            failed.push(name.to_string());
        }
    }
    outln!("outside container  gpu {}  cpu {}", g.outside, c.outside)?;
    if g.outside > 0 || g.non_finite > 0 {
        failed.push("particles outside or non-finite".into());
    }
    Ok(failed)
}
