//! `sphview surface`: the surface of one state (a stored run's, or a scene simulated to
//! `--at`), as surfels on the CPU and the GPU, the marching-cubes reference, the
//! quality figures and the timings (src/study/surface.rs); optionally written as PLY
//! surfels and an OBJ mesh.

use super::bounds;
use super::progress::Progress;
use crate::drive::{Choice, Engine, SimulateWith, Source};
use crate::gpu::Context;
use crate::io::export::write_surfels_ply;
use crate::io::output::write_atomic;
use crate::study::surface::{analyse, check_reference};
use crate::surface::{FieldKind, MIN_ISO, Refine, SurfaceParams};
use anyhow::bail;
use clap::{Args, ValueEnum};
use std::path::PathBuf;
use std::sync::Arc;

#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum Field {
    /// The thesis's colour field (with --refine descent: its surface, c ≈ 0).
    Colour,
    /// Zhu–Bridson's φ = 0, where the fluid ends (the default).
    ZhuBridson,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum Refinement {
    Descent,
    Newton,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum Devices {
    /// The CPU only.
    Cpu,
    /// The CPU and the GPU (the GPU also simulates a scene).
    Both,
}

#[derive(Args, Debug)]
pub struct SurfaceArgs {
    /// A scene file (TOML, simulated to --at) or a stored run (its folder or run.sphrun);
    /// the built-in default scene when left out.
    pub input: Option<PathBuf>,
    /// Go on, with a warning, past a broken physics rule of the health check
    /// (docs/health.md, "Physics rules"; the scene field `allow_unphysical`).
    #[arg(long)]
    pub allow_unphysical: bool,
    /// The time of the state, s (the latest state at or before it).
    #[arg(long, allow_negative_numbers = true, default_value_t = 0.0, value_parser = bounds::time)]
    pub at: f64,
    /// Write the CPU surfels here (PLY with normals, radius and field value).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Write the marching-cubes reference here (OBJ; 3D).
    #[arg(long)]
    pub mesh: Option<PathBuf>,
    /// Also reconstruct with splashsurf_lib (its own density field, the reference's
    /// cube side) and measure the surfels against its mesh (3D).
    #[arg(long)]
    pub splashsurf: bool,
    /// Where to extract (default: both when an adapter exists).
    #[arg(long, value_enum)]
    pub devices: Option<Devices>,
    #[arg(long, value_enum, default_value_t = Field::ZhuBridson)]
    pub field: Field,
    #[arg(long, value_enum, default_value_t = Refinement::Descent)]
    pub refine: Refinement,
    /// Refinement steps (0: none; at most 100).
    #[arg(long, allow_negative_numbers = true, default_value_t = 3, value_parser = bounds::count::<u32>(0..=100))]
    pub steps: u32,
    /// The descent's α (≥ 0).
    #[arg(long, allow_negative_numbers = true, default_value_t = 0.01, value_parser = bounds::non_negative)]
    pub alpha: f64,
    /// The colour level of the reference (and of Newton refinement), in [1e-6, 1): f32
    /// sums resolve no lower level.
    #[arg(long, allow_negative_numbers = true, default_value_t = 0.001, value_parser = bounds::half_open(MIN_ISO, 1.0))]
    pub iso: f64,
    /// Template points per particle (1 to 4096).
    #[arg(long, allow_negative_numbers = true, default_value_t = 96, value_parser = bounds::count::<u32>(1..=4096))]
    pub points: u32,
    /// Spray: a particle with fewer neighbours than this fraction of a resting
    /// particle's is a droplet, not surface (in [0, 1); 0: none).
    #[arg(long, allow_negative_numbers = true, default_value_t = 0.1, value_parser = bounds::half_open(0.0, 1.0))]
    pub spray: f64,
    /// The rim: a particle with fewer neighbours than this fraction of a resting
    /// particle's is on it, and only the rim's particles test their template points (in
    /// [0, 4]; 2: every particle, the thesis's rule).
    #[arg(long, allow_negative_numbers = true, default_value_t = crate::surface::RIM, value_parser = bounds::closed(0.0, 4.0))]
    pub rim: f64,
    /// The cap's cosine: a rim particle that leans out of its neighbourhood tests only
    /// the template points within it of its lean (in [-1, 1]; -1: every point).
    #[arg(long, allow_negative_numbers = true, default_value_t = crate::surface::CAP, value_parser = bounds::closed(-1.0, 1.0))]
    pub cap: f64,
    /// The lean, in spacings, beyond which a particle's cap applies (≥ 0).
    #[arg(long, allow_negative_numbers = true, default_value_t = crate::surface::LEAN, value_parser = bounds::non_negative)]
    pub lean: f64,
    /// 2D level curve: cells per side (50 to 500).
    #[arg(long, allow_negative_numbers = true, default_value_t = 200, value_parser = bounds::count::<u32>(50..=500))]
    pub resolution: u32,
    /// The reference's cube side as a fraction of the kernel support (0: no reference).
    #[arg(long, allow_negative_numbers = true, default_value_t = 0.125, value_parser = bounds::non_negative)]
    pub cell: f64,
    /// Timed repeats (the best is shown; 1 to 100).
    #[arg(long, allow_negative_numbers = true, default_value_t = 3, value_parser = bounds::count::<u32>(1..=100))]
    pub repeats: u32,
}

pub fn surface(a: &SurfaceArgs) -> anyhow::Result<()> {
    let sp = SurfaceParams {
        field: if a.field == Field::Colour { FieldKind::Colour } else { FieldKind::ZhuBridson },
        refine: if a.refine == Refinement::Descent { Refine::Descent } else { Refine::Newton },
        descent_steps: a.steps,
        descent_alpha: a.alpha,
        iso: a.iso,
        template_points: a.points,
        resolution: a.resolution,
        spray: a.spray,
        rim: a.rim,
        cap: a.cap,
        lean: a.lean,
        ..Default::default()
    };
    sp.validate()?;
    let source = Source::open(a.input.as_deref())?.allowing_unphysical(a.allow_unphysical);
    if a.cell > 0.0 {
        let p = source.params();
        check_reference(&p, a.cell * p.support)?;
    }
    let gpu = match a.devices {
        Some(Devices::Cpu) => None,
        Some(Devices::Both) => Some(Arc::new(Context::new()?)),
        None => match Context::new() {
            Ok(c) => Some(Arc::new(c)),
            Err(e) => {
                note!("note: CPU only ({e})");
                None
            }
        },
    };
    // A scene is simulated where the surface is extracted: on the GPU when there is one.
    let choice = Choice::Only(if gpu.is_some() { Engine::Gpu } else { Engine::CpuF32 });
    let (params, state) =
        source.state_at(a.at, SimulateWith { choice, gpu: gpu.as_ref() }, &mut Progress::new(false))?;
    if a.mesh.is_some() && params.dim != 3 {
        bail!("--mesh: the marching-cubes reference is 3D only; this scene is 2D");
    }
    let cell = (a.cell > 0.0).then_some(a.cell * params.support);
    if a.splashsurf && (params.dim != 3 || cell.is_none()) {
        bail!("--splashsurf: needs a 3D scene and a reference cube side (--cell > 0)");
    }
    let r = analyse(&params, &sp, &state.pos, gpu, cell, a.repeats, a.splashsurf)?;
    let what = if params.dim == 3 { "marching spheres" } else { "level curve" };
    outln!(
        "state      t = {:.4} s (step {}), {} particles ({}D), h = {}",
        state.time,
        state.step,
        state.len(),
        params.dim,
        params.h
    )?;
    outln!(
        "spray      {} particles with fewer than {} neighbours: droplets, not surface",
        r.droplets,
        sp.spray_neighbours(params.dim, params.support, params.spacing)
    )?;
    if params.dim == 3 {
        outln!(
            "carriers   {} of {} particles on the rim (fewer than {} neighbours) test their template; {} of them lean and test only the points within {:.0}° of their lean",
            r.carriers,
            state.len(),
            sp.rim_neighbours(params.dim, params.support, params.spacing),
            r.leaning,
            sp.cap.acos().to_degrees()
        )?;
    }
    outln!(
        "cpu        {what}: {} surfels in {:.2} ms ({} threads)",
        r.surfels.len(),
        r.cpu_seconds * 1e3,
        rayon::current_num_threads()
    )?;
    if let Some(g) = &r.gpu {
        outln!(
            "gpu        {what}: {} surfels and {} droplets in {:.2} ms (re-sort + density + spray + extraction; {}), overflow {}",
            g.surfels.len(),
            g.droplets,
            g.seconds * 1e3,
            g.device,
            g.overflow
        )?;
    }
    if let (Some((mesh, secs)), Some(q)) = (&r.mesh, &r.quality) {
        outln!(
            "reference  marching cubes of the level {} at cube side {:.4} (support/{:.0}): {} triangles, area {:.4} m², {:.0} ms",
            r.iso,
            r.cell,
            params.support / r.cell,
            mesh.triangles.len(),
            q.mesh_area,
            secs * 1e3
        )?;
        outln!(
            "quality    surfel distance to the reference: mean {:.4} h, max {:.4} h; coverage {:.2} %; {} surfels",
            q.mean_distance,
            q.max_distance,
            100.0 * q.coverage,
            q.surfels
        )?;
    }
    if let Some(s) = &r.splashsurf {
        let q = &s.agreement;
        outln!(
            "splashsurf splashsurf_lib (its own density field, level 0.6 ρ0, same cube side): {} triangles, area {:.4} m², {:.0} ms",
            s.mesh.triangles.len(),
            q.mesh_area,
            s.seconds * 1e3
        )?;
        outln!(
            "agreement  surfel distance to its mesh: mean {:.4} h, max {:.4} h; coverage {:.2} %",
            q.mean_distance,
            q.max_distance,
            100.0 * q.coverage
        )?;
    }
    if let Some(path) = &a.out {
        write_atomic(path, |w| write_surfels_ply(w, &r.surfels))?;
        outln!("wrote      {}", path.display())?;
    }
    if let (Some(path), Some((mesh, _))) = (&a.mesh, &r.mesh) {
        write_atomic(path, |w| mesh.write_obj(w))?;
        outln!("wrote      {}", path.display())?;
    } else if let Some(path) = &a.mesh {
        bail!("--mesh {}: no reference was made (--cell 0)", path.display());
    }
    Ok(())
}
