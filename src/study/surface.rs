//! One surface extraction measured (docs/surface.md): the surfels on the CPU (f32) and,
//! when a device is given, on the GPU from the same positions, the marching-cubes
//! reference of the same field, the quality figures and the time each part took, and
//! splashsurf_lib's own reconstruction beside them. What `sphview surface` prints.

use super::StudyError;
use crate::gpu::surface::{Options, SurfacePasses};
use crate::gpu::{Context, GpuSolver};
use crate::sim::params::Params;
use crate::surface::field::Cloud;
use crate::surface::reference::{Mesh, Quality, marching_cubes, reference_grid};
use crate::surface::{FieldKind, SurfaceError, SurfaceParams, Surfel, carriers, curve, spheres, spray};
use std::sync::Arc;
use web_time::Instant;

/// What the GPU extraction gave.
#[derive(Clone, Debug)]
pub struct GpuRun {
    pub surfels: Vec<Surfel>,
    /// The spray's droplets.
    pub droplets: usize,
    /// Seconds for the passes (re-sort, density, extraction), best of `repeats`.
    pub seconds: f64,
    pub overflow: u32,
    pub device: String,
}

#[derive(Clone, Debug)]
pub struct Report {
    pub surfels: Vec<Surfel>,
    /// Spray particles drawn as droplets, not surfels (CPU).
    pub droplets: usize,
    /// 3D: the particles that tested their template (CPU; `surface::carriers`).
    pub carriers: usize,
    /// 3D: those of them that lean and tested their cap alone.
    pub leaning: usize,
    /// Seconds for the CPU extraction (density included), best of `repeats`.
    pub cpu_seconds: f64,
    pub gpu: Option<GpuRun>,
    /// The reference (3D only) and the seconds it took.
    pub mesh: Option<(Mesh, f64)>,
    pub quality: Option<Quality>,
    /// The reference's level and cube side.
    pub iso: f64,
    pub cell: f64,
    /// splashsurf_lib's own reconstruction, when asked for.
    pub splashsurf: Option<Splashsurf>,
}

/// splashsurf_lib's reconstruction of the same particles, side by side with marching
/// spheres: its own SPH density field (cubic spline of the same compact support, the
/// particle volume of the lattice spacing, its default level 0.6 ρ0), marching cubes
/// on cubes of the reference's side, single precision, all threads.
#[derive(Clone, Debug)]
pub struct Splashsurf {
    pub mesh: Mesh,
    pub seconds: f64,
    /// Our surfels measured against its mesh (the two fields differ, so this is their
    /// agreement, not an error).
    pub agreement: Quality,
}

/// Runs splashsurf_lib on `pos` and measures `surfels` against its mesh.
pub fn splashsurf(p: &Params, pos: &[[f32; 3]], cell: f64, surfels: &[Surfel]) -> Result<Splashsurf, SurfaceError> {
    use splashsurf_lib::nalgebra::Vector3;
    let points: Vec<Vector3<f32>> = pos.iter().map(|q| Vector3::new(q[0], q[1], q[2])).collect();
    // The radius of a sphere of the lattice cell's volume, so splashsurf's particle
    // volume (4/3 π r³) is ours (spacing³).
    let radius = (3.0 / (4.0 * std::f64::consts::PI)).cbrt() * p.spacing;
    let mut params = splashsurf_lib::Parameters::new(radius as f32, p.support as f32, cell as f32);
    params.rest_density = p.rest_density as f32;
    let t = Instant::now();
    let r = splashsurf_lib::reconstruct_surface::<i64, f32>(&points, &params)
        .map_err(|e| SurfaceError::Reference(format!("splashsurf_lib: {e}")))?;
    let seconds = t.elapsed().as_secs_f64();
    let m = &r.mesh;
    let mesh = Mesh {
        vertices: m.vertices.iter().map(|v| [v.x, v.y, v.z].map(f64::from)).collect(),
        triangles: m.triangles.iter().map(|t| t.map(|i| i as u32)).collect(),
    };
    let agreement = Quality::measure(&mesh, surfels, p.h);
    Ok(Splashsurf { mesh, seconds, agreement })
}

/// The reference level: `iso` for the colour field, 0 for Zhu–Bridson.
pub fn reference_level(sp: &SurfaceParams) -> f64 {
    match sp.field {
        FieldKind::Colour => sp.iso,
        FieldKind::ZhuBridson => 0.0,
    }
}

fn best_of<T>(repeats: u32, mut f: impl FnMut() -> Result<T, StudyError>) -> Result<(T, f64), StudyError> {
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

/// The CPU surfels of `pos` (3D: marching spheres, 2D: the level curve), the number of
/// droplets and (3D) of the particles that carried a template and of those that leant.
pub fn cpu_surfels(
    p: &Params,
    sp: &SurfaceParams,
    pos: &[[f32; 3]],
) -> Result<(Vec<Surfel>, usize, [usize; 2]), SurfaceError> {
    let cloud = Cloud::<f32>::new(p, sp, pos);
    let surfels = if p.dim == 3 { spheres::extract(&cloud, sp) } else { curve::extract(&cloud, sp) }?;
    let carriers = if p.dim == 3 {
        let list = carriers::extract(&cloud.carries);
        [list.len(), list.iter().filter(|&&i| cloud.lean[i].norm2() > 0.0).count()]
    } else {
        [0; 2]
    };
    Ok((surfels, spray::extract(&cloud).len(), carriers))
}

/// The GPU surfels of `pos`: one run to warm up, then the best of `repeats`.
pub fn gpu_surfels(
    ctx: Arc<Context>,
    p: &Params,
    sp: &SurfaceParams,
    pos: &[[f32; 3]],
    repeats: u32,
) -> Result<GpuRun, StudyError> {
    let points: Vec<[f64; 3]> = pos.iter().map(|q| q.map(f64::from)).collect();
    let solver = GpuSolver::new(ctx.clone(), p.clone(), &points)?;
    let passes = SurfacePasses::new(&solver, sp, &Options::default())?;
    passes.run(&solver)?;
    let ((), seconds) = best_of(repeats, || Ok(passes.run(&solver)?))?;
    Ok(GpuRun {
        surfels: passes.read_surfels(&ctx)?,
        droplets: passes.read_droplets(&ctx)?.len(),
        seconds,
        overflow: passes.overflow(&ctx)?,
        device: ctx.describe(),
    })
}

/// Refuses a reference cube side whose grid over the whole container (the most any
/// state can need) is over the limit, before anything is simulated (3D only).
pub fn check_reference(p: &Params, cell: f64) -> Result<(), StudyError> {
    if p.dim == 3 {
        let bounds = p.container.bounds();
        reference_grid(bounds, p.support, cell, [bounds.0, bounds.1].into_iter())?;
    }
    Ok(())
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
    with_splashsurf: bool,
) -> Result<Report, StudyError> {
    sp.validate()?;
    // The reference's size is checked before any extraction.
    if let Some(cell) = cell.filter(|_| p.dim == 3 && !pos.is_empty()) {
        let bounds = p.container.bounds();
        reference_grid(bounds, p.support, cell, pos.iter().map(|q| q.map(f64::from)))?;
    }
    let ((surfels, droplets, [carriers, leaning]), cpu_seconds) = best_of(repeats, || Ok(cpu_surfels(p, sp, pos)?))?;
    let gpu = ctx.map(|c| gpu_surfels(c, p, sp, pos, repeats)).transpose()?;
    let iso = reference_level(sp);
    let (mesh, quality) = match cell {
        Some(cell) if p.dim == 3 => {
            let t = Instant::now();
            let mesh = marching_cubes(&Cloud::<f64>::new(p, sp, pos), sp.field, iso, cell)?;
            let seconds = t.elapsed().as_secs_f64();
            let q = Quality::measure(&mesh, &surfels, p.h);
            (Some((mesh, seconds)), Some(q))
        }
        _ => (None, None),
    };
    let splashsurf = match cell {
        Some(cell) if with_splashsurf && p.dim == 3 => Some(splashsurf(p, pos, cell, &surfels)?),
        _ => None,
    };
    Ok(Report {
        surfels,
        droplets,
        carriers,
        leaning,
        cpu_seconds,
        gpu,
        mesh,
        quality,
        iso,
        cell: cell.unwrap_or(0.0),
        splashsurf,
    })
}
