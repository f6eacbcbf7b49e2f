//! A case's run sampled on the study's observables, and its errors against the
//! reference's (the measures: the module above).

use super::{Case, ErrorStudy, Row};
use crate::drive::{Choice, DriveError, Quiet, Started, advance_to, start};
use crate::gpu::Context;
use crate::study::StudyError;
use std::sync::Arc;

/// Bins of the volume profile along x.
pub const PROFILE_BINS: usize = 16;

/// The observables of a run at the sample times.
#[derive(Clone, Debug, Default)]
pub struct Trace {
    pub times: Vec<f64>,
    pub com: Vec<[f64; 3]>,
    pub profile: Vec<[f64; PROFILE_BINS]>,
    /// Mean compression max(ρ/ρ0 − 1, 0) (docs/model.md, metrics).
    pub density_error: Vec<f64>,
    pub particles: usize,
    pub steps: u64,
    pub wall_s: f64,
    /// Why the run stopped early, if it did.
    pub unstable: Option<String>,
}

/// What a case is sampled on at one time: centre of mass, volume profile, mean
/// compression.
#[derive(Clone, Copy)]
struct Sample {
    time: f64,
    com: [f64; 3],
    profile: [f64; PROFILE_BINS],
    density_error: f64,
}

impl Sample {
    /// `a` and `b` mixed linearly to the time `t` between them.
    fn lerp(a: &Sample, b: &Sample, t: f64) -> Sample {
        let w = if b.time > a.time { ((t - a.time) / (b.time - a.time)).clamp(0.0, 1.0) } else { 0.0 };
        let mix = |x: f64, y: f64| x + w * (y - x);
        Sample {
            time: t,
            com: std::array::from_fn(|k| mix(a.com[k], b.com[k])),
            profile: std::array::from_fn(|k| mix(a.profile[k], b.profile[k])),
            density_error: mix(a.density_error, b.density_error),
        }
    }
}

/// Runs a case to each sample time and records its observables there: a sample time
/// that is not a whole number of the case's steps is read between the steps before
/// and after it, linearly (an error of order dt², where the nearest step's would be
/// of order dt and read as the case's error).
pub fn trace(case: &Case, study: &ErrorStudy, ctx: Option<&Arc<Context>>) -> Result<Trace, StudyError> {
    let err = |e: DriveError| StudyError::Run { case: case.label.clone(), message: e.to_string() };
    let mut run = start(&case.scene, Choice::Only(case.engine), ctx).map_err(err)?;
    let params = run.params.clone();
    let particle_volume = params.mass / params.rest_density;
    let (x0, width) = (params.container.centre.to_f64()[0] - params.container.half.to_f64()[0], {
        2.0 * params.container.half.to_f64()[0]
    });
    let section = if params.dim == 3 { 2.0 * params.container.half.to_f64()[2] } else { 1.0 };
    let bin = width / PROFILE_BINS as f64;
    let observe = |run: &mut Started| -> Result<Sample, DriveError> {
        let d = run.solver.diagnostics()?;
        let state = run.solver.state()?;
        let mut profile = [0.0; PROFILE_BINS];
        for p in &state.pos {
            let b = (((f64::from(p[0]) - x0) / bin).floor().max(0.0) as usize).min(PROFILE_BINS - 1);
            profile[b] += particle_volume / (bin * section);
        }
        Ok(Sample { time: run.solver.time(), com: d.centre_of_mass, profile, density_error: d.mean_compression })
    };
    let mut t = Trace { particles: run.particles, ..Default::default() };
    let mut wall = 0.0;
    for k in 1..=study.samples {
        let at = study.until * k as f64 / study.samples as f64;
        // The health check of `sphview run` (src/sim/health/) at every output time
        // on the way, so both call the same runs unstable.
        let sample = advance_to(&mut run, at, &mut Quiet).and_then(|secs| {
            wall += secs;
            let before = observe(&mut run)?;
            if before.time >= at - 1e-12 {
                return Ok(before);
            }
            // Only a fixed-dt solver stops short of `at` (one whose step varies lands
            // on it): its next step, dt later, is the one after.
            wall += advance_to(&mut run, before.time + params.dt, &mut Quiet)?;
            Ok(Sample::lerp(&before, &observe(&mut run)?, at))
        });
        let sample = match sample {
            Ok(s) => s,
            Err(DriveError::Health(e)) => {
                t.unstable = Some(e.to_string());
                break;
            }
            Err(e) => return Err(err(e)),
        };
        t.times.push(sample.time);
        t.com.push(sample.com);
        t.profile.push(sample.profile);
        t.density_error.push(sample.density_error);
    }
    t.steps = run.solver.steps();
    t.wall_s = wall;
    Ok(t)
}

/// A case's row: its errors against the reference trace.
pub fn compare(case: &Case, t: &Trace, reference: &Trace) -> Row {
    let n = t.times.len().min(reference.times.len());
    let rms = |sq: f64, count: usize| if count == 0 { f64::INFINITY } else { (sq / count as f64).sqrt() };
    let (mut com, mut prof, mut dens) = (0.0, 0.0, 0.0);
    for i in 0..n {
        com += (0..3).map(|k| (t.com[i][k] - reference.com[i][k]).powi(2)).sum::<f64>();
        prof += (0..PROFILE_BINS).map(|b| (t.profile[i][b] - reference.profile[i][b]).powi(2)).sum::<f64>();
        dens += (t.density_error[i] - reference.density_error[i]).abs();
    }
    let unstable = t.unstable.clone();
    let bad = unstable.is_some() || n == 0;
    let pick = |v: f64| if bad { f64::INFINITY } else { v };
    Row {
        knob: case.series().to_string(),
        label: case.label.clone(),
        engine: case.engine.name(),
        particles: t.particles,
        spacing: case.scene.fluid.spacing,
        dt: case.scene.dt,
        steps: t.steps,
        wall_s: t.wall_s,
        compression: pick(t.density_error[..n].iter().sum::<f64>() / n.max(1) as f64),
        com: pick(rms(com, n)),
        profile: pick(rms(prof, n * PROFILE_BINS)),
        density: pick(if n == 0 { f64::INFINITY } else { dens / n as f64 }),
        unstable,
    }
}
