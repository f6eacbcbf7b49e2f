//! The physics rules: a run that has stopped being physics while v_max still holds its
//! speed below the bounds of [`super::Health`] (docs/health.md, "Physics rules"). Each
//! rule has a name and a stated threshold and is judged from the [`Summary`] of every
//! step; the time rules count from the first step that breaks them.

use super::energy;
use super::{HealthError, Summary};
use crate::number::short;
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
/// Rule `energy` (a closed, still box): KE + PE + U over its value after the first step
/// by more than this share of the energy available then (KE + U + the potential energy
/// above the box's lowest point).
pub const ENERGY_GROWTH: f64 = 0.05;

/// The flag that lets a run go on past a broken rule.
pub const ALLOW_FLAG: &str = "--allow-unphysical";

/// A physics rule.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Rule {
    Clamp,
    Cfl,
    DensitySolve,
    Energy,
}

impl Rule {
    pub fn name(self) -> &'static str {
        match self {
            Rule::Clamp => "v-max-clamp",
            Rule::Cfl => "cfl",
            Rule::DensitySolve => "density-solve",
            Rule::Energy => "energy",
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
            Rule::Energy => format!(
                "in a closed, still box KE + PE + U over its value after the first step by more than {} % of the \
                 energy available then",
                100.0 * ENERGY_GROWTH
            ),
        }
    }
}

impl fmt::Display for Rule {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// The rules' state through a run: where each time rule's broken stretch began, the
/// energy the run started with, and which rules have fired (each fires once per run).
#[derive(Clone, Debug, PartialEq)]
pub struct Rules {
    v_max: Option<f64>,
    /// dt / (0.25 h) and c₀ for the CFL number; `None` for DFSPH, whose steps follow
    /// the speed.
    cfl: Option<(f64, f64)>,
    /// The energy rule, where it applies: the lowest potential energy of a particle, J,
    /// then (after the first step) the energy and the energy available.
    energy: Option<Energy>,
    clamp_since: Option<(u64, f64)>,
    cfl_since: Option<(u64, f64)>,
    capped_since: Option<(u64, f64, u64)>,
    /// The first step whose CFL number is over 1, its time and the number; and whether
    /// it was told.
    over_bound: Option<(u64, f64, f64)>,
    told: bool,
    last_step: Option<u64>,
    fired: Vec<Rule>,
}

#[derive(Clone, Copy, Debug, PartialEq)]
struct Energy {
    lowest: f64,
    start: Option<(f64, f64)>,
}

impl Rules {
    pub fn new(p: &Params) -> Self {
        let cfl = p.dfsph.is_none().then(|| (p.dt / (0.25 * smoothing_length(p)), p.speed_of_sound));
        let energy = energy::still(p)
            .then(|| Energy { lowest: p.mass * energy::lowest_potential(p, p.timeline.at(0.0).gravity), start: None });
        Self {
            v_max: p.v_max,
            cfl,
            energy,
            clamp_since: None,
            cfl_since: None,
            capped_since: None,
            over_bound: None,
            told: false,
            last_step: None,
            fired: Vec::new(),
        }
    }

    /// The box no longer stays still (the viewer turned it, or switched gravity or the
    /// central force): the energy rule no longer applies to this run.
    pub fn unsettle(&mut self) {
        self.energy = None;
    }

    /// Whether the energy rule applies.
    pub fn judges_energy(&self) -> bool {
        self.energy.is_some()
    }

    /// The CFL number of a state whose largest speed is `speed` (0 for DFSPH).
    pub fn cfl_number(&self, speed: f64) -> f64 {
        self.cfl.map_or(0.0, |(k, c)| k * (c + speed))
    }

    /// Once per run, after the first step whose CFL number is over 1 (not yet a broken
    /// rule): a warning naming that step.
    pub fn warning(&mut self) -> Option<String> {
        let (step, time, cfl) = self.over_bound.filter(|_| !self.told)?;
        self.told = true;
        Some(format!(
            "warning: from step {step} (t = {time:.6} s) the CFL number dt (c₀ + |v|max) / (0.25 h) is {cfl:.3}, \
             over the bound 1; the run may be unstable (see `sphview check`)"
        ))
    }

    /// The first rule `s` finds broken beyond its threshold, once per rule; the error
    /// names the step and time where its broken stretch began. Summaries come in step
    /// order; one seen again (a check with no step since the last) counts once.
    pub fn observe(&mut self, s: &Summary) -> Option<HealthError> {
        let new_step = self.last_step.is_none_or(|l| s.step > l);
        self.last_step = Some(s.step);
        let share = if s.particles > 0 { f64::from(s.at_cap) / f64::from(s.particles) } else { 0.0 };
        let clamped = self.v_max.is_some() && share > CLAMP_SHARE;
        let cfl = self.cfl_number(s.max_speed);
        // NaN speeds are the bounds' business; a NaN CFL number is not "broken" here.
        let broken_cfl = cfl > CFL_FACTOR;
        if cfl > 1.0 && self.over_bound.is_none() {
            self.over_bound = Some((s.step, s.time, cfl));
        }
        let clamp = stretch(&mut self.clamp_since, clamped, s, CLAMP_TIME);
        let cfl_at = stretch(&mut self.cfl_since, broken_cfl, s, CFL_TIME);
        let capped = self.capped(s, new_step);
        let energy = self.energy.as_mut().and_then(|e| e.observe(s));
        let found = [
            capped.map(|at| (Rule::DensitySolve, at, format!("seen at step {}", s.step))),
            cfl_at.map(|at| (Rule::Cfl, at, format!("the CFL number is {cfl:.3} at t = {:.6} s", s.time))),
            clamp.map(|at| {
                let v = self.v_max.unwrap_or(0.0);
                (
                    Rule::Clamp,
                    at,
                    format!("{:.1} % of the particles at the cap ({v} m/s) at t = {:.6} s", 100.0 * share, s.time),
                )
            }),
            energy.map(|value| (Rule::Energy, (s.step, s.time), value)),
        ];
        let (rule, (step, time), value) = found.into_iter().flatten().find(|(r, ..)| !self.fired.contains(r))?;
        self.fired.push(rule);
        Some(HealthError::Unphysical { rule, step, time, value })
    }

    /// The start of a run of more than [`CAPPED_STEPS`] capped density solves.
    fn capped(&mut self, s: &Summary, new_step: bool) -> Option<(u64, f64)> {
        if !s.density_capped {
            self.capped_since = None;
            return None;
        }
        let at = self.capped_since.get_or_insert((s.step, s.time, 0));
        at.2 += u64::from(new_step);
        (at.2 > CAPPED_STEPS).then_some((at.0, at.1))
    }
}

impl Energy {
    /// The growth beyond the threshold, in words; the first summary after a density
    /// pass (step ≥ 1) sets the start.
    fn observe(&mut self, s: &Summary) -> Option<String> {
        let total = s.kinetic_energy + s.potential_energy + s.internal_energy;
        if s.step == 0 || !total.is_finite() {
            return None;
        }
        let lowest = self.lowest * f64::from(s.particles);
        let (e0, available) = *self.start.get_or_insert_with(|| (total, (total - lowest).max(f64::MIN_POSITIVE)));
        let growth = (total - e0) / available;
        (growth > ENERGY_GROWTH).then(|| {
            format!(
                "the energy grew by {:.1} % of the available {} J ({} J after the first step, {} J at t = {:.6} s)",
                100.0 * growth,
                short(available),
                short(e0),
                short(total),
                s.time
            )
        })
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
