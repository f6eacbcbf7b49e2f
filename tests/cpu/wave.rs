//! The standing wave of `scenes/experimental/validation-wave-2d-dfsph.toml` (docs/model.md,
//! incompressible solver): the first sloshing mode's linear theory, its period and damping
//! measured on the CPU, and the same wave with the product's WCSPH for comparison.
//!
//! The signal is the centre of mass's x: the integral of the surface elevation times
//! x − L/2, it weighs sloshing mode n by 1/n² (and the sideways start excites mode n by
//! about 1/(n ω_n)), so the third mode is ≈ 2 % of it against ≈ 18 % of the height at a
//! wall, and it averages the particles' own noise (docs/model.md: a resting column is
//! not quiet) over all of them.

use crate::physics::solver;
use crate::support::scenes::shipped;
use sphview::scene::{Eos, Scene, SolverKind, VMax, Viscosity, init};
use sphview::sim::real::Real;
use sphview::sim::solver::Solver;
use std::f64::consts::PI;

pub const SCENE: &str = "experimental/validation-wave-2d-dfsph.toml";

/// The first mode's linear theory in the scene's tank (its one block from the floor).
pub struct Theory {
    /// T = 2π/ω, ω² = g k tanh kH, k = π/L.
    pub period: f64,
    /// The centre of mass's first swing from the middle, m.
    pub swing: f64,
}

impl Theory {
    pub fn of(s: &Scene) -> Self {
        let b = &s.fluid.block[0];
        let (l, depth) = (s.container.max[0] - s.container.min[0], b.max[1] - b.min[1]);
        let u0 = b.velocity.as_ref().map_or(0.0, |v| v[0]);
        let (g, k) = (s.timeline.gravity[0][1], PI / l);
        let omega = (g * k * (k * depth).tanh()).sqrt();
        // The walls turn the uniform start into a surface velocity whose first mode is
        // 4 u0 tanh(kH)/π; the surface swings by that over ω, the centre of mass by
        // 2L/(π² H) of the surface's swing.
        let surface = 4.0 * u0 * (k * depth).tanh() / (PI * omega);
        Self { period: 2.0 * PI / omega, swing: surface * 2.0 * l / (PI * PI * depth) }
    }
}

/// What a run of the wave measured.
#[derive(Debug)]
pub struct Measured {
    /// Mean over the first five periods (eleven extrema), s.
    pub period: f64,
    /// 1 − the amplitude's ratio from one period to the next, from a log fit of the ten
    /// half peak-to-peak swings between those extrema (no offset to estimate).
    pub loss: f64,
    /// The first extremum's distance from the middle, m.
    pub first: f64,
    pub steps: u64,
    /// DFSPH solves that reached their cap.
    pub capped: u64,
}

impl Measured {
    pub fn period_error(&self, theory: &Theory) -> f64 {
        self.period / theory.period - 1.0
    }
}

/// Runs `s` from its initial velocities to its duration on the CPU in precision R,
/// sampling the centre of mass every 10 ms.
pub fn measure<R: Real>(s: &Scene) -> Measured {
    let mut sv = solver::<R>(s);
    sv.set_velocities(&init::initial_velocities(s)).expect("before the first step");
    let middle = (s.container.min[0] + s.container.max[0]) / 2.0;
    let n = sv.particles.pos.len() as f64;
    let (mut t, mut x) = (vec![0.0], vec![0.0]);
    let every = 0.01;
    while sv.time < s.duration - 1e-9 {
        let next = t[t.len() - 1] + every;
        while sv.time < next - 1e-9 {
            sv.step_to(Some(next));
        }
        t.push(sv.time);
        x.push(sv.particles.pos.iter().map(|p| p.x.f64()).sum::<f64>() / n - middle);
    }
    let theory = Theory::of(s);
    let ext = extrema(&t, &x, theory.period / 4.0, theory.period / 10.0);
    assert!(ext.len() >= 11, "{} extrema of the swing in {} s: {ext:?}", ext.len(), s.duration);
    assert!(ext.windows(2).all(|w| w[0].1 * w[1].1 < 0.0), "extrema not alternating: {ext:?}");
    let ext = &ext[..11];
    let period = (ext[10].0 - ext[0].0) / 5.0;
    let swings: Vec<(f64, f64)> =
        ext.windows(2).map(|w| ((w[0].0 + w[1].0) / 2.0, ((w[1].1 - w[0].1).abs() / 2.0).ln())).collect();
    let rate = slope(&swings);
    Measured {
        period,
        loss: 1.0 - (rate * period).exp(),
        first: ext[0].1.abs(),
        steps: sv.step,
        capped: sv.solves.capped,
    }
}

/// (t, x) of every sample that is the largest or the smallest within ±`window`, refined
/// by a least-squares parabola through the samples within ±`fit` of it.
fn extrema(t: &[f64], x: &[f64], window: f64, fit: f64) -> Vec<(f64, f64)> {
    let near = |i: usize, w: f64| (0..t.len()).filter(move |&j| (t[j] - t[i]).abs() <= w);
    (0..t.len())
        .filter(|&i| t[i] - t[0] >= fit && t[t.len() - 1] - t[i] >= fit)
        .filter(|&i| near(i, window).all(|j| x[j] <= x[i]) || near(i, window).all(|j| x[j] >= x[i]))
        .map(|i| {
            let (c0, c1, c2) = parabola(near(i, fit).map(|j| (t[j] - t[i], x[j])));
            let s = -c1 / (2.0 * c2);
            (t[i] + s, c0 + c1 * s + c2 * s * s)
        })
        .collect()
}

/// The least-squares x = c0 + c1 s + c2 s² (Cramer's rule on the normal equations).
fn parabola(points: impl Iterator<Item = (f64, f64)>) -> (f64, f64, f64) {
    let (mut m, mut r) = ([0.0f64; 5], [0.0f64; 3]);
    for (s, x) in points {
        for (k, mk) in m.iter_mut().enumerate() {
            *mk += s.powi(k as i32);
        }
        for (k, rk) in r.iter_mut().enumerate() {
            *rk += x * s.powi(k as i32);
        }
    }
    let det3 = |a: [[f64; 3]; 3]| {
        a[0][0] * (a[1][1] * a[2][2] - a[1][2] * a[2][1]) - a[0][1] * (a[1][0] * a[2][2] - a[1][2] * a[2][0])
            + a[0][2] * (a[1][0] * a[2][1] - a[1][1] * a[2][0])
    };
    let a = [[m[0], m[1], m[2]], [m[1], m[2], m[3]], [m[2], m[3], m[4]]];
    let with = |c: usize| {
        let mut b = a;
        (0..3).for_each(|row| b[row][c] = r[row]);
        det3(b) / det3(a)
    };
    (with(0), with(1), with(2))
}

/// The least-squares slope of y against t.
fn slope(points: &[(f64, f64)]) -> f64 {
    let n = points.len() as f64;
    let (mt, my) = (points.iter().map(|p| p.0).sum::<f64>() / n, points.iter().map(|p| p.1).sum::<f64>() / n);
    let sxy: f64 = points.iter().map(|p| (p.0 - mt) * (p.1 - my)).sum();
    sxy / points.iter().map(|p| (p.0 - mt).powi(2)).sum::<f64>()
}

/// The wave with the product's WCSPH (as scenes/validation-tank-2d.toml): Tait γ = 7 with
/// c0 = 10 √(2 g H), Monaghan α = 0.1, dt = 0.25 h/(c0 + v_max), v_max 10 m/s, the
/// product's 1 cm corner rounding. Monaghan's α acts as a viscosity ν = α h c0 / 8 (2D),
/// which damps the mode's amplitude at 2ν k²: 21 % a period here. 75 s in a test build,
/// so only on request: `cargo test --test cpu wave -- --ignored --nocapture`.
#[test]
#[ignore = "75 s: the comparison docs/model.md quotes"]
fn wcsph_damps_the_wave_as_its_artificial_viscosity() {
    let mut s = shipped(SCENE);
    let depth = s.fluid.block[0].max[1];
    let (g, rho0) = (s.timeline.gravity[0][1], s.fluid.rest_density.expect("a rest density"));
    let c0 = 10.0 * (2.0 * g * depth).sqrt();
    s.sph.solver = SolverKind::Wcsph;
    s.sph.dfsph = None;
    s.sph.eos = Some(Eos::Tait { b: rho0 * c0 * c0 / 7.0, gamma: 7.0 });
    let alpha = 0.1;
    s.sph.viscosity = Viscosity::Monaghan { alpha, beta: 0.0, eta2: 0.01 };
    s.v_max = VMax::Limit(10.0);
    s.dt = 0.25 * s.sph.h / (c0 + 10.0);
    s.container.corner_radius = 0.01;
    let theory = Theory::of(&s);
    let started = std::time::Instant::now();
    let m = measure::<f32>(&s);
    let wall = started.elapsed().as_secs_f64();
    let nu = alpha * s.sph.h * c0 / 8.0;
    let k = PI / s.container.max[0];
    let expected = 1.0 - (-2.0 * nu * k * k * theory.period).exp();
    println!(
        "WCSPH: period {:.4} s against {:.4} s ({:+.2} %), loss {:.1} % a period (α: {:.1} %), first swing \
         {:.2} mm (theory {:.2} mm); {} steps, {wall:.0} s",
        m.period,
        theory.period,
        100.0 * m.period_error(&theory),
        100.0 * m.loss,
        100.0 * expected,
        1e3 * m.first,
        1e3 * theory.swing,
        m.steps
    );
    // Measured: −1.06 % (−0.52 % from a start at 0.05 m/s), 22.1 % a period.
    assert!(m.period_error(&theory).abs() <= 0.015, "{m:?}");
    assert!((m.loss - expected).abs() <= 0.03, "loss {:.3} against α's {expected:.3}", m.loss);
}
