//! One surface extraction measured (docs/surface.md): the surfels on the CPU (f32) and,
//! when a device is given, on the GPU from the same positions, the marching-cubes
//! reference of the same field, the quality figures and the time each part took. What
//! `sphview surface` prints.

use super::field::Cloud;
use super::reference::{Mesh, Quality, marching_cubes};
use super::{FieldKind, SurfaceError, SurfaceParams, Surfel, curve, spheres};
use crate::gpu::context::GpuError;
use crate::gpu::surface::{Options, SurfacePasses};
use crate::gpu::{Context, GpuSolver};
use crate::sim::params::Params;
use std::sync::Arc;
use std::time::Instant;

/// What the GPU extraction gave.
#[derive(Clone, Debug)]
pub struct GpuRun {
    pub surfels: Vec<Surfel>,
    /// Seconds for the passes (re-sort, density, extraction), best of `repeats`.
    pub seconds: f64,
    pub overflow: u32,
    pub device: String,
}

#[derive(Clone, Debug)]
pub struct Report {
    pub surfels: Vec<Surfel>,
    /// Seconds for the CPU extraction (density included), best of `repeats`.
    pub cpu_seconds: f64,
    pub gpu: Option<GpuRun>,
    /// The reference (3D only) and the seconds it took.
    pub mesh: Option<(Mesh, f64)>,
    pub quality: Option<Quality>,
    /// The reference's level and cube side.
    pub iso: f64,
    pub cell: f64,
}

/// The reference level: `iso` for the colour field, 0 for Zhu–Bridson.
pub fn reference_level(sp: &SurfaceParams) -> f64 {
    match sp.field {
        FieldKind::Colour => sp.iso,
        FieldKind::ZhuBridson => 0.0,
    }
}

fn best_of<T>(repeats: u32, mut f: impl FnMut() -> Result<T, GpuError>) -> Result<(T, f64), GpuError> {
    let mut best = f64::INFINITY;
    let mut out = None;
    for _ in 0..repeats.max(1) {
        let t = Instant::now();
        let v = f()?;
        best = best.min(t.elapsed().as_secs_f64());
        out = Some(v);
    }
    Ok((out.expect("at least one repeat"), best))
}

/// The CPU surfels of `pos` (3D: marching spheres, 2D: the level curve).
pub fn cpu_surfels(p: &Params, sp: &SurfaceParams, pos: &[[f32; 3]]) -> Result<Vec<Surfel>, SurfaceError> {
    let cloud = Cloud::<f32>::new(p, sp, pos);
    if p.dim == 3 { spheres::extract(&cloud, sp) } else { curve::extract(&cloud, sp) }
}

/// The GPU surfels of `pos`: one run to warm up, then the best of `repeats`.
pub fn gpu_surfels(
    ctx: Arc<Context>,
    p: &Params,
    sp: &SurfaceParams,
    pos: &[[f32; 3]],
    repeats: u32,
) -> anyhow::Result<GpuRun> {
    let points: Vec<[f64; 3]> = pos.iter().map(|q| q.map(f64::from)).collect();
    let solver = GpuSolver::new(ctx.clone(), p.clone(), &points)?;
    let passes = SurfacePasses::new(&solver, sp, &Options::default())?;
    passes.run(&solver)?;
    let ((), seconds) = best_of(repeats, || passes.run(&solver))?;
    Ok(GpuRun {
        surfels: passes.read_surfels(&ctx)?,
        seconds,
        overflow: passes.overflow(&ctx)?,
        device: ctx.describe(),
    })
}

/// Extracts, times and judges the surface of `pos`; `cell`: the reference's cube side
/// (3D; `None`: no reference).
pub fn analyse(
    p: &Params,
    sp: &SurfaceParams,
    pos: &[[f32; 3]],
    ctx: Option<Arc<Context>>,
    cell: Option<f64>,
    repeats: u32,
) -> anyhow::Result<Report> {
    sp.validate()?;
    let (surfels, cpu_seconds) = best_of(repeats, || Ok(cpu_surfels(p, sp, pos)?))?;
    let gpu = ctx.map(|c| gpu_surfels(c, p, sp, pos, repeats)).transpose()?;
    let iso = reference_level(sp);
    let (mesh, quality) = match cell {
        Some(cell) if p.dim == 3 => {
            if !(cell > 0.0 && cell.is_finite()) {
                return Err(SurfaceError::Param {
                    what: "the reference cube side",
                    expected: "> 0",
                    got: cell.to_string(),
                }
                .into());
            }
            let t = Instant::now();
            let mesh = marching_cubes(&Cloud::<f64>::new(p, sp, pos), sp.field, iso, cell)?;
            let seconds = t.elapsed().as_secs_f64();
            let q = Quality::measure(&mesh, &surfels, p.h);
            (Some((mesh, seconds)), Some(q))
        }
        _ => (None, None),
    };
    Ok(Report { surfels, cpu_seconds, gpu, mesh, quality, iso, cell: cell.unwrap_or(0.0) })
}
