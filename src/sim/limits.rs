//! Time-step limits of a scene (docs/model.md, time integration): the CFL, body-force
//! and viscous bounds against which `check` judges dt and the stability study scales
//! it, and the speed above which a run breaks the CFL bound it was started under.

use crate::scene::KernelSet;
use crate::scene::Viscosity;
use crate::sim::params::Params;

/// The smoothing length of the limits: the B-spline's h, or half of Müller's support
/// (their support plays the role of the B-spline's 2h).
pub fn smoothing_length(p: &Params) -> f64 {
    match p.kernel {
        KernelSet::Muller => 0.5 * p.support,
        KernelSet::Bspline => p.h,
    }
}

/// The largest speed and acceleration the scene can expect: v_max when set (it clamps
/// any faster start), else the faster of a fall across the box and the shapes' initial
/// velocities; the strongest body force.
fn expected_extremes(p: &Params) -> (f64, f64) {
    let height = 2.0 * p.container.half.to_f64().iter().fold(0.0f64, |a, &b| a.max(b));
    let g_max = (0..=100)
        .map(|i| p.timeline.at(p.duration * i as f64 / 100.0).gravity.iter().map(|g| g * g).sum::<f64>().sqrt())
        .fold(0.0, f64::max);
    let central = p.timeline.central_forces().iter().map(|c| c.accel.abs()).fold(0.0, f64::max);
    let fall = (2.0 * g_max.max(central) * height).sqrt();
    (p.v_max.unwrap_or(fall.max(p.initial_speed)), g_max.max(central))
}

/// (name, dt bound) for the CFL, force and viscous limits.
pub fn dt_limits(p: &Params) -> Vec<(String, f64)> {
    let (v, a) = expected_extremes(p);
    let h = smoothing_length(p);
    let force =
        (format!("0.25 √(h/|a|max), |a|max = {a:.3}"), if a > 0.0 { 0.25 * (h / a).sqrt() } else { f64::INFINITY });
    // DFSPH picks each step by its own CFL rule; dt is only its largest.
    let mut out = match &p.dfsph {
        Some(_) => vec![force],
        None => {
            vec![(format!("0.25 h/(c + |v|max), h = {h}, |v|max = {v:.3}"), 0.25 * h / (p.speed_of_sound + v)), force]
        }
    };
    let nu = kinematic_viscosity(p);
    let visc = if nu > 0.0 { 0.125 * h * h / nu } else { f64::INFINITY };
    out.push((format!("0.125 h²/ν, ν = {nu:.3e}"), visc));
    out
}

/// The kinematic viscosity ν of the scene's viscosity, m²/s: μ/ρ0, or Monaghan's
/// α h c0 / (2 (d + 2)) (its continuum limit).
pub fn kinematic_viscosity(p: &Params) -> f64 {
    match p.viscosity {
        Viscosity::Laplacian { mu } => mu / p.rest_density,
        Viscosity::Monaghan { alpha, .. } => {
            alpha * smoothing_length(p) * p.speed_of_sound / (2.0 * (p.dim as f64 + 2.0))
        }
    }
}

/// The largest speed the scene can expect, m/s (as the CFL bound assumes it).
pub fn speed_bound(p: &Params) -> f64 {
    expected_extremes(p).0
}

/// The smallest of the limits: the largest stable dt the scene's own bounds allow.
pub fn dt_limit(p: &Params) -> f64 {
    dt_limits(p).iter().map(|(_, l)| *l).fold(f64::INFINITY, f64::min)
}
