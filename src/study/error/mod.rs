//! Error against run time: each case changes one numerical choice of a base scene (time
//! step, resolution, kernel family, precision, backend, solver), runs to the same sample
//! times, and is compared with a reference run finer than every case in dt and in
//! resolution — the CPU in f64 at half the base spacing (the finest of the resolution
//! series) and half the smallest dt of any case — on quantities that survive a change of
//! resolution:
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
//! [`order`] gives each series' observed order of convergence; [`report`] writes the rows.

pub mod order;
pub mod report;
mod trace;

pub use report::{csv, markdown};
pub use trace::{PROFILE_BINS, Trace, compare, trace};

use super::{StudyError, vary};
use crate::drive::Engine;
use crate::gpu::Context;
use crate::scene::{KernelSet, Scene, SolverKind};
use std::ops::ControlFlow;
use std::sync::Arc;

/// Which choice a case varies.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Knob {
    Dt,
    Resolution,
    Kernel,
    Precision,
    Backend,
    /// WCSPH at a few EOS stiffnesses, each followed by DFSPH at its density error.
    Solver,
}

impl Knob {
    pub const ALL: [Knob; 6] = [Knob::Dt, Knob::Resolution, Knob::Kernel, Knob::Precision, Knob::Backend, Knob::Solver];

    pub fn name(self) -> &'static str {
        match self {
            Knob::Dt => "dt",
            Knob::Resolution => "resolution",
            Knob::Kernel => "kernel",
            Knob::Precision => "precision",
            Knob::Backend => "backend",
            Knob::Solver => "solver",
        }
    }
}

/// The rows' knob names of the solver's two series (one line each in the plot).
pub const WCSPH: &str = "solver wcsph";
pub const DFSPH: &str = "solver dfsph";

/// What to sweep and how far to run.
#[derive(Clone, Debug)]
pub struct ErrorStudy {
    pub base: Scene,
    /// Simulated time of every case, s.
    pub until: f64,
    /// Sample times: `samples` evenly spaced in (0, until].
    pub samples: usize,
    pub knobs: Vec<Knob>,
    /// Time-step factors of the dt series (the base dt times each).
    pub dt_factors: Vec<f64>,
    /// Spacing factors of the resolution series (≥ 1: the base is the finest; the
    /// reference is at half its spacing).
    pub spacing_factors: Vec<f64>,
    /// EOS stiffness factors of the solver's WCSPH series (dt shortened to keep the CFL
    /// number): each gives a density error at which DFSPH is run.
    pub stiffness_factors: Vec<f64>,
}

impl ErrorStudy {
    pub fn new(base: Scene, until: f64) -> Self {
        Self {
            base,
            until,
            samples: 8,
            knobs: Knob::ALL.to_vec(),
            dt_factors: vec![1.0, 0.5, 0.25],
            spacing_factors: vec![2.0, 1.25, 1.0],
            stiffness_factors: vec![1.0, 4.0],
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

impl Case {
    /// The row's knob name: the solver's cases by their solver.
    fn series(&self) -> &'static str {
        match self.knob {
            None => "reference",
            Some(Knob::Solver) if self.scene.sph.solver == SolverKind::Dfsph => DFSPH,
            Some(Knob::Solver) => WCSPH,
            Some(k) => k.name(),
        }
    }
}

/// A case's errors against the reference.
#[derive(Clone, Debug)]
pub struct Row {
    pub knob: String,
    pub label: String,
    pub engine: &'static str,
    pub particles: usize,
    /// Lattice spacing, m.
    pub spacing: f64,
    /// The time step, s (DFSPH's largest).
    pub dt: f64,
    pub steps: u64,
    pub wall_s: f64,
    /// The case's own mean compression, averaged over the samples.
    pub compression: f64,
    pub com: f64,
    pub profile: f64,
    pub density: f64,
    pub unstable: Option<String>,
}

/// The reference case and the sweep's cases (the solver's DFSPH cases follow from the
/// WCSPH runs: [`run`] makes them).
pub fn cases(study: &ErrorStudy) -> Result<(Case, Vec<Case>), StudyError> {
    let factors = study.dt_factors.iter().chain(&study.spacing_factors).chain(&study.stiffness_factors);
    if factors.clone().any(|&f| !(f.is_finite() && f > 0.0)) {
        return Err(StudyError::Invalid("dt, spacing and stiffness factors must be finite and > 0".into()));
    }
    if study.spacing_factors.iter().any(|&f| f < 1.0) {
        return Err(StudyError::Invalid("spacing factors must be ≥ 1 (the base scene is the finest)".into()));
    }
    let b = &study.base;
    let mut out = Vec::new();
    let case = |knob, label: String, scene, engine| Case { knob: Some(knob), label, scene, engine };
    for &knob in &study.knobs {
        match knob {
            Knob::Dt => {
                for &f in &study.dt_factors {
                    let dt = b.dt * f;
                    out.push(case(knob, format!("dt = {dt:.3e} s"), vary::with_dt(b, dt)?, Engine::CpuF64));
                }
            }
            Knob::Resolution => {
                for &f in &study.spacing_factors {
                    let s = vary::with_resolution(b, f)?;
                    let label = format!("spacing = {:.4} m", s.fluid.spacing);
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
            Knob::Solver => {
                if b.sph.solver != SolverKind::Wcsph {
                    return Err(StudyError::Invalid("the solver series starts from a WCSPH base scene".into()));
                }
                for &f in &study.stiffness_factors {
                    let label = format!("wcsph, EOS × {f}");
                    out.push(case(knob, label, vary::with_stiffness(b, f)?, Engine::CpuF64));
                }
            }
        }
    }
    // Finer than every case: half the finest spacing, and half the smallest fixed dt
    // and of the base dt scaled to that spacing (its CFL bound there).
    let smallest = out.iter().map(|c| c.scene.dt).fold(b.dt / 2.0, f64::min);
    let fine = vary::with_resolution(b, 0.5)?;
    let dt = smallest / 2.0;
    let reference = Case {
        knob: None,
        label: format!("reference: spacing = {:.4} m, dt = {dt:.3e} s", fine.fluid.spacing),
        scene: vary::with_dt(&fine, dt)?,
        engine: Engine::CpuF64,
    };
    Ok((reference, out))
}

/// The DFSPH case at the density error a WCSPH case's row measured: DFSPH's mean
/// compression is not its tolerance, so the tolerance starts at the target and is
/// scaled by target / measured up to twice more, and the run nearest the target (by
/// ratio) is kept. Where the least two iterations a step already hold the compression
/// below the target (a looser tolerance changes nothing), DFSPH is kept at that floor,
/// below WCSPH's density error.
fn dfsph_at(study: &ErrorStudy, wcsph: &Row, reference: &Trace, ctx: Option<&Arc<Context>>) -> Result<Row, StudyError> {
    let target = wcsph.compression;
    let off = |r: &Row| (r.compression / target).ln().abs();
    let run_at = |tolerance: f64| -> Result<(f64, Row), StudyError> {
        let tolerance = tolerance.clamp(1e-6, 0.1);
        let case = Case {
            knob: Some(Knob::Solver),
            label: format!("dfsph, tolerance = {tolerance:.2e}"),
            scene: vary::with_dfsph(&study.base, tolerance)?,
            engine: Engine::CpuF64,
        };
        Ok((tolerance, compare(&case, &trace(&case, study, ctx)?, reference)))
    };
    let (mut tolerance, mut last) = run_at(target)?;
    let mut best = last.clone();
    for _ in 0..2 {
        if !(last.compression.is_finite() && last.compression > 0.0) || off(&last) < 1.2f64.ln() {
            break;
        }
        let before = last.compression;
        (tolerance, last) = run_at(tolerance * target / before)?;
        if off(&last) < off(&best) {
            best = last.clone();
        }
        // At its floor (the least two iterations hold it below any looser tolerance).
        if (last.compression / before - 1.0).abs() < 0.01 {
            break;
        }
    }
    Ok(best)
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
    let mut rows = Vec::new();
    let mut emit = |row: Row, rows: &mut Vec<Row>| {
        let flow = progress(&row);
        rows.push(row);
        flow.is_break()
    };
    if emit(compare(&reference, &r, &r), &mut rows) {
        return Ok(rows);
    }
    for c in &cases {
        let row = compare(c, &trace(c, study, ctx)?, &r);
        // The WCSPH solver case is followed by DFSPH at its density error.
        let twin = (c.series() == WCSPH && row.compression.is_finite() && row.compression > 0.0)
            .then(|| dfsph_at(study, &row, &r, ctx))
            .transpose()?;
        if emit(row, &mut rows) || twin.is_some_and(|t| emit(t, &mut rows)) {
            break;
        }
    }
    Ok(rows)
}
