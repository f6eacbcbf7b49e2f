//! The health-checked loop: a started run advanced in output intervals, its health
//! checked at every output time and at the end (docs/health.md), its states stored as
//! they are made, progress and interruption handled by the caller's [`Watch`].

use super::{DriveError, Started};
use crate::io::run_file::{Ending, RunEnd, RunWriter};
use crate::sim::health::HealthError;
use crate::sim::solver::Solver;
use crate::sim::state::State;
use std::time::Instant;

/// What the caller sees of the run as it goes: progress, interruption, warnings.
pub trait Watch {
    /// After each stretch of steps, and once before the first (`done` = 0).
    fn progress(&mut self, _done: u64, _total: u64, _time: f64) {}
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

/// Why a run stopped before the steps it was asked for.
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
    /// `None` when every step asked for was taken.
    pub stop: Option<Stop>,
    /// States stored (or passed on) at output times.
    pub states: usize,
    /// Wall seconds of stepping, checks and storing.
    pub wall: f64,
}

/// What the loop passes to its caller after each stretch.
pub struct Tick<'a> {
    /// Steps taken in this drive so far, of `total`.
    pub done: u64,
    pub total: u64,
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

/// Advances `run` by `steps` steps. The initial state (step 0), every state at an
/// output time and the last one are checked, and those at output times kept (steps
/// count from the solver's start, so a drive that resumes where another ended keeps its
/// output times, and does not see the state it starts from again); a state that fails
/// is not kept, and the run stops there. `each` sees the solver after every stretch.
pub fn drive<S: Solver + ?Sized>(
    run: &mut Started<S>,
    steps: u64,
    mut out: Outputs<'_>,
    watch: &mut dyn Watch,
    each: &mut dyn FnMut(&mut S, Tick<'_>) -> Result<(), DriveError>,
) -> Result<Driven, DriveError> {
    let interval = run.params.output_interval();
    let keep = out.states || out.file.is_some();
    let start = Instant::now();
    let mut kept = 0;
    // Checks the state now; at an output time keeps it and passes it on.
    let mut visit = |run: &mut Started<S>, done: u64, output: bool| -> Result<Option<Stop>, DriveError> {
        if let Err(e) = run.check()? {
            return Ok(Some(Stop::Health(e)));
        }
        let state = if output && keep { Some(run.solver.state()?) } else { None };
        if let (Some(file), Some(s)) = (out.file.as_deref_mut(), &state) {
            file.append(s)?;
        }
        let tick = Tick { done, total: steps, state: state.as_ref().map(|s| (kept, s)) };
        each(&mut run.solver, tick)?;
        kept += usize::from(state.is_some());
        Ok(None)
    };
    watch.progress(0, steps, run.solver.time());
    let mut stop = if run.solver.steps() == 0 { visit(run, 0, true)? } else { None };
    let mut done = 0;
    while done < steps && stop.is_none() {
        if watch.interrupted() {
            stop = Some(Stop::Interrupted);
            break;
        }
        let to_output = interval - run.solver.steps() % interval;
        let n = to_output.min(steps - done);
        run.solver.advance(n)?;
        done += n;
        let output = run.solver.steps().is_multiple_of(interval);
        if output || done == steps {
            stop = visit(run, done, output)?;
        }
        watch.progress(done, steps, run.solver.time());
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

/// Advances `run` to the last step at or before `t` (nothing when it is there or past
/// it), with its health checked at every output time; a failed check or an interrupt
/// is an error. Returns the wall seconds it took.
pub fn advance_to<S: Solver + ?Sized>(run: &mut Started<S>, t: f64, watch: &mut dyn Watch) -> Result<f64, DriveError> {
    let steps = run.params.steps_at(t).saturating_sub(run.solver.steps());
    let driven = drive(run, steps, Outputs::default(), watch, &mut |_, _| Ok(()))?;
    match driven.stop {
        None => Ok(driven.wall),
        Some(stop) => Err(stop.into_error(run.solver.time())),
    }
}
