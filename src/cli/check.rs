//! `sphview check`: validate a scene and show what it resolves to.

use crate::scene::{Eos, Viscosity};
use crate::sim::cpu::grid::Grid;
use crate::sim::init;
use crate::sim::limits;
use crate::sim::params::Params;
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
    let grid = Grid::new(&p);
    println!("{}: valid", a.scene.display());
    println!("title          {}", scene.title);
    println!("dimension      {}", p.dim);
    println!("particles      {n}");
    println!("kernel         {:?}, h = {} m, support = {} m", p.kernel, p.h, p.support);
    println!("spacing        {} m", p.spacing);
    println!("mass           {:.6e} kg", p.mass);
    println!("rest density   {:.6e}", p.rest_density);
    match p.eos {
        Eos::Linear { k } => println!("eos            linear, k = {k}"),
        Eos::Tait { b, gamma } => println!("eos            tait, B = {b}, γ = {gamma}"),
    }
    println!("sound speed    {:.4} m/s", p.speed_of_sound);
    match p.viscosity {
        Viscosity::Laplacian { mu } => println!("viscosity      laplacian, μ = {mu}"),
        Viscosity::Monaghan { alpha, beta, eta2 } => {
            println!("viscosity      monaghan, α = {alpha}, β = {beta}, η² = {eta2} h²")
        }
    }
    let c = &p.container;
    println!("container      centre {:?}, half {:?}, corner radius {}", c.centre.to_f64(), c.half.to_f64(), c.radius);
    println!(
        "wall           K = {}, ξ = {}, normal speed kept {:.4}, contact time {:.3e} s",
        p.wall_stiffness,
        p.wall_damping_ratio,
        p.wall_factor,
        contact_time(&p)
    );
    println!(
        "grid           {} × {} × {} = {} cells of {} m",
        grid.dims[0],
        grid.dims[1],
        grid.dims[2],
        grid.cell_count(),
        grid.cell
    );
    println!("v_max          {}", p.v_max.map_or("off".to_string(), |v| format!("{v} m/s")));
    println!(
        "duration       {} s, {} steps, {} states at {} per s",
        p.duration,
        p.steps_for(p.duration),
        (p.duration * p.output_rate).floor() as u64 + 1,
        p.output_rate
    );
    println!("time step      dt = {} s against the limits of docs/model.md (time integration):", p.dt);
    let mut exceeded = false;
    for (name, limit) in limits::dt_limits(&p) {
        let ok = p.dt <= limit;
        exceeded |= !ok;
        println!("  {name:<44} {limit:.4e} s  {}", if ok { "ok" } else { "EXCEEDED" });
    }
    if exceeded {
        println!("  warning: dt exceeds a stability limit; the run may blow up");
    }
    println!("passes         {}", passes(&p).join(", "));
    Ok(())
}

/// The contact time π/ω of the damped spring, ω = √(4mK − b²)/(2m).
fn contact_time(p: &Params) -> f64 {
    let (m, k, xi) = (p.mass, p.wall_stiffness, p.wall_damping_ratio);
    let b = 2.0 * xi * (m * k).sqrt();
    std::f64::consts::PI / ((4.0 * m * k - b * b).sqrt() / (2.0 * m))
}

/// The passes a step of this scene runs, with the terms each includes.
pub fn passes(p: &Params) -> Vec<String> {
    let mut forces = vec![format!("{:?} pressure", p.pressure_force).to_lowercase()];
    match p.viscosity {
        Viscosity::Laplacian { mu } if mu > 0.0 => forces.push("laplacian viscosity".into()),
        Viscosity::Laplacian { .. } => {}
        Viscosity::Monaghan { .. } => forces.push("monaghan viscosity".into()),
    }
    if p.wall_density {
        forces.push("wall pressure".into());
    }
    forces.push("gravity".into());
    if !p.timeline.central_forces().is_empty() {
        forces.push("central force".into());
    }
    let mut integrate = vec!["leapfrog".to_string()];
    if p.v_max.is_some() {
        integrate.push("v_max".into());
    }
    if p.timeline.central_forces().iter().any(|c| c.friction > 0.0) {
        integrate.push("friction".into());
    }
    integrate.push("collide".into());
    vec![
        "grid (cell index, count, prefix sum, scatter)".into(),
        if p.wall_density { "density (+ walls)".into() } else { "density".into() },
        format!("forces ({})", forces.join(" + ")),
        format!("integrate ({})", integrate.join(" + ")),
    ]
}
