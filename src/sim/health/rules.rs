//! The physics rules: a run that has stopped being physics while v_max still holds its
//! speed below the bounds of [`super::Health`] (docs/health.md, "Physics rules"). Each
//! rule has a name and a stated threshold and is judged from the same [`Summary`] at
//! every check; the time rules count from the first check that finds them broken.

use super::{HealthError, Summary};
use crate::sim::limits::smoothing_length;
use crate::sim::params::Params;
use std::fmt;

/// A particle is at the v_max cap when |v| ≥ this share of v_max (the GPU's
/// `health.wgsl` uses the same number).
pub const AT_CAP: f64 = 0.999;
/// Rule `v-max-clamp`: more than this share of the particles at the cap…
pub const CLAMP_SHARE: f64 = 0.05;
/// …for more than this simulated time, s.
pub const CLAMP_TIME: f64 = 0.05;
/// Rule `cfl`: the CFL number dt (c₀ + |v|max) / (0.25 h) over this factor (1 is the
/// bound of docs/model.md)…
pub const CFL_FACTOR: f64 = 2.0;
/// …for more than this simulated time, s.
pub const CFL_TIME: f64 = 0.05;
/// Rule `density-solve` (DFSPH): the density solve ending at its iteration cap above
/// tolerance in more than this many consecutive steps.
pub const CAPPED_STEPS: u64 = 50;

/// The flag that lets a run go on past a broken rule.
pub const ALLOW_FLAG: &str = "--allow-unphysical";

/// A physics rule.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Rule {
    Clamp,
    Cfl,
    DensitySolve,
}

impl Rule {
    pub fn name(self) -> &'static str {
        match self {
            Rule::Clamp => "v-max-clamp",
            Rule::Cfl => "cfl",
            Rule::DensitySolve => "density-solve",
        }
    }

    /// The threshold, in words.
    pub fn threshold(self) -> String {
        match self {
            Rule::Clamp => format!(
                "more than {} % of the particles at |v| ≥ {AT_CAP} v_max for more than {CLAMP_TIME} s",
                100.0 * CLAMP_SHARE
            ),
            Rule::Cfl => {
                format!("dt (c₀ + |v|max) / (0.25 h) over {CFL_FACTOR} × the CFL bound for more than {CFL_TIME} s")
            }
            Rule::DensitySolve => {
                format!(
                    "the density solve at its iteration cap above tolerance in more than {CAPPED_STEPS} steps in a row"
                )
            }
        }
    }
}

impl fmt::Display for Rule {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// The rules' state through a run: where each time rule's broken stretch began, and
/// which rules have fired (each fires once per run).
#[derive(Clone, Debug, PartialEq)]
pub struct Rules {
    v_max: Option<f64>,
    /// dt / (0.25 h) and c₀ for the CFL number; `None` for DFSPH, whose steps follow
    /// the speed.
    cfl: Option<(f64, f64)>,
    clamp_since: Option<(u64, f64)>,
    cfl_since: Option<(u64, f64)>,
    fired: Vec<Rule>,
}

impl Rules {
    pub fn new(p: &Params) -> Self {
        let cfl = p.dfsph.is_none().then(|| (p.dt / (0.25 * smoothing_length(p)), p.speed_of_sound));
        Self { v_max: p.v_max, cfl, clamp_since: None, cfl_since: None, fired: Vec::new() }
    }

    /// The CFL number of a state whose largest speed is `speed` (0 for DFSPH).
    pub fn cfl_number(&self, speed: f64) -> f64 {
        self.cfl.map_or(0.0, |(k, c)| k * (c + speed))
    }

    /// The first rule `s` finds broken beyond its threshold, once per rule; the error
    /// names the step and time where its broken stretch began.
    pub fn observe(&mut self, s: &Summary) -> Option<HealthError> {
        let share = if s.particles > 0 { f64::from(s.at_cap) / f64::from(s.particles) } else { 0.0 };
        let clamped = self.v_max.is_some() && share > CLAMP_SHARE;
        let cfl = self.cfl_number(s.max_speed);
        // NaN speeds are the bounds' business; a NaN CFL number is not "broken" here.
        let broken_cfl = cfl > CFL_FACTOR;
        let clamp = stretch(&mut self.clamp_since, clamped, s, CLAMP_TIME);
        let cfl_at = stretch(&mut self.cfl_since, broken_cfl, s, CFL_TIME);
        let found = [
            s.capped_run.map(|at| (Rule::DensitySolve, at, format!("seen at step {}", s.step))),
            cfl_at.map(|at| (Rule::Cfl, at, format!("the CFL number is {cfl:.3} at t = {:.6} s", s.time))),
            clamp.map(|at| {
                let v = self.v_max.unwrap_or(0.0);
                (
                    Rule::Clamp,
                    at,
                    format!("{:.1} % of the particles at the cap ({v} m/s) at t = {:.6} s", 100.0 * share, s.time),
                )
            }),
        ];
        let (rule, (step, time), value) = found.into_iter().flatten().find(|(r, ..)| !self.fired.contains(r))?;
        self.fired.push(rule);
        Some(HealthError::Unphysical { rule, step, time, value })
    }
}

/// Tracks a time rule's broken stretch; its start once it has lasted more than `limit`.
fn stretch(since: &mut Option<(u64, f64)>, broken: bool, s: &Summary, limit: f64) -> Option<(u64, f64)> {
    if !broken {
        *since = None;
        return None;
    }
    let at = *since.get_or_insert((s.step, s.time));
    (s.time - at.1 > limit).then_some(at)
}
