//! Error against run time: each case changes one numerical choice of a base scene (time
//! step, resolution, kernel family, precision, backend), runs to the same sample times,
//! and is compared with a reference run — the CPU in f64 at the finest time step and
//! resolution — on quantities that survive a change of resolution:
//!
//! - `com`: RMS over the samples of the distance between the centres of mass, m;
//! - `profile`: RMS over samples and bins of the difference in the fluid's volume
//!   profile along x (volume per bin over the bin's cross-section: a depth, m), which
//!   follows the free surface without needing a surface;
//! - `density`: mean over the samples of the difference in mean |ρ − ρ0|/ρ0.
//!
//! Wall time is the time the case's solver took to step, with the health check on the
//! way, excluding set-up and the readbacks of the observables. A case that
//! leaves the container or turns non-finite is reported unstable with infinite errors.

use super::{StudyError, vary};
use crate::drive::{Choice, DriveError, Engine, Quiet, Started, advance_to, start};
use crate::gpu::Context;
use crate::scene::KernelSet;
use crate::scene::Scene;
use std::ops::ControlFlow;
use std::sync::Arc;

/// Bins of the volume profile along x.
pub const PROFILE_BINS: usize = 16;

/// Which choice a case varies.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Knob {
    Dt,
    Resolution,
    Kernel,
    Precision,
    Backend,
}

impl Knob {
    pub const ALL: [Knob; 5] = [Knob::Dt, Knob::Resolution, Knob::Kernel, Knob::Precision, Knob::Backend];

    pub fn name(self) -> &'static str {
        match self {
            Knob::Dt => "dt",
            Knob::Resolution => "resolution",
            Knob::Kernel => "kernel",
            Knob::Precision => "precision",
            Knob::Backend => "backend",
        }
    }
}

/// What to sweep and how far to run.
#[derive(Clone, Debug)]
pub struct ErrorStudy {
    pub base: Scene,
    /// Simulated time of every case, s.
    pub until: f64,
    /// Sample times: `samples` evenly spaced in (0, until].
    pub samples: usize,
    pub knobs: Vec<Knob>,
    /// Time-step factors of the dt series (the base dt times each); the reference runs
    /// at half the smallest.
    pub dt_factors: Vec<f64>,
    /// Spacing factors of the resolution series (≥ 1: the base is the finest).
    pub spacing_factors: Vec<f64>,
}

impl ErrorStudy {
    pub fn new(base: Scene, until: f64) -> Self {
        Self {
            base,
            until,
            samples: 8,
            knobs: Knob::ALL.to_vec(),
            dt_factors: vec![1.0, 0.5, 0.25],
            spacing_factors: vec![2.0, 1.5, 1.0],
        }
    }
}

/// One run of the study.
#[derive(Clone, Debug)]
pub struct Case {
    pub knob: Option<Knob>,
    pub label: String,
    pub scene: Scene,
    pub engine: Engine,
}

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

/// A case's errors against the reference.
#[derive(Clone, Debug)]
pub struct Row {
    pub knob: String,
    pub label: String,
    pub engine: &'static str,
    pub particles: usize,
    pub dt: f64,
    pub steps: u64,
    pub wall_s: f64,
    pub com: f64,
    pub profile: f64,
    pub density: f64,
    pub unstable: Option<String>,
}

/// The reference case (CPU f64, finest dt and resolution) and the sweep's cases.
pub fn cases(study: &ErrorStudy) -> Result<(Case, Vec<Case>), StudyError> {
    if study.dt_factors.iter().chain(&study.spacing_factors).any(|&f| !(f.is_finite() && f > 0.0)) {
        return Err(StudyError::Invalid("dt and spacing factors must be finite and > 0".into()));
    }
    if study.spacing_factors.iter().any(|&f| f < 1.0) {
        return Err(StudyError::Invalid("spacing factors must be ≥ 1 (the base scene is the finest)".into()));
    }
    let b = &study.base;
    let finest = study.dt_factors.iter().copied().fold(1.0, f64::min);
    let reference = Case {
        knob: None,
        label: format!("reference: cpu f64, dt = {:.3e}", b.dt * finest / 2.0),
        scene: vary::with_dt(b, b.dt * finest / 2.0)?,
        engine: Engine::CpuF64,
    };
    let mut out = Vec::new();
    let case = |knob, label: String, scene, engine| Case { knob: Some(knob), label, scene, engine };
    for &knob in &study.knobs {
        match knob {
            Knob::Dt => {
                for &f in &study.dt_factors {
                    let dt = b.dt * f;
                    out.push(case(knob, format!("dt = {dt:.3e}"), vary::with_dt(b, dt)?, Engine::CpuF64));
                }
            }
            Knob::Resolution => {
                for &f in &study.spacing_factors {
                    let s = vary::with_resolution(b, f)?;
                    let label = format!("spacing = {:.4}", s.fluid.spacing);
                    out.push(case(knob, label, s, Engine::CpuF64));
                }
            }
            Knob::Kernel => {
                for k in [KernelSet::Muller, KernelSet::Bspline] {
                    let label = format!("{k:?}").to_lowercase();
                    out.push(case(knob, label, vary::with_kernel(b, k)?, Engine::CpuF64));
                }
            }
            Knob::Precision => {
                for e in [Engine::CpuF32, Engine::CpuF64] {
                    out.push(case(knob, e.name().into(), b.clone(), e));
                }
            }
            Knob::Backend => {
                for e in [Engine::CpuF32, Engine::Gpu] {
                    out.push(case(knob, e.name().into(), b.clone(), e));
                }
            }
        }
    }
    Ok((reference, out))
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
        knob: case.knob.map_or("reference", Knob::name).to_string(),
        label: case.label.clone(),
        engine: case.engine.name(),
        particles: t.particles,
        dt: case.scene.dt,
        steps: t.steps,
        wall_s: t.wall_s,
        com: pick(rms(com, n)),
        profile: pick(rms(prof, n * PROFILE_BINS)),
        density: pick(if n == 0 { f64::INFINITY } else { dens / n as f64 }),
        unstable,
    }
}

/// Runs the whole study, calling `progress` after each case with its row; a `Break`
/// from it stops the study there (the rows so far are returned).
pub fn run(
    study: &ErrorStudy,
    ctx: Option<&Arc<Context>>,
    progress: &mut dyn FnMut(&Row) -> ControlFlow<()>,
) -> Result<Vec<Row>, StudyError> {
    if !(study.until.is_finite() && study.until > 0.0) || study.samples == 0 {
        return Err(StudyError::Invalid("the study needs a time > 0 and at least one sample".into()));
    }
    let (reference, cases) = cases(study)?;
    let r = trace(&reference, study, ctx)?;
    if let Some(why) = &r.unstable {
        return Err(StudyError::Run {
            case: reference.label.clone(),
            message: format!("the reference is unstable {why}"),
        });
    }
    let mut rows = vec![compare(&reference, &r, &r)];
    if progress(&rows[0]).is_break() {
        return Ok(rows);
    }
    for c in &cases {
        let row = compare(c, &trace(c, study, ctx)?, &r);
        let flow = progress(&row);
        rows.push(row);
        if flow.is_break() {
            break;
        }
    }
    Ok(rows)
}

/// The rows as CSV.
pub fn csv(rows: &[Row]) -> String {
    let mut s = String::from("knob,label,engine,particles,dt,steps,wall_s,com_m,profile_m,density,unstable\n");
    for r in rows {
        s.push_str(&format!(
            "{},\"{}\",{},{},{:e},{},{:.4},{:e},{:e},{:e},\"{}\"\n",
            r.knob,
            r.label,
            r.engine,
            r.particles,
            r.dt,
            r.steps,
            r.wall_s,
            r.com,
            r.profile,
            r.density,
            r.unstable.as_deref().unwrap_or("")
        ));
    }
    s
}

/// The rows as a markdown table.
pub fn markdown(rows: &[Row]) -> String {
    let mut s = String::from(
        "| knob | case | engine | particles | steps | wall s | com error m | profile error m | density error |\n\
         |---|---|---|---:|---:|---:|---:|---:|---:|\n",
    );
    for r in rows {
        let case = match &r.unstable {
            Some(why) => format!("{} (unstable {why})", r.label),
            None => r.label.clone(),
        };
        s.push_str(&format!(
            "| {} | {case} | {} | {} | {} | {:.2} | {:.3e} | {:.3e} | {:.3e} |\n",
            r.knob, r.engine, r.particles, r.steps, r.wall_s, r.com, r.profile, r.density
        ));
    }
    s
}
