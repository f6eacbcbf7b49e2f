//! Integral quantities and health checks of a particle state, computed in the solver's
//! own precision (so "outside the container" is judged on the numbers the solver
//! holds, not on a rounded copy).

use crate::sim::params::Params;
use crate::sim::real::{Real, Vec3};

/// Below this fraction of ρ0 a particle counts as under-dense.
pub const UNDER_DENSE: f64 = 0.99;

#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Diagnostics {
    pub particles: usize,
    pub time: f64,
    /// Σ m, kg.
    pub mass: f64,
    /// max and mean over the particles of the compression max(ρ/ρ0 − 1, 0) from the
    /// last density pass (docs/model.md, metrics).
    pub max_compression: f64,
    pub mean_compression: f64,
    /// The fraction of particles below 0.99 ρ0: the free surface and spray, where a
    /// particle lacks neighbours (not an error of the solver).
    pub under_dense_fraction: f64,
    pub max_speed: f64,
    /// ½ m Σ |v|², J.
    pub kinetic_energy: f64,
    /// −m Σ g·x in the box's frame, J (zero level at the origin).
    pub potential_energy: f64,
    pub centre_of_mass: [f64; 3],
    /// m Σ v.
    pub momentum: [f64; 3],
    /// √(mean |x − x̄|²), m.
    pub radius_of_gyration: f64,
    /// Particles with sdf > 0.
    pub outside: usize,
    /// Particles with a non-finite position or velocity.
    pub non_finite: usize,
}

impl Diagnostics {
    /// `density` may be empty (no density pass yet): the density metrics are then 0.
    pub fn of<R: Real>(p: &Params, time: f64, pos: &[Vec3<R>], vel: &[Vec3<R>], density: &[R]) -> Self {
        let n = pos.len();
        let m = p.mass;
        let g = p.timeline.at(time).gravity;
        let container = p.container.cast::<R>();
        let mut d = Diagnostics { particles: n, time, mass: m * n as f64, ..Default::default() };
        let mut com = [0.0; 3];
        for (x, v) in pos.iter().zip(vel) {
            if !x.is_finite() || !v.is_finite() {
                d.non_finite += 1;
                continue;
            }
            if container.sdf(*x) > R::zero() {
                d.outside += 1;
            }
            let (xf, vf) = (x.to_f64(), v.to_f64());
            let s2: f64 = vf.iter().map(|c| c * c).sum();
            d.max_speed = d.max_speed.max(s2.sqrt());
            d.kinetic_energy += 0.5 * m * s2;
            d.potential_energy -= m * (0..3).map(|k| g[k] * xf[k]).sum::<f64>();
            for k in 0..3 {
                com[k] += xf[k];
                d.momentum[k] += m * vf[k];
            }
        }
        let finite = (n - d.non_finite).max(1) as f64;
        d.centre_of_mass = com.map(|c| c / finite);
        d.radius_of_gyration = (pos
            .iter()
            .zip(vel)
            .filter(|(x, v)| x.is_finite() && v.is_finite())
            .map(|(x, _)| {
                let xf = x.to_f64();
                (0..3).map(|k| (xf[k] - d.centre_of_mass[k]).powi(2)).sum::<f64>()
            })
            .sum::<f64>()
            / finite)
            .sqrt();
        let rho0 = p.rest_density;
        let (mut sum, mut under) = (0.0, 0usize);
        for &rho in density {
            let ratio = rho.f64() / rho0;
            let e = (ratio - 1.0).max(0.0);
            d.max_compression = d.max_compression.max(e);
            sum += e;
            under += usize::from(ratio < UNDER_DENSE);
        }
        if !density.is_empty() {
            d.mean_compression = sum / density.len() as f64;
            d.under_dense_fraction = under as f64 / density.len() as f64;
        }
        d
    }
}
