//! Scene files: the TOML format, its defaults, validation with file/line/field-precise
//! messages, and the built-in default scene.
//!
//! Units are SI throughout: metres, seconds, kilograms, newtons, degrees for angles.
//! The format is documented field by field in README.md; every field's default is here.

pub mod init;
mod load;
mod scale;
mod validate;

pub use load::{SceneError, Seg, field_name};
pub use validate::{MAX_CELLS, MAX_LATTICE_SITES, MAX_PARTICLES, MAX_STEPS, MAX_SUPPORT_SPACINGS};

use serde::{Deserialize, Deserializer, Serialize};
use std::fmt;

/// The built-in default scene (the thesis experiment with 20 000+ particles).
pub const DEFAULT_SCENE: &str = include_str!("../../scenes/default.toml");
/// The name the built-in scene is reported under.
pub const DEFAULT_SCENE_NAME: &str = "<built-in default.toml>";

/// A whole scene file.
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Scene {
    /// Free text shown in reports.
    #[serde(default)]
    pub title: String,
    /// 2 or 3.
    pub dimension: u32,
    /// Simulated time to run, s.
    pub duration: f64,
    /// Time step, s.
    pub dt: f64,
    /// States written per simulated second (default 24).
    #[serde(default = "default_output_rate")]
    pub output_rate: f64,
    /// Artificial terminal velocity, m/s, or `"off"` (default 10; docs/model.md, time integration).
    #[serde(default)]
    pub v_max: VMax,
    /// Go on past a broken physics rule with a warning (docs/health.md, "Physics
    /// rules"; `--allow-unphysical` sets it).
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub allow_unphysical: bool,
    pub container: Container,
    pub fluid: Fluid,
    pub sph: Sph,
    #[serde(default)]
    pub wall: Wall,
    #[serde(default)]
    pub timeline: Timeline,
}

fn default_output_rate() -> f64 {
    24.0
}

/// The speed cap: a number in m/s, or the string `"off"`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum VMax {
    Off,
    Limit(f64),
}

impl Default for VMax {
    fn default() -> Self {
        VMax::Limit(10.0)
    }
}

/// Written as it is read, so a scene (a scaled one too) round-trips through TOML.
impl Serialize for VMax {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        match self {
            VMax::Off => s.serialize_str("off"),
            VMax::Limit(v) => s.serialize_f64(*v),
        }
    }
}

impl<'de> Deserialize<'de> for VMax {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl serde::de::Visitor<'_> for V {
            type Value = VMax;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("a speed in m/s or the string \"off\"")
            }
            fn visit_f64<E: serde::de::Error>(self, v: f64) -> Result<VMax, E> {
                Ok(VMax::Limit(v))
            }
            fn visit_i64<E: serde::de::Error>(self, v: i64) -> Result<VMax, E> {
                Ok(VMax::Limit(v as f64))
            }
            fn visit_u64<E: serde::de::Error>(self, v: u64) -> Result<VMax, E> {
                Ok(VMax::Limit(v as f64))
            }
            fn visit_str<E: serde::de::Error>(self, v: &str) -> Result<VMax, E> {
                match v {
                    "off" => Ok(VMax::Off),
                    _ => Err(E::invalid_value(serde::de::Unexpected::Str(v), &self)),
                }
            }
        }
        d.deserialize_any(V)
    }
}

/// The rounded box, given by its outer corners.
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Container {
    /// Lower corner, m (2 or 3 numbers, as `dimension`).
    pub min: Vec<f64>,
    /// Upper corner, m.
    pub max: Vec<f64>,
    /// Edge and corner radius, m; 0 < r ≤ half the shortest side.
    pub corner_radius: f64,
}

/// The initial fluid: shapes filled on a regular lattice.
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Fluid {
    /// Lattice spacing, m.
    pub spacing: f64,
    /// Random offset of each particle, as a fraction of the spacing, in [0, 0.5).
    #[serde(default)]
    pub jitter: f64,
    /// Seed of the jitter.
    #[serde(default)]
    pub seed: u64,
    /// Mass of each particle, kg. Give this or `rest_density` (or both).
    pub particle_mass: Option<f64>,
    /// Rest density ρ0, kg/m³ (kg/m² in 2D). Without it, ρ0 is the SPH density of a
    /// particle inside the lattice.
    pub rest_density: Option<f64>,
    /// Balls of fluid.
    #[serde(default)]
    pub ball: Vec<Ball>,
    /// Boxes of fluid.
    #[serde(default)]
    pub block: Vec<Block>,
}

#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Ball {
    pub centre: Vec<f64>,
    pub radius: f64,
    /// Initial velocity of its particles, m/s (default at rest).
    #[serde(default)]
    pub velocity: Option<Vec<f64>>,
}

#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Block {
    pub min: Vec<f64>,
    pub max: Vec<f64>,
    /// Initial velocity of its particles, m/s (default at rest).
    #[serde(default)]
    pub velocity: Option<Vec<f64>>,
}

/// SPH method parameters.
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Sph {
    /// Smoothing length h, m: the support of Müller's kernels, half the B-spline's.
    pub h: f64,
    /// `"muller"` (default) or `"bspline"`.
    #[serde(default)]
    pub kernel: KernelSet,
    /// `"wcsph"` (default): weakly compressible, pressure from `eos`; `"dfsph"`:
    /// divergence-free SPH, pressure from two solves per step and a CFL time step
    /// (docs/model.md, incompressible solver).
    #[serde(default)]
    pub solver: SolverKind,
    /// The equation of state: required by WCSPH, refused with DFSPH (which has none).
    #[serde(default)]
    pub eos: Option<Eos>,
    /// DFSPH's tolerances, iteration cap and time-step rule (only with `solver = "dfsph"`).
    #[serde(default)]
    pub dfsph: Option<Dfsph>,
    /// `"clamp"` (default): pressures below zero are set to zero; `"keep"`: the equation
    /// of state's negative pressures act as attraction. Free-surface particles have too
    /// few neighbours, so their density is low and, kept, their negative pressure pulls
    /// the surface inward at ≈ c²/h: a block of fluid at rest implodes within a few
    /// hundredths of a second (thesis-3d: kinetic energy 1.1e4 J after 0.04 s).
    #[serde(default)]
    pub negative_pressure: NegativePressure,
    #[serde(default)]
    pub viscosity: Viscosity,
    /// `"symmetric"` (default): a = −Σ m (p_i/ρ_i² + p_j/ρ_j²) ∇W; `"muller"`: the
    /// thesis's −Σ m (p_i + p_j)/(2ρ_j) ∇W / ρ_i (docs/model.md, pressure force).
    #[serde(default)]
    pub pressure_force: PressureForce,
}

/// The discrete pressure gradient (docs/model.md, pressure force).
#[derive(Clone, Copy, Debug, Default, Deserialize, Serialize, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
pub enum PressureForce {
    /// Monaghan's p_i/ρ_i² + p_j/ρ_j²: recovers ∇p and conserves energy.
    #[default]
    Symmetric,
    /// Müller's (p_i + p_j)/(2ρ_j), divided by ρ_i: about half of ∇p on a lattice.
    Muller,
}

/// What the equation of state does below rest density.
#[derive(Clone, Copy, Debug, Default, Deserialize, Serialize, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
pub enum NegativePressure {
    #[default]
    Clamp,
    Keep,
}

/// How pressure is found (docs/model.md).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum SolverKind {
    /// Weakly compressible: pressure from the equation of state, a fixed dt.
    #[default]
    Wcsph,
    /// Divergence-free SPH (Bender & Koschier 2015, 2017).
    Dfsph,
}

/// DFSPH's settings (docs/model.md, incompressible solver); every field has a default.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Dfsph {
    /// The density solve stops when the mean compression (ρ* − ρ0)/ρ0 is below this
    /// (default 0.001, 0.1 %).
    #[serde(default = "default_density_error")]
    pub density_error: f64,
    /// The divergence solve stops when the mean dρ/dt · dt/ρ0 is below this (default 0.001).
    #[serde(default = "default_divergence_error")]
    pub divergence_error: f64,
    /// The most iterations of either solve per step (default 100); a solve that
    /// reaches it is counted and reported.
    #[serde(default = "default_max_iterations")]
    pub max_iterations: u32,
    /// The CFL number λ of dt = λ · spacing / max |v| (default 0.4), within
    /// [`dt_min`](Self::dt_min), the scene's `dt`.
    #[serde(default = "default_cfl")]
    pub cfl: f64,
    /// The smallest time step, s (default the scene's `dt` / 100).
    #[serde(default)]
    pub dt_min: Option<f64>,
    /// ω of the relaxed Jacobi iterations, κ += ω α s (default 0.6): plain Jacobi
    /// (ω = 1) diverges on the shortest waves of a lattice (docs/model.md,
    /// incompressible solver).
    #[serde(default = "default_relaxation")]
    pub relaxation: f64,
}

fn default_density_error() -> f64 {
    0.001
}
fn default_divergence_error() -> f64 {
    0.001
}
fn default_max_iterations() -> u32 {
    100
}
fn default_cfl() -> f64 {
    0.4
}
fn default_relaxation() -> f64 {
    0.6
}

impl Default for Dfsph {
    fn default() -> Self {
        Self {
            density_error: default_density_error(),
            divergence_error: default_divergence_error(),
            max_iterations: default_max_iterations(),
            cfl: default_cfl(),
            dt_min: None,
            relaxation: default_relaxation(),
        }
    }
}

/// The kernel family (docs/model.md, kernels); the discriminant is the shaders'
/// `KERNEL` (shaders/common.wgsl).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum KernelSet {
    /// poly6 density, spiky pressure gradient, viscosity-kernel Laplacian.
    #[default]
    Muller = 0,
    /// Monaghan–Lattanzio cubic B-spline for density and pressure gradient.
    Bspline = 1,
}

impl KernelSet {
    /// The support radius for smoothing length `h`: h (Müller) or 2h (B-spline); also
    /// the grid cell side.
    pub fn support(self, h: f64) -> f64 {
        match self {
            KernelSet::Muller => h,
            KernelSet::Bspline => 2.0 * h,
        }
    }
}

/// Equation of state.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(tag = "kind", rename_all = "lowercase", deny_unknown_fields)]
pub enum Eos {
    /// Müller's p = k (ρ − ρ0); k in m²/s² (k = c²).
    Linear { k: f64 },
    /// Tait: p = B ((ρ/ρ0)^γ − 1), B in Pa; γ default 7.
    Tait {
        b: f64,
        #[serde(default = "default_gamma")]
        gamma: f64,
    },
}

fn default_gamma() -> f64 {
    7.0
}

/// Viscosity model.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(tag = "kind", rename_all = "lowercase", deny_unknown_fields)]
pub enum Viscosity {
    /// Müller: f = μ Σ m (v_j − v_i)/ρ_j ∇²W; μ in Pa·s.
    Laplacian { mu: f64 },
    /// Monaghan artificial viscosity with α, β (β default 0) and η² = eta2 · h²
    /// (eta2 default 0.01).
    Monaghan {
        alpha: f64,
        #[serde(default)]
        beta: f64,
        #[serde(default = "default_eta2")]
        eta2: f64,
    },
}

fn default_eta2() -> f64 {
    0.01
}

impl Default for Viscosity {
    fn default() -> Self {
        Viscosity::Laplacian { mu: 0.001 }
    }
}

/// The wall: its damped spring and whether it counts in the density (docs/model.md, walls).
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Wall {
    /// Spring stiffness K, N/m (default 500 000). Sets the contact time, not the bounce.
    #[serde(default = "default_stiffness")]
    pub stiffness: f64,
    /// Damping ratio ξ ∈ [0, 1) (default 0.2): the normal speed is scaled by
    /// e^(−πξ/√(1−ξ²)).
    #[serde(default = "default_damping_ratio")]
    pub damping_ratio: f64,
    /// The wall's share of each particle's density and the matching wall pressure
    /// force, from the distance to the wall (default true; docs/model.md, walls).
    #[serde(default = "default_wall_density")]
    pub density: bool,
}

fn default_wall_density() -> bool {
    true
}

fn default_stiffness() -> f64 {
    500_000.0
}
fn default_damping_ratio() -> f64 {
    0.2
}

impl Default for Wall {
    fn default() -> Self {
        Self { stiffness: default_stiffness(), damping_ratio: default_damping_ratio(), density: default_wall_density() }
    }
}

/// What changes with time: gravity, the box's angle, the central force.
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Timeline {
    /// Keyframes `[t, g]` (s, m/s²), linearly interpolated, held before the first and
    /// after the last. Two keyframes at one time make a jump. Default: 9.81 always.
    #[serde(default = "default_gravity")]
    pub gravity: Vec<Vec<f64>>,
    /// Keyframes `[t, angle]` (s, degrees) of the box's turn about Z. Default: 0.
    #[serde(default = "default_angle")]
    pub box_angle: Vec<Vec<f64>>,
    /// Intervals where the central force is on.
    #[serde(default)]
    pub central_force: Vec<CentralForce>,
}

fn default_gravity() -> Vec<Vec<f64>> {
    vec![vec![0.0, 9.81]]
}
fn default_angle() -> Vec<Vec<f64>> {
    vec![vec![0.0, 0.0]]
}

impl Default for Timeline {
    fn default() -> Self {
        Self { gravity: default_gravity(), box_angle: default_angle(), central_force: Vec::new() }
    }
}

/// The central force (docs/model.md), on during [start, end).
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct CentralForce {
    pub start: f64,
    pub end: f64,
    /// F, newtons on each particle (the acceleration is F/m).
    pub force: f64,
    /// R, m: particles farther than this from the centre feel no force.
    pub radius: f64,
    /// The point the force pulls towards, m.
    pub centre: Vec<f64>,
    /// μ_f: while on, v ← (1 − μ_f) v each step for particles within R (default 0).
    #[serde(default)]
    pub friction: f64,
}
