//! The energy a closed, still box holds (docs/health.md, "Physics rules"): kinetic,
//! potential (measured from the container's centre, so an f32 sum over a box far from
//! the origin keeps its digits) and the equation of state's internal energy. With
//! dissipative viscosity and walls that do no work their sum never grows; the `energy`
//! rule of [`super::rules`] holds a run to that.

use crate::scene::{Eos, NegativePressure};
use crate::sim::params::Params;

/// e(ρ) = ∫ from ρ0 to ρ of p(ρ')/ρ'² dρ', J/kg: the work the equation of state stores
/// in one kilogram compressed (or stretched) to ρ; ≥ 0, zero at ρ0, zero below ρ0 when
/// negative pressure is clamped, zero for DFSPH (which holds the density). Resolved once
/// for a scene (the health check sums it every step) and written in x = ρ/ρ0 as the
/// GPU's `health.wgsl` writes it.
#[derive(Clone, Debug)]
pub struct EosEnergy {
    rho0: f64,
    clamp: bool,
    eos: Option<Eos>,
    /// γ − 1 as a whole power, when it is one (x^6 for water's γ = 7 without `powf`).
    whole: Option<i32>,
}

impl EosEnergy {
    pub fn of(p: &Params) -> Self {
        let whole = match p.eos {
            Some(Eos::Tait { gamma, .. }) if gamma.fract() == 0.0 && gamma.abs() < 64.0 => Some(gamma as i32 - 1),
            _ => None,
        };
        Self { rho0: p.rest_density, clamp: p.negative_pressure == NegativePressure::Clamp, eos: p.eos.clone(), whole }
    }

    pub fn at(&self, rho: f64) -> f64 {
        if !rho.is_finite() || rho <= 0.0 || (self.clamp && rho < self.rho0) {
            return 0.0;
        }
        let x = rho / self.rho0;
        match &self.eos {
            Some(Eos::Linear { k }) => k * (x.ln() + 1.0 / x - 1.0),
            &Some(Eos::Tait { b, gamma }) => {
                let xg = self.whole.map_or_else(|| x.powf(gamma - 1.0), |k| x.powi(k));
                b / self.rho0 * ((xg - 1.0) / (gamma - 1.0) + 1.0 / x - 1.0)
            }
            None => 0.0,
        }
    }
}

/// Σ m e(ρ) over `density`, J.
pub fn internal_energy(p: &Params, density: &[f32]) -> f64 {
    let e = EosEnergy::of(p);
    density.iter().map(|&r| p.mass * e.at(f64::from(r))).sum()
}

/// Whether the box is closed and still for the whole run: gravity one constant vector
/// in the box's frame (its keyframes and the box's angle all equal) and no central
/// force. Only then is the fluid's energy bounded by its start.
pub fn still(p: &Params) -> bool {
    let flat = |k: &[[f64; 2]]| k.iter().all(|f| f[1] == k[0][1]);
    let (g, a) = p.timeline.keyframes();
    flat(g) && flat(a) && p.timeline.central_forces().is_empty()
}

/// The lowest potential energy per kilogram in the container under `gravity`, J/kg,
/// measured from its centre: −Σ |g_k| half_k, at the box's lowest corner.
pub fn lowest_potential(p: &Params, gravity: [f64; 3]) -> f64 {
    let half = p.container.half.to_f64();
    -(0..3).map(|k| gravity[k].abs() * half[k]).sum::<f64>()
}
