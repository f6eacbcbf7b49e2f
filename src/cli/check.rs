//! `sphview check`: validate a scene and show what it resolves to.

use crate::scene::{Eos, Viscosity};
use crate::sim::cpu::grid::Grid;
use crate::sim::health::{Health, f32_warnings};
use crate::sim::init;
use crate::sim::kernels::KernelSet;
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
    outln!("{}: valid", a.scene.display())?;
    outln!("title          {}", scene.title)?;
    outln!("dimension      {}", p.dim)?;
    outln!("particles      {n}")?;
    outln!("kernel         {:?}, h = {} m, support = {} m", p.kernel, p.h, p.support)?;
    outln!("spacing        {} m", p.spacing)?;
    outln!("mass           {:.6e} kg", p.mass)?;
    outln!("rest density   {:.6e}", p.rest_density)?;
    match p.eos {
        Eos::Linear { k } => outln!("eos            linear, k = {k}")?,
        Eos::Tait { b, gamma } => outln!("eos            tait, B = {b}, γ = {gamma}")?,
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
        grid.dims[0],
        grid.dims[1],
        grid.dims[2],
        grid.cell_count(),
        grid.cell
    )?;
    outln!("v_max          {}", p.v_max.map_or("off".to_string(), |v| format!("{v} m/s")))?;
    let steps = p.steps_for(p.duration);
    outln!(
        "duration       {} s, {steps} steps, {} states stored every {} steps ({:.4} per s; the scene asks {})",
        p.duration,
        p.stored_states(steps),
        p.output_interval(),
        p.stored_rate(),
        p.output_rate
    )?;
    outln!("time step      dt = {} s against the limits of SPEC §2.5:", p.dt)?;
    let mut exceeded = false;
    for (name, limit) in dt_limits(&p) {
        let ok = p.dt <= limit;
        exceeded |= !ok;
        outln!("  {name:<44} {limit:.4e} s  {}", if ok { "ok" } else { "EXCEEDED" })?;
    }
    if exceeded {
        outln!("  warning: dt exceeds a stability limit; the run may blow up")?;
    }
    outln!("passes         {}", passes(&p).join(", "))?;
    let health = Health::new(&p, n);
    outln!(
        "health check   speed ≤ {:.4e} m/s, kinetic energy ≤ {:.4e} J, every particle finite and inside",
        health.max_speed,
        health.max_kinetic_energy
    )?;
    for w in f32_warnings(&p) {
        outln!("  warning: {w}")?;
    }
    Ok(())
}

/// The contact time π/ω of the damped spring, ω = √(4mK − b²)/(2m).
fn contact_time(p: &Params) -> f64 {
    let (m, k, xi) = (p.mass, p.wall_stiffness, p.wall_damping_ratio);
    let b = 2.0 * xi * (m * k).sqrt();
    std::f64::consts::PI / ((4.0 * m * k - b * b).sqrt() / (2.0 * m))
}

/// The largest speed and acceleration the scene can expect: the speed of a fall across
/// the box (capped by v_max); the strongest body force.
fn expected_extremes(p: &Params) -> (f64, f64) {
    let height = 2.0 * p.container.half.to_f64().iter().fold(0.0f64, |a, &b| a.max(b));
    let g_max = (0..=100)
        .map(|i| p.timeline.at(p.duration * i as f64 / 100.0).gravity.iter().map(|g| g * g).sum::<f64>().sqrt())
        .fold(0.0, f64::max);
    let central = p.timeline.central_forces().iter().map(|c| c.accel.abs()).fold(0.0, f64::max);
    let fall = (2.0 * g_max.max(central) * height).sqrt();
    let v = p.v_max.map_or(fall, |cap| cap.min(fall));
    (v, g_max.max(central))
}

/// (name, dt bound) for the CFL, force and viscous limits. `h` in these bounds is the
/// smoothing length: the B-spline's h, or half the support of Müller's kernels (their
/// support h plays the role of the B-spline's 2h).
pub fn dt_limits(p: &Params) -> Vec<(String, f64)> {
    let (v, a) = expected_extremes(p);
    let h = match p.kernel {
        KernelSet::Muller => 0.5 * p.support,
        KernelSet::Bspline => p.h,
    };
    let mut out = vec![
        (format!("0.25 h/(c + |v|max), h = {h}, |v|max = {v:.3}"), 0.25 * h / (p.speed_of_sound + v)),
        (format!("0.25 √(h/|a|max), |a|max = {a:.3}"), if a > 0.0 { 0.25 * (h / a).sqrt() } else { f64::INFINITY }),
    ];
    let nu = match p.viscosity {
        Viscosity::Laplacian { mu } => mu / p.rest_density,
        Viscosity::Monaghan { alpha, .. } => alpha * h * p.speed_of_sound / (2.0 * (p.dim as f64 + 2.0)),
    };
    let visc = if nu > 0.0 { 0.125 * h * h / nu } else { f64::INFINITY };
    out.push((format!("0.125 h²/ν, ν = {nu:.3e}"), visc));
    out
}

/// The passes a step of this scene runs, with the terms each includes.
pub fn passes(p: &Params) -> Vec<String> {
    let mut forces = vec!["pressure".to_string()];
    match p.viscosity {
        Viscosity::Laplacian { mu } if mu > 0.0 => forces.push("laplacian viscosity".into()),
        Viscosity::Laplacian { .. } => {}
        Viscosity::Monaghan { .. } => forces.push("monaghan viscosity".into()),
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
        "density".into(),
        format!("forces ({})", forces.join(" + ")),
        format!("integrate ({})", integrate.join(" + ")),
    ]
}
