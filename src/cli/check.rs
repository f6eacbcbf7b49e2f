//! `sphview check`: validate a scene and show what it resolves to.

use crate::scene::init;
use crate::scene::{Eos, Viscosity};
use crate::sim::cpu::grid::geometry;
use crate::sim::health::{Health, f32_warnings};
use crate::sim::limits;
use crate::sim::params::Params;
use crate::sim::plan::Plan;
use clap::Args;
use std::path::PathBuf;

#[derive(Args, Debug)]
pub struct CheckArgs {
    /// Scene file (TOML).
    pub scene: PathBuf,
}

pub fn check(a: &CheckArgs) -> anyhow::Result<()> {
    let scene = crate::scene::Scene::load(&a.scene)?;
    let p = Params::new(&scene);
    let n = init::particle_count(&scene);
    // The grid's shape only: building it would allocate its cells.
    let (_, dims) = geometry(p.dim, &p.container, p.support);
    outln!("{}: valid", a.scene.display())?;
    outln!("title          {}", scene.title)?;
    outln!("dimension      {}", p.dim)?;
    outln!("particles      {n}")?;
    outln!("kernel         {:?}, h = {} m, support = {} m", p.kernel, p.h, p.support)?;
    outln!("spacing        {} m", p.spacing)?;
    outln!("mass           {:.6e} kg", p.mass)?;
    outln!("rest density   {:.6e}", p.rest_density)?;
    match p.eos {
        Some(Eos::Linear { k }) => outln!("eos            linear, k = {k}")?,
        Some(Eos::Tait { b, gamma }) => outln!("eos            tait, B = {b}, γ = {gamma}")?,
        None => outln!("eos            none (DFSPH: incompressible)")?,
    }
    outln!("sound speed    {:.4} m/s", p.speed_of_sound)?;
    match p.viscosity {
        Viscosity::Laplacian { mu } => outln!("viscosity      laplacian, μ = {mu}")?,
        Viscosity::Monaghan { alpha, beta, eta2 } => {
            outln!("viscosity      monaghan, α = {alpha}, β = {beta}, η² = {eta2} h²")?
        }
    }
    let c = &p.container;
    outln!("container      centre {:?}, half {:?}, corner radius {}", c.centre.to_f64(), c.half.to_f64(), c.radius)?;
    outln!(
        "wall           ξ = {}, normal speed kept {:.4}; K = {} sets only the contact time {:.3e} s \
         (the wall response is exact: K changes no result)",
        p.wall_damping_ratio,
        p.wall_factor,
        p.wall_stiffness,
        contact_time(&p)
    )?;
    outln!(
        "grid           {} × {} × {} = {} cells of {} m",
        dims[0],
        dims[1],
        dims[2],
        dims.iter().map(|&d| u64::from(d)).product::<u64>(),
        p.support
    )?;
    outln!("v_max          {}", p.v_max.map_or("off".to_string(), |v| format!("{v} m/s")))?;
    let end = p.end_time(p.duration);
    outln!(
        "duration       {} s, {} steps, {} states stored every {:.6} s = {} steps ({:.4} per s; the scene asks {})",
        p.duration,
        p.steps_at(end),
        p.outputs_until(end),
        p.output_period(),
        p.output_interval(),
        p.stored_rate(),
        p.output_rate
    )?;
    match &p.dfsph {
        Some(d) => outln!(
            "time step      dt = {} · spacing / max |v| within [{}, {}] s (DFSPH), the largest against the limits \
             of docs/model.md (time integration):",
            d.cfl,
            crate::number::short(d.dt_min.unwrap_or(p.dt)),
            crate::number::short(p.dt)
        )?,
        None => outln!("time step      dt = {} s against the limits of docs/model.md (time integration):", p.dt)?,
    }
    let mut exceeded = false;
    for (name, limit) in limits::dt_limits(&p) {
        let ok = p.dt <= limit;
        exceeded |= !ok;
        outln!("  {name:<44} {limit:.4e} s  {}", if ok { "ok" } else { "EXCEEDED" })?;
    }
    if exceeded {
        outln!("  warning: dt exceeds a stability limit; the run may blow up")?;
    }
    let health = Health::new(&p, n);
    outln!(
        "health check   speed ≤ {:.4e} m/s, kinetic energy ≤ {:.4e} J, every particle finite and inside",
        health.max_speed,
        health.max_kinetic_energy
    )?;
    for w in f32_warnings(&p) {
        outln!("  warning: {w}")?;
    }
    let mut plan = Plan::of(&p).describe().into_iter();
    outln!("plan           {}", plan.next().unwrap_or_default())?;
    for line in plan {
        outln!("  {line}")?;
    }
    Ok(())
}

/// The contact time π/ω of the damped spring, ω = √(4mK − b²)/(2m).
fn contact_time(p: &Params) -> f64 {
    let (m, k, xi) = (p.mass, p.wall_stiffness, p.wall_damping_ratio);
    let b = 2.0 * xi * (m * k).sqrt();
    std::f64::consts::PI / ((4.0 * m * k - b * b).sqrt() / (2.0 * m))
}
