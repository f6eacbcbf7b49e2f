//! What the CLI and the studies drive: any backend that steps a scene.

use crate::sim::cpu::CpuSolver;
use crate::sim::diagnostics::Diagnostics;
use crate::sim::health;
use crate::sim::params::Params;
use crate::sim::real::{Real, Vec3};
use crate::sim::state::State;
use thiserror::Error;

/// Why a backend could not step or report.
#[derive(Debug, Error)]
pub enum SolverError {
    /// The device failed (the message says how).
    #[error("{0}")]
    Device(String),
    /// A request that does not fit the solver's state.
    #[error("{0}")]
    Invalid(String),
}

/// A backend that advances the particles and reports on them.
pub trait Solver {
    /// Advances `n` time steps (for code that means steps: a benchmark, a one-step
    /// comparison; a run goes by time, with [`Self::advance_to`]).
    fn advance(&mut self, n: u64) -> Result<(), SolverError>;
    /// Advances until the simulated time reaches `t` (nothing when it is there or past
    /// it). A fixed-dt solver takes the whole steps at or before `t` (within 1e-9 s),
    /// landing on [`Params::state_time`]; a variable-dt one shortens its last step to
    /// land on `t`.
    fn advance_to(&mut self, t: f64) -> Result<(), SolverError> {
        let n = self.params().steps_at(t).saturating_sub(self.steps());
        self.advance(n)
    }
    /// Simulated time, s.
    fn time(&self) -> f64;
    /// Steps taken so far.
    fn steps(&self) -> u64;
    /// The particles in id order (reads back from the device where there is one).
    fn state(&mut self) -> Result<State, SolverError>;
    /// Integral quantities of the current state.
    fn diagnostics(&mut self) -> Result<Diagnostics, SolverError>;
    /// The health check's summary of the current state (on the GPU a reduction: a few
    /// bytes read back, not the state).
    fn health(&mut self) -> Result<health::Summary, SolverError>;
    /// The summaries of the steps taken since the last call, in step order, and whether
    /// later ones were left out because the log was full ([`health::log::CAPACITY`]);
    /// when none were, the last is the current state's.
    fn health_log(&mut self) -> Result<(Vec<health::Summary>, bool), SolverError>;
    /// Sets the initial velocities, by particle id (the order the solver was built
    /// from); only before the first step.
    fn set_velocities(&mut self, vel: &[[f64; 3]]) -> Result<(), SolverError>;
    /// One line naming the backend, precision and device.
    fn describe(&self) -> String;
    /// Lines on how the run's steps went, for a summary (DFSPH: its steps and solves).
    fn report(&self) -> Vec<String> {
        Vec::new()
    }
    fn params(&self) -> &Params;
}

impl<R: Real> Solver for CpuSolver<R> {
    fn advance(&mut self, n: u64) -> Result<(), SolverError> {
        for _ in 0..n {
            self.step();
        }
        Ok(())
    }
    fn advance_to(&mut self, t: f64) -> Result<(), SolverError> {
        if self.params.dfsph.is_none() {
            let n = self.params.steps_at(t).saturating_sub(self.step);
            return self.advance(n);
        }
        // DFSPH's steps vary and the last one lands on t exactly (a rounding's worth
        // short is there: the drive's tolerance).
        while self.time < t - 1e-9 {
            self.step_to(Some(t));
        }
        Ok(())
    }
    fn time(&self) -> f64 {
        self.time
    }
    fn steps(&self) -> u64 {
        self.step
    }
    fn state(&mut self) -> Result<State, SolverError> {
        Ok(CpuSolver::state(self))
    }
    fn diagnostics(&mut self) -> Result<Diagnostics, SolverError> {
        let p = &self.particles;
        Ok(Diagnostics::of(&self.params, self.time, &p.pos, &p.vel, if self.step == 0 { &[] } else { &p.density }))
    }
    fn health(&mut self) -> Result<health::Summary, SolverError> {
        Ok(self.summary(self.environment().gravity))
    }
    fn health_log(&mut self) -> Result<(Vec<health::Summary>, bool), SolverError> {
        Ok(self.log.take())
    }
    fn set_velocities(&mut self, vel: &[[f64; 3]]) -> Result<(), SolverError> {
        let p = &mut self.particles;
        if self.step != 0 || vel.len() != p.vel.len() {
            return Err(SolverError::Invalid(format!(
                "initial velocities need {} values before the first step",
                p.vel.len()
            )));
        }
        // Before the first step the particles are still in id order.
        for (v, &x) in p.vel.iter_mut().zip(vel) {
            *v = Vec3::from_f64(x);
        }
        Ok(())
    }
    fn describe(&self) -> String {
        format!("cpu ({}, {} threads)", R::NAME, rayon::current_num_threads())
    }
    fn report(&self) -> Vec<String> {
        self.solves.totals.describe(self.solves.capped)
    }
    fn params(&self) -> &Params {
        &self.params
    }
}
