//! The health-checked loop: a started run advanced from output time to output time by
//! the simulated time its solver reports (never steps × dt, so a solver whose step
//! varies is driven the same way), its health checked at every output time and at the
//! end (docs/health.md), its states stored as they are made, progress and interruption
//! handled by the caller's [`Watch`].

use super::{DriveError, Started};
use crate::io::run_file::{Ending, RunEnd, RunWriter};
use crate::number::short;
use crate::scene::MAX_STEPS;
use crate::sim::health::HealthError;
use crate::sim::health::log::CHECK_EVERY;
use crate::sim::params::Params;
use crate::sim::solver::Solver;
use crate::sim::state::State;
use web_time::Instant;

/// Tolerance of "reached a time", s (that of "the state at T").
const TOLERANCE: f64 = 1e-9;

/// What the caller sees of the run as it goes: progress, interruption, warnings.
pub trait Watch {
    /// After each stretch, and once before the first: simulated seconds `done` of
    /// `total` in this drive, and the solver's time now.
    fn progress(&mut self, _done: f64, _total: f64, _time: f64) {}
    /// Whether to stop after the current stretch (Ctrl-C).
    fn interrupted(&self) -> bool {
        false
    }
    /// A warning for the user (a damaged stored run, a state cut short).
    fn note(&mut self, _line: &str) {}
}

/// A watch that shows nothing and never interrupts.
pub struct Quiet;

impl Watch for Quiet {}

/// Why a run stopped before the time it was asked for.
#[derive(Clone, Debug, PartialEq)]
pub enum Stop {
    Health(HealthError),
    Interrupted,
}

impl Stop {
    /// The stop as an error, for callers that cannot go on without the rest of the run.
    pub fn into_error(self, time: f64) -> DriveError {
        match self {
            Stop::Health(e) => DriveError::Health(e),
            Stop::Interrupted => DriveError::Interrupted { time },
        }
    }
}

/// How a drive ended.
#[derive(Clone, Debug)]
pub struct Driven {
    /// `None` when the run reached the time asked for.
    pub stop: Option<Stop>,
    /// States stored (or passed on) at output times.
    pub states: usize,
    /// Wall seconds of stepping, checks and storing.
    pub wall: f64,
}

/// What the loop passes to its caller after each stretch.
pub struct Tick<'a> {
    /// Simulated seconds advanced in this drive so far, of `total`.
    pub done: f64,
    pub total: f64,
    /// At an output time: its index k among the run's output times (at
    /// [`Params::output_time`](crate::sim::params::Params::output_time)`(k)`).
    pub output: Option<u64>,
    /// Whether the drive has reached its end (the last tick, unless it stops first).
    pub end: bool,
    /// At an output time: the state read back and its index among the states kept.
    pub state: Option<(usize, &'a State)>,
}

/// Where the states at output times go: read back for `each` when `states` is set,
/// appended to `file` when there is one (which then gets its end record).
#[derive(Default)]
pub struct Outputs<'a> {
    pub states: bool,
    pub file: Option<&'a mut RunWriter>,
}

/// Refuses a drive from `from` to `until` (s) of more than [`MAX_STEPS`] steps, before
/// it starts (callers that replace files check it before they do).
pub fn check_steps(params: &Params, from: f64, until: f64) -> Result<(), DriveError> {
    let steps = (params.state_time(until) - from).max(0.0) / params.dt;
    if steps > MAX_STEPS as f64 {
        return Err(DriveError::Invalid(format!(
            "simulating to t = {} s is {} steps of dt = {} s, over the limit of {MAX_STEPS} steps",
            short(until),
            short(steps),
            short(params.dt)
        )));
    }
    Ok(())
}

/// Advances `run` to the state at `until` (absolute simulated time, s; the solver's
/// [`Solver::advance_to`] says where it lands), output time by output time. The initial
/// state (step 0), every state at an output time and the last one are checked, and
/// those at output times kept (output times count from the run's start, so a drive that
/// resumes where another ended, or between two output times, keeps its output times,
/// and does not see the state it starts from again); a state that fails is not kept,
/// and the run stops there. `each` sees the solver after every stretch.
pub fn drive<S: Solver + ?Sized>(
    run: &mut Started<S>,
    until: f64,
    mut out: Outputs<'_>,
    watch: &mut dyn Watch,
    each: &mut dyn FnMut(&mut S, Tick<'_>) -> Result<(), DriveError>,
) -> Result<Driven, DriveError> {
    let keep = out.states || out.file.is_some();
    let start = Instant::now();
    let from = run.solver.time();
    let end = run.params.state_time(until).max(from);
    let total = end - from;
    check_steps(&run.params, from, until)?;
    let reached = |t: f64| t >= end - TOLERANCE;
    let mut kept = 0;
    // Checks the state now; at an output time keeps it and passes it on.
    let mut visit =
        |run: &mut Started<S>, output: Option<u64>, watch: &mut dyn Watch| -> Result<Option<Stop>, DriveError> {
            if let Err(e) = run.check()? {
                return Ok(Some(Stop::Health(e)));
            }
            for e in run.waived.drain(..) {
                watch.note(&format!("warning: going on as the scene allows: {e}"));
            }
            if let Some(w) = run.rules.warning() {
                watch.note(&w);
            }
            let state = if output.is_some() && keep { Some(run.solver.state()?) } else { None };
            if let (Some(file), Some(s)) = (out.file.as_deref_mut(), &state) {
                file.append(s)?;
            }
            let now = run.solver.time();
            let tick =
                Tick { done: now - from, total, output, end: reached(now), state: state.as_ref().map(|s| (kept, s)) };
            each(&mut run.solver, tick)?;
            kept += usize::from(state.is_some());
            Ok(None)
        };
    watch.progress(0.0, total, from);
    let mut stop = if run.solver.steps() == 0 { visit(run, Some(0), watch)? } else { None };
    // The first output time after the start.
    let mut next = run.params.outputs_until(from);
    while stop.is_none() && !reached(run.solver.time()) {
        if watch.interrupted() {
            stop = Some(Stop::Interrupted);
            break;
        }
        let at = run.params.output_time(next);
        let target = if at <= end + TOLERANCE { at } else { end };
        // Checked at least every CHECK_EVERY steps, so the health log never fills.
        let step = run.params.dfsph.as_ref().and_then(|d| d.dt_min).unwrap_or(run.params.dt);
        let short_of = run.solver.time() + CHECK_EVERY as f64 * step;
        let output = at <= end + TOLERANCE && short_of >= target;
        run.solver.advance_to(target.min(short_of))?;
        stop = visit(run, output.then_some(next), watch)?;
        next += u64::from(output);
        let now = run.solver.time();
        watch.progress(now - from, total, now);
    }
    if let Some(file) = out.file {
        let ending = match &stop {
            None => Ending::Planned,
            Some(Stop::Health(e)) => Ending::Stopped(e.to_string()),
            Some(Stop::Interrupted) => Ending::Interrupted,
        };
        file.finish(&RunEnd { ending, time: run.solver.time(), step: run.solver.steps() })?;
    }
    Ok(Driven { stop, states: kept, wall: start.elapsed().as_secs_f64() })
}

/// Advances `run` to the state at `t` (nothing when it is there or past it), with its
/// health checked at every output time; a failed check or an interrupt is an error.
/// Returns the wall seconds it took.
pub fn advance_to<S: Solver + ?Sized>(run: &mut Started<S>, t: f64, watch: &mut dyn Watch) -> Result<f64, DriveError> {
    let driven = drive(run, t, Outputs::default(), watch, &mut |_, _| Ok(()))?;
    match driven.stop {
        None => Ok(driven.wall),
        Some(stop) => Err(stop.into_error(run.solver.time())),
    }
}
