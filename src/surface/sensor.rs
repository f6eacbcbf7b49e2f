//! The sensor slice (docs/surface.md): a k × k slice perpendicular to an axis, its
//! (k + 1)² corners sampled by SPH interpolation A(q) = Σ m_j A_j/ρ_j W_poly6(q − q_j)
//! for one scalar quantity, plus the interpolated velocity for arrows. Samples are
//! row-major, u fastest, each (scalar, vx, vy, vz). The GPU pass is src/gpu/sensor.rs.

use super::SurfaceError;
use super::field::Cloud;
use crate::sim::params::Params;
use crate::sim::real::{Real, Vec3};
use rayon::prelude::*;

/// The slice's normal axis. Slice ⟂ X: (u, v) = (Y, Z); ⟂ Y: (Z, X); ⟂ Z: (X, Y).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Axis {
    X,
    Y,
    #[default]
    Z,
}

/// What the scalar channel holds.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Quantity {
    #[default]
    Pressure,
    Density,
    Speed,
    Acceleration,
}

impl Axis {
    pub fn index(self) -> usize {
        self as usize
    }
}

impl Quantity {
    pub const ALL: [Quantity; 4] = [Quantity::Pressure, Quantity::Density, Quantity::Speed, Quantity::Acceleration];

    /// The index the shader switches on.
    pub fn code(self) -> u32 {
        self as u32
    }

    /// A colour range that shows a scene's typical values: the pressure of 2 %
    /// compression (weakly compressible fluids stay near 1 %), density within −5 % … +2 %
    /// of ρ0 (the interpolated density falls off near the surface), a third of the speed
    /// of sound, three times the strongest gravity of the timeline.
    pub fn default_range(self, p: &Params) -> [f32; 2] {
        let (rho, c) = (p.rest_density, p.speed_of_sound);
        let g = (0..=100)
            .map(|i| p.timeline.at(p.duration * f64::from(i) / 100.0).gravity)
            .map(|g| (g[0] * g[0] + g[1] * g[1] + g[2] * g[2]).sqrt())
            .fold(0.0, f64::max);
        let r = match self {
            Quantity::Pressure => [0.0, 0.02 * rho * c * c],
            Quantity::Density => [0.95 * rho, 1.02 * rho],
            Quantity::Speed => [0.0, (c / 3.0).max(1e-6)],
            Quantity::Acceleration => [0.0, (3.0 * g).max(1.0)],
        };
        r.map(|x| x as f32)
    }

    /// The unit of its values in a scene of `dim` dimensions (a 2D density is per m²).
    pub fn unit(self, dim: u32) -> &'static str {
        match self {
            Quantity::Pressure => "Pa",
            Quantity::Density if dim == 2 => "kg/m²",
            Quantity::Density => "kg/m³",
            Quantity::Speed => "m/s",
            Quantity::Acceleration => "m/s²",
        }
    }

    pub fn name(self) -> &'static str {
        match self {
            Quantity::Pressure => "pressure",
            Quantity::Density => "density",
            Quantity::Speed => "speed",
            Quantity::Acceleration => "|acceleration|",
        }
    }
}

/// A colour range fitted to sampled values (scalar channel): the 2nd to 98th percentile
/// of the non-zero samples (the corners outside the fluid are exactly zero), widened a
/// little when they are all equal; `None` when no sample is non-zero.
pub fn fit_range(samples: &[[f32; 4]]) -> Option<[f32; 2]> {
    let mut v: Vec<f32> = samples.iter().map(|s| s[0]).filter(|x| x.is_finite() && *x != 0.0).collect();
    if v.is_empty() {
        return None;
    }
    v.sort_by(f32::total_cmp);
    let at = |q: f64| v[((v.len() - 1) as f64 * q).round() as usize];
    let (lo, hi) = (at(0.02), at(0.98));
    if hi > lo {
        return Some([lo, hi]);
    }
    let pad = (0.01 * lo.abs()).max(f32::MIN_POSITIVE);
    Some([lo - pad, hi + pad])
}

/// The largest speed in the slice's plane (the velocity without its component along
/// `axis`, as the arrows draw it), m/s; 0 when every sample is at rest.
pub fn max_in_plane_speed(samples: &[[f32; 4]], axis: Axis) -> f32 {
    let n = axis.index();
    samples
        .iter()
        .map(|s| (0..3).filter(|&c| c != n).map(|c| s[1 + c] * s[1 + c]).sum::<f32>().sqrt())
        .filter(|v| v.is_finite())
        .fold(0.0, f32::max)
}

/// Where the slice is and what it shows. `offset`: the world coordinate along `axis`
/// (`None`: the container's centre). 2D scenes always use the plane z = 0, (u, v) = (X, Y).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SensorParams {
    pub axis: Axis,
    pub offset: Option<f64>,
    pub k: u32,
    pub quantity: Quantity,
}

impl Default for SensorParams {
    fn default() -> Self {
        Self { axis: Axis::Z, offset: None, k: 100, quantity: Quantity::Pressure }
    }
}

/// The slice's corner (0, 0) and the steps along u and v, in f32 as the GPU uses them.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SliceFrame {
    pub origin: [f32; 3],
    pub du: [f32; 3],
    pub dv: [f32; 3],
    pub k: u32,
}

impl SliceFrame {
    pub fn new(sp: &SensorParams, dim: u32, lo: [f64; 3], hi: [f64; 3]) -> Result<Self, SurfaceError> {
        if !(1..=4096).contains(&sp.k) {
            return Err(SurfaceError::Param {
                what: "the sensor size k",
                expected: "in 1..=4096",
                got: sp.k.to_string(),
            });
        }
        let (n, u, v) = match (dim, sp.axis) {
            (2, _) | (_, Axis::Z) => (2, 0, 1),
            (_, Axis::X) => (0, 1, 2),
            (_, Axis::Y) => (1, 2, 0),
        };
        let mut origin = [0.0; 3];
        if dim == 3 {
            origin[n] = sp.offset.unwrap_or(0.5 * (lo[n] + hi[n]));
        }
        if !origin[n].is_finite() {
            return Err(SurfaceError::Param {
                what: "the sensor offset",
                expected: "finite",
                got: origin[n].to_string(),
            });
        }
        origin[u] = lo[u];
        origin[v] = lo[v];
        let (mut du, mut dv) = ([0.0; 3], [0.0; 3]);
        du[u] = (hi[u] - lo[u]) / f64::from(sp.k);
        dv[v] = (hi[v] - lo[v]) / f64::from(sp.k);
        let f = |a: [f64; 3]| a.map(|x| x as f32);
        Ok(Self { origin: f(origin), du: f(du), dv: f(dv), k: sp.k })
    }

    /// Corner (i, j) = origin + du·i + dv·j, in f32.
    pub fn corner(&self, i: u32, j: u32) -> [f32; 3] {
        let (fi, fj) = (i as f32, j as f32);
        [0, 1, 2].map(|a| self.origin[a] + self.du[a] * fi + self.dv[a] * fj)
    }
}

/// Per-particle inputs of the sensor beyond the cloud's own, by input index.
pub struct Motion<'a> {
    pub vel: &'a [[f32; 3]],
    pub accel: &'a [[f32; 3]],
}

/// The (k + 1)² samples.
pub fn sample<R: Real>(cloud: &Cloud<R>, frame: &SliceFrame, quantity: Quantity, m: &Motion) -> Vec<[f32; 4]> {
    let v3 =
        |a: &[[f32; 3]]| -> Vec<Vec3<R>> { cloud.sorted(a).iter().map(|x| Vec3::from_f64(x.map(f64::from))).collect() };
    let (vel, acc) = (v3(m.vel), v3(m.accel));
    let kern = &cloud.consts.kernels;
    let side = frame.k + 1;
    (0..side * side)
        .into_par_iter()
        .map(|t| {
            let q = Vec3::<R>::from_f64(frame.corner(t % side, t / side).map(f64::from));
            let mut a = R::zero();
            let mut v = Vec3::zero();
            cloud.grid.for_each_neighbour_run(q, |run| {
                for j in run {
                    let r2 = (q - cloud.pos[j]).norm2();
                    if r2 < cloud.consts.support2 {
                        let w = cloud.volume[j] * kern.poly6(r2);
                        let s = match quantity {
                            Quantity::Pressure => cloud.pressure[j],
                            Quantity::Density => cloud.density[j],
                            Quantity::Speed => vel[j].norm(),
                            Quantity::Acceleration => acc[j].norm(),
                        };
                        a = a + s * w;
                        v += vel[j] * w;
                    }
                }
            });
            let f = |x: R| x.f64() as f32;
            [f(a), f(v.x), f(v.y), f(v.z)]
        })
        .collect()
}
