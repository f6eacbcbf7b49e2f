//! Validation against experiment and theory (docs/model.md, validation): the 2D dam
//! break's surge front against Martin & Moyce (1952) and Koshizuka & Oka (1996) in
//! dimensionless form, Z = x/a against T = t √(2g/a), with the energy balance of the
//! closed box; and a hydrostatic tank: settled height against the initial one, the
//! pressure against ρ0 g (H − y), the compression. The CPU reference runs them (f32).

use super::StudyError;
use crate::drive::start_cpu;
use crate::number::short;
use crate::scene::Scene;
use crate::sim::cpu::CpuSolver;
use crate::sim::diagnostics::Diagnostics;
use crate::sim::params::Params;
use crate::sim::solver::{Solver, SolverError};

/// The shipped validation scenes (scenes/validation-*.toml).
pub const DAM_BREAK_SCENE: &str = include_str!("../../scenes/validation-dam-break-2d.toml");
pub const TANK_SCENE: &str = include_str!("../../scenes/validation-tank-2d.toml");

/// Martin & Moyce (1952), fig. 3, n² = 2, a = 2.25 in, and Koshizuka & Oka (1996),
/// as digitised in PySPH's examples (db_exp_data.py): (T, Z) for T ≤ 3.4.
pub const MARTIN_MOYCE: [(f64, f64); 5] =
    [(0.832, 1.217), (1.219, 1.474), (1.997, 2.292), (2.547, 2.995), (3.345, 4.134)];
pub const KOSHIZUKA_OKA: [(f64, f64); 9] = [
    (0.0, 1.0),
    (0.381, 1.111),
    (0.769, 1.252),
    (1.153, 1.505),
    (1.537, 1.892),
    (1.935, 2.241),
    (2.323, 2.615),
    (2.719, 3.003),
    (3.096, 3.624),
];

/// The data compared with, T ≤ this.
pub const T_COMPARED: f64 = 3.0;

/// One sample of a dam-break run.
#[derive(Clone, Copy, Debug)]
pub struct FrontSample {
    /// T = t √(2g/a).
    pub t: f64,
    /// Z = (front − left wall)/a, the front being the rightmost particle + half a spacing.
    pub z: f64,
    /// (KE + PE − E0)/E0.
    pub energy_gain: f64,
}

#[derive(Clone, Debug)]
pub struct DamBreakReport {
    pub particles: usize,
    /// Column width a, m.
    pub a: f64,
    pub samples: Vec<FrontSample>,
    /// The data compared with: T ≤ this, the lesser of T_COMPARED and the run's end.
    pub compared_to: f64,
    /// RMS of Z − Z_data over the data points with T ≤ `compared_to`, per data set.
    pub rms_martin_moyce: f64,
    pub rms_koshizuka_oka: f64,
    /// max over the samples of (KE + PE − E0)/E0.
    pub max_energy_gain: f64,
}

/// Runs a 2D dam break (the first fluid block is the column, its left side on the
/// container's left wall) to T = `t_end`, sampling `per_unit` times per unit of T.
pub fn dam_break(scene: &Scene, t_end: f64, per_unit: usize) -> Result<DamBreakReport, StudyError> {
    if scene.dimension != 2 {
        return Err(StudyError::Invalid(format!(
            "the dam break is the 2D experiment of Martin & Moyce; this scene is {}D",
            scene.dimension
        )));
    }
    let first = MARTIN_MOYCE[0].0;
    if t_end.is_nan() || t_end < first {
        return Err(StudyError::Invalid(format!(
            "the dam break must run to T ≥ {first} (Martin & Moyce's first point) to be compared, got T = {}",
            short(t_end)
        )));
    }
    let compared_to = t_end.min(T_COMPARED);
    let block = scene
        .fluid
        .block
        .first()
        .ok_or_else(|| StudyError::Invalid("a dam break needs a [[fluid.block]] column".into()))?;
    let a = block.max[0] - block.min[0];
    let left = scene.container.min[0];
    let params = Params::new(scene);
    let g = gravity_magnitude(&params);
    if g <= 0.0 {
        return Err(StudyError::Invalid("a dam break needs gravity".into()));
    }
    let time_scale = (2.0 * g / a).sqrt();
    let half = 0.5 * params.spacing;
    let mut sv = start_cpu::<f32>(scene)?.solver;
    let front = |sv: &CpuSolver<f32>| {
        let x = sv.particles.pos.iter().map(|p| p.x as f64).fold(f64::NEG_INFINITY, f64::max);
        (x + half - left) / a
    };
    let e0 = energy(&diag(&sv));
    // The sample period as the solver keeps it (whole steps); sample k at k periods.
    let period = params.period(1.0 / (per_unit as f64 * time_scale));
    let mut samples = vec![FrontSample { t: 0.0, z: front(&sv), energy_gain: 0.0 }];
    while sv.time() * time_scale < t_end - 1e-9 {
        sv.advance_to(samples.len() as f64 * period).map_err(sim)?;
        let d = diag(&sv);
        if d.non_finite > 0 || d.outside > 0 {
            return Err(diverged(sv.time()));
        }
        samples.push(FrontSample { t: sv.time() * time_scale, z: front(&sv), energy_gain: (energy(&d) - e0) / e0 });
    }
    Ok(DamBreakReport {
        particles: sv.particles.pos.len(),
        a,
        compared_to,
        rms_martin_moyce: rms_against(&samples, &MARTIN_MOYCE, compared_to),
        rms_koshizuka_oka: rms_against(&samples, &KOSHIZUKA_OKA, compared_to),
        max_energy_gain: samples.iter().map(|s| s.energy_gain).fold(0.0, f64::max),
        samples,
    })
}

fn sim(e: SolverError) -> StudyError {
    StudyError::Run { case: "validation".into(), message: e.to_string() }
}

fn diverged(time: f64) -> StudyError {
    StudyError::Run {
        case: "validation".into(),
        message: format!("a particle became non-finite or left the box at t = {time:.4} s"),
    }
}

fn diag(sv: &CpuSolver<f32>) -> Diagnostics {
    let p = &sv.particles;
    Diagnostics::of(&sv.params, sv.time, &p.pos, &p.vel, if sv.step == 0 { &[] } else { &p.density })
}

fn energy(d: &Diagnostics) -> f64 {
    d.kinetic_energy + d.potential_energy
}

fn gravity_magnitude(p: &Params) -> f64 {
    p.timeline.at(0.0).gravity.iter().map(|g| g * g).sum::<f64>().sqrt()
}

/// RMS of the simulated Z (linearly interpolated in T) minus the data, T ≤ `upto`.
pub fn rms_against(samples: &[FrontSample], data: &[(f64, f64)], upto: f64) -> f64 {
    let errs: Vec<f64> = data
        .iter()
        .filter(|(t, _)| *t <= upto)
        .filter_map(|&(t, z)| interpolate(samples, t).map(|zs| zs - z))
        .collect();
    if errs.is_empty() {
        return f64::NAN;
    }
    (errs.iter().map(|e| e * e).sum::<f64>() / errs.len() as f64).sqrt()
}

fn interpolate(samples: &[FrontSample], t: f64) -> Option<f64> {
    let k = samples.partition_point(|s| s.t <= t);
    if k == 0 || k == samples.len() {
        return (k > 0 && (samples[k - 1].t - t).abs() < 1e-9).then(|| samples[k - 1].z);
    }
    let (a, b) = (samples[k - 1], samples[k]);
    Some(a.z + (t - a.t) / (b.t - a.t) * (b.z - a.z))
}

#[derive(Clone, Debug)]
pub struct TankReport {
    pub particles: usize,
    /// Initial and settled (time-averaged) height H = 2 × the centre of mass's height
    /// above the floor.
    pub initial_height: f64,
    pub settled_height: f64,
    /// Mean time-averaged pressure of the bottom layer, against the floor's ρ0 g H and
    /// against ρ0 g (H − y) at the layer's own height (the layer reads the former: its
    /// wall force stands for the pressure at the wall).
    pub floor_pressure: f64,
    pub floor_pressure_expected: f64,
    pub layer_pressure_expected: f64,
    /// RMS of p − ρ0 g (H − y) over the particles below H − 2 supports, relative to
    /// ρ0 g H.
    pub interior_pressure_rms: f64,
    /// Mean compression averaged over the window, and its largest value in it.
    pub mean_compression: f64,
    pub max_compression: f64,
}

/// Lets a tank settle for `seconds`, then averages each particle's height and pressure
/// over `window` more seconds (WCSPH pressures carry acoustic noise) and compares them
/// with hydrostatics.
pub fn tank(scene: &Scene, seconds: f64, window: f64) -> Result<TankReport, StudyError> {
    let params = Params::new(scene);
    let g = gravity_magnitude(&params);
    let floor = scene.container.min[1];
    let mut sv = start_cpu::<f32>(scene)?.solver;
    let height = |sv: &CpuSolver<f32>| 2.0 * (diag(sv).centre_of_mass[1] - floor);
    let initial_height = height(&sv);
    let settled = params.end_time(seconds);
    sv.advance_to(settled).map_err(sim)?;
    let n = sv.particles.pos.len();
    let (mut y_sum, mut p_sum) = (vec![0.0; n], vec![0.0; n]);
    let (mut heights, mut compression, mut max_compression) = (0.0, 0.0, 0.0f64);
    // Every step of the window (a period: at least one step) is a sample.
    let end = settled + params.period(window);
    let mut samples = 0u64;
    while sv.time() < end - 1e-9 {
        sv.advance(1).map_err(sim)?;
        samples += 1;
        let p = &sv.particles;
        for ((x, &pr), &id) in p.pos.iter().zip(&p.pressure).zip(&p.id) {
            y_sum[id as usize] += x.y as f64 - floor;
            p_sum[id as usize] += pr as f64;
        }
        let d = diag(&sv);
        if d.non_finite > 0 || d.outside > 0 {
            return Err(diverged(sv.time()));
        }
        heights += height(&sv);
        compression += d.mean_compression;
        max_compression = max_compression.max(d.max_compression);
    }
    let m = samples as f64;
    let settled_height = heights / m;
    let p = &sv.params;
    let (rho0, dx, support) = (p.rest_density, p.spacing, p.support);
    let hydro = |y: f64| rho0 * g * (settled_height - y);
    let (mut floor_sum, mut layer_expected, mut floor_n) = (0.0, 0.0, 0usize);
    let (mut sq, mut count) = (0.0, 0usize);
    for (y, pr) in y_sum.iter().zip(&p_sum).map(|(y, pr)| (y / m, pr / m)) {
        if y < dx {
            floor_sum += pr;
            layer_expected += hydro(y);
            floor_n += 1;
        }
        if y < settled_height - 2.0 * support {
            sq += (pr - hydro(y)).powi(2);
            count += 1;
        }
    }
    if floor_n == 0 || count == 0 {
        return Err(StudyError::Invalid("the tank is too shallow to compare pressures".into()));
    }
    Ok(TankReport {
        particles: n,
        initial_height,
        settled_height,
        floor_pressure: floor_sum / floor_n as f64,
        floor_pressure_expected: hydro(0.0),
        layer_pressure_expected: layer_expected / floor_n as f64,
        interior_pressure_rms: (sq / count as f64).sqrt() / (rho0 * g * settled_height),
        mean_compression: compression / m,
        max_compression,
    })
}
