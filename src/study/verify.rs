//! Verification of the GPU against the CPU reference: the CPU f64 solver and the GPU
//! (f32) side by side, per pass and field after one step, bounded by what f32 gives on
//! the CPU (the CPU f32 solver's own error against f64); then the drift of the
//! integrals after N steps (docs/model.md, verification).

use super::StudyError;
use crate::drive::{DriveError, start_cpu, start_gpu};
use crate::gpu::Context;
use crate::scene::Scene;
use crate::sim::cpu::{CpuSolver, Totals};
use crate::sim::diagnostics::Diagnostics;
use crate::sim::real::Real;
use crate::sim::solver::{Solver, SolverError};
use std::sync::Arc;

/// One compared field: the GPU's max abs error, the CPU f32's max abs error (both
/// against the CPU f64), the scale they are relative to, and the bound on the GPU's.
#[derive(Clone, Debug)]
pub struct FieldRow {
    pub pass: &'static str,
    pub field: &'static str,
    pub abs: f64,
    pub cpu32: f64,
    pub scale: f64,
    /// The floor of the bound, relative to `scale`.
    pub floor: f64,
}

impl FieldRow {
    /// The GPU may differ from the f64 reference by what f32 arithmetic gives on the CPU,
    /// summed in another order: up to 8 × the CPU f32's own error, and never less than
    /// the floor (a CPU f32 that happens to agree exactly is no bound).
    pub fn bound(&self) -> f64 {
        (8.0 * self.cpu32).max(self.floor * self.scale)
    }

    /// `x` relative to the row's scale.
    pub fn rel(&self, x: f64) -> f64 {
        if self.scale > 0.0 { x / self.scale } else { x }
    }

    pub fn passed(&self) -> bool {
        self.abs.is_finite() && self.abs <= self.bound()
    }
}

/// What the rows of the one-step comparison say (the command and the page show it).
pub const FIELDS_NOTE: [&str; 2] = [
    "after 1 step: GPU f32 and CPU f32 against CPU f64, relative to the scale;",
    "bound: 8 × the CPU f32's error (f32 summed in another order), at least the floor",
];

/// The columns of [`FieldRow::cells`].
pub const FIELD_COLUMNS: [&str; 7] = ["pass", "field", "max abs", "gpu rel", "cpu f32 rel", "bound", "floor"];

impl FieldRow {
    /// The row as the command prints it and the page shows it.
    pub fn cells(&self) -> [String; 7] {
        [
            self.pass.to_string(),
            self.field.to_string(),
            format!("{:.3e}", self.abs),
            format!("{:.3e}", self.rel(self.abs)),
            format!("{:.3e}", self.rel(self.cpu32)),
            format!("{:.2e}", self.rel(self.bound())),
            format!("{:.0e}", self.floor),
        ]
    }
}

/// The columns of [`DriftRow::cells`].
pub const DRIFT_COLUMNS: [&str; 5] = ["integral", "gpu", "cpu", "|diff|", "bound"];

/// One integral after N steps on both solvers, and the bound on their difference.
#[derive(Clone, Debug)]
pub struct DriftRow {
    pub name: &'static str,
    pub gpu: f64,
    pub cpu: f64,
    pub bound: f64,
}

impl DriftRow {
    pub fn diff(&self) -> f64 {
        (self.gpu - self.cpu).abs()
    }

    pub fn passed(&self) -> bool {
        self.diff().is_finite() && self.diff() <= self.bound
    }

    /// The row as the command prints it and the page shows it.
    pub fn cells(&self) -> [String; 5] {
        [
            self.name.to_string(),
            format!("{:.6e}", self.gpu),
            format!("{:.6e}", self.cpu),
            format!("{:.3e}", self.diff()),
            format!("{:.2e}", self.bound),
        ]
    }
}

/// The whole comparison.
#[derive(Clone, Debug)]
pub struct Verification {
    pub particles: usize,
    pub fields: Vec<FieldRow>,
    pub steps: u64,
    pub drift: Vec<DriftRow>,
    /// Particles outside the container after `steps`: GPU, CPU.
    pub outside: (usize, usize),
    pub gpu_non_finite: usize,
}

impl Verification {
    /// What exceeded its bound, by name; empty when all passed.
    pub fn failures(&self) -> Vec<String> {
        let mut f: Vec<String> =
            self.fields.iter().filter(|r| !r.passed()).map(|r| format!("{} {}", r.pass, r.field)).collect();
        f.extend(self.drift.iter().filter(|r| !r.passed()).map(|r| r.name.to_string()));
        if self.outside.0 > 0 || self.gpu_non_finite > 0 {
            f.push("particles outside or non-finite".into());
        }
        f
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

/// A CPU solver's fields of the last step by id, widened to f64.
struct CpuFields {
    pos: Vec<[f64; 3]>,
    vel: Vec<[f64; 3]>,
    density: Vec<f64>,
    pressure: Vec<f64>,
    accel: Vec<[f64; 3]>,
}

fn cpu_fields<R: Real>(cpu: &CpuSolver<R>) -> CpuFields {
    let p = &cpu.particles;
    let n = p.pos.len();
    let mut f = CpuFields {
        pos: vec![[0.0; 3]; n],
        vel: vec![[0.0; 3]; n],
        density: vec![0.0; n],
        pressure: vec![0.0; n],
        accel: vec![[0.0; 3]; n],
    };
    for (i, &id) in p.id.iter().enumerate() {
        let k = id as usize;
        f.pos[k] = p.pos[i].to_f64();
        f.vel[k] = p.vel[i].to_f64();
        f.density[k] = p.density[i].f64();
        f.pressure[k] = p.pressure[i].f64();
        f.accel[k] = p.accel[i].to_f64();
    }
    f
}

/// Runs the scene one step on the GPU, the CPU f64 and the CPU f32 solvers and
/// compares the fields, then `steps` − 1 more on the GPU and the CPU f64 and compares
/// the integrals.
#[cfg(not(target_arch = "wasm32"))]
pub fn verify(ctx: Arc<Context>, scene: &Scene, steps: u64) -> Result<Verification, StudyError> {
    crate::gpu::context::block_on(verify_async(ctx, scene, steps))
}

/// [`verify`] with the GPU's readbacks awaited: the browser's `?verify` (docs/web.md),
/// and natively the same code blocked on.
pub async fn verify_async(ctx: Arc<Context>, scene: &Scene, steps: u64) -> Result<Verification, StudyError> {
    let run = |case: &str| {
        let case = case.to_string();
        move |e: SolverError| StudyError::Run { case, message: e.to_string() }
    };
    let started = |case: &str, e: DriveError| StudyError::Run { case: case.into(), message: e.to_string() };
    let gpu_run = start_gpu(scene, &ctx).map_err(|e| started("gpu", e))?;
    let (params, points) = (gpu_run.params, gpu_run.particles);
    let mut gpu = gpu_run.solver;
    let mut cpu = start_cpu::<f64>(scene).map_err(|e| started("cpu f64", e))?.solver;
    let mut cpu32 = start_cpu::<f32>(scene).map_err(|e| started("cpu f32", e))?.solver;
    let gpu_err = |e: crate::gpu::context::GpuError| run("gpu")(e.into());
    gpu.advance_async(1).await.map_err(gpu_err)?;
    cpu.step();
    cpu32.step();
    let g = gpu.fields_async().await.map_err(gpu_err)?;
    let (c, f) = (cpu_fields(&cpu), cpu_fields(&cpu32));
    let narrow = |v: &[[f64; 3]]| v.iter().map(|x| x.map(|c| c as f32)).collect::<Vec<_>>();
    let narrow1 = |v: &[f64]| v.iter().map(|&x| x as f32).collect::<Vec<_>>();
    let box_size = params.container.half.to_f64().iter().fold(0.0, |m: f64, h| m.max(2.0 * h));
    let (e_rho, _) = scalar_err(&g.density, &c.density);
    let (e_p, s_p) = scalar_err(&g.pressure, &c.pressure);
    // A fluid near rest has |p| ≈ 0 (and clamped); then the pressure of 1 % compression
    // (c² ρ0 / 100) is the scale.
    let s_p = s_p.max(0.01 * params.speed_of_sound.powi(2) * params.rest_density);
    let (e_a, s_a) = vec_err(&g.accel, &c.accel);
    let (e_v, s_v) = vec_err(&g.vel, &c.vel);
    let (e_x, _) = vec_err(&g.pos, &c.pos);
    let row = |pass, field, abs, cpu32, scale, floor| FieldRow { pass, field, abs, cpu32, scale, floor };
    // The passes that last wrote each field.
    let [rho_pass, p_pass, x_pass] =
        if params.dfsph.is_some() { ["factor", "pressure", "advect"] } else { ["density", "density", "integrate"] };
    // After one step from rest v = a dt/2, so velocity and acceleration share a floor.
    let fields = vec![
        row(rho_pass, "density / ρ0", e_rho, scalar_err(&narrow1(&f.density), &c.density).0, params.rest_density, 1e-5),
        row(p_pass, "pressure / p scale", e_p, scalar_err(&narrow1(&f.pressure), &c.pressure).0, s_p, 1e-3),
        row("forces", "accel / max|a|", e_a, vec_err(&narrow(&f.accel), &c.accel).0, s_a, 1e-3),
        row(x_pass, "vel / max|v|", e_v, vec_err(&narrow(&f.vel), &c.vel).0, s_v, 1e-3),
        row(x_pass, "pos / box size", e_x, vec_err(&narrow(&f.pos), &c.pos).0, box_size, 1e-6),
    ];
    let steps = steps.max(1);
    cpu.advance(steps - 1).map_err(run("cpu f64"))?;
    if params.dfsph.is_some() {
        // Each takes its own time steps: compared at the same time.
        gpu.advance_to_async(cpu.time()).await.map_err(gpu_err)?;
    } else {
        gpu.advance_async(steps - 1).await.map_err(gpu_err)?;
    }
    let dg = gpu.diagnostics_async().await.map_err(gpu_err)?;
    let dc = Solver::diagnostics(cpu.as_mut()).map_err(run("cpu f64"))?;
    let mut drift = drift(&dg, &dc, box_size, params.mass);
    if params.dfsph.is_some() {
        drift.extend(solves(&gpu.solves().0, &cpu.solves.totals));
    }
    Ok(Verification {
        particles: points,
        fields,
        steps,
        drift,
        outside: (dg.outside, dc.outside),
        gpu_non_finite: dg.non_finite,
    })
}

/// DFSPH: each solve's mean iterations per step over the same simulated time, within
/// 10 % of the CPU's (and a quarter of an iteration).
fn solves(g: &Totals, c: &Totals) -> Vec<DriftRow> {
    let mean = |t: &Totals, k: usize| t.iterations[k] as f64 / t.steps.max(1) as f64;
    [("divergence iterations a step", 0), ("density iterations a step", 1)]
        .into_iter()
        .map(|(name, k)| DriftRow { name, gpu: mean(g, k), cpu: mean(c, k), bound: (0.1 * mean(c, k)).max(0.25) })
        .collect()
}

/// The integrals after N steps and their bounds: mass identical; centre of mass within
/// 1e-3 of the box size; kinetic energy within 2 % (+ 1e-9 J); momentum within 2 % of
/// m·N·max speed; max compression within 0.5 percentage points — f32 rounding grows
/// along the trajectories, slowly while the flow is smooth (the 500-step thesis-3d run
/// measures ≈ 1e-6 … 1e-4).
fn drift(g: &Diagnostics, c: &Diagnostics, box_size: f64, mass: f64) -> Vec<DriftRow> {
    let dist =
        |a: [f64; 3], b: [f64; 3]| ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt();
    let p_scale = mass * c.particles as f64 * c.max_speed.max(1e-12);
    let row = |name, gpu, cpu, bound| DriftRow { name, gpu, cpu, bound };
    vec![
        row("mass", g.mass, c.mass, 0.0),
        row("centre of mass", dist(g.centre_of_mass, c.centre_of_mass), 0.0, 1e-3 * box_size),
        row("kinetic energy", g.kinetic_energy, c.kinetic_energy, 0.02 * c.kinetic_energy.abs() + 1e-9),
        row("momentum", dist(g.momentum, c.momentum), 0.0, 0.02 * p_scale),
        row("max compression", g.max_compression, c.max_compression, 0.005),
    ]
}
