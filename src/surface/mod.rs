//! Surface extraction and the sensor (docs/surface.md): the colour field and its
//! Zhu–Bridson alternative (`field`), marching-spheres surfels in 3D (`spheres`), the
//! level curve in 2D (`curve`), the sensor slice (`sensor`), and a marching-cubes
//! reference surface with the quality figures (`reference`). These are the CPU twins of
//! the GPU passes in src/gpu/ (spheres, curve, sensor), generic over f32 and f64.

pub mod carriers;
pub mod curve;
pub mod field;
#[cfg(feature = "desktop")]
pub mod reference;
pub mod sensor;
pub mod spheres;
pub mod spray;
mod sums;

use encase::ShaderType;
use thiserror::Error;

#[derive(Debug, Error)]
pub enum SurfaceError {
    #[error("{what} must be {expected}, got {got}")]
    Param { what: &'static str, expected: &'static str, got: String },
    #[error("marching spheres needs a 3D scene and the level curve a 2D one; this scene is {0}D")]
    Dimension(u32),
    #[error("the reference surface: {0}")]
    Reference(String),
}

/// One surface element, as the GPU passes write it (`struct Surfel` in
/// shaders/surfels.wgsl): a disc (3D) or a segment (2D; normal in the plane, radius =
/// half its length). `value`: the field at `pos`, for colouring. The vectors are WGSL's
/// `vec3<f32>`: 12 bytes at a 16-byte alignment, each followed by a scalar.
#[derive(Clone, Copy, Debug, Default, PartialEq, ShaderType)]
pub struct Surfel {
    #[shader(align(16))]
    pub pos: [f32; 3],
    pub radius: f32,
    #[shader(align(16))]
    pub normal: [f32; 3],
    pub value: f32,
}

/// The scalar field whose level set is the surface.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum FieldKind {
    /// c(q) = Σ m_j/ρ_j W_poly6(q − q_j); surface where c is small but positive.
    Colour,
    /// φ(q) = |q − q̄| − r̄ (Zhu & Bridson 2005); surface at φ = 0.
    #[default]
    ZhuBridson,
}

/// Which surface is drawn and extracted (docs/surface.md, "Which surface").
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Preset {
    /// Where the fluid ends: Zhu–Bridson's φ = 0, Newton-refined (the default).
    #[default]
    Fluid,
    /// The thesis's colour level c ≈ 0 by descent, about one support outside the fluid.
    Thesis,
}

impl Preset {
    pub fn params(self) -> SurfaceParams {
        match self {
            Preset::Fluid => SurfaceParams::default(),
            Preset::Thesis => SurfaceParams::thesis(),
        }
    }

    pub fn name(self) -> &'static str {
        match self {
            Preset::Fluid => "fluid surface",
            Preset::Thesis => "thesis surface",
        }
    }
}

/// The refinement of a colour-field surface point (docs/surface.md).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Refine {
    /// The thesis's gradient descent q ← q − α ∇c toward c ≈ 0, the step halved (up to
    /// four times, else the point stays) where it would leave the window's lower end.
    #[default]
    Descent,
    /// Newton steps to the level `iso`: q ← q − (c − iso) ∇c/|∇c|².
    Newton,
}

/// The knobs of marching spheres and the level curve (defaults: docs/surface.md).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SurfaceParams {
    pub field: FieldKind,
    /// Template points per particle (k).
    pub template_points: u32,
    /// Template radius as a fraction of the kernel support.
    pub template_radius: f64,
    /// The colour window [min, max]: a point is a surface point when min ≤ c ≤ max.
    pub min_colour: f64,
    pub max_colour: f64,
    /// How a colour-field surface point is refined.
    pub refine: Refine,
    /// Refinement steps after the window test (0: none).
    pub descent_steps: u32,
    /// `Refine::Descent`: q ← q − α ∇c(q) per step.
    pub descent_alpha: f64,
    /// The colour level of the reference surface and of `Refine::Newton`.
    pub iso: f64,
    /// Zhu–Bridson: the window φ/support ∈ [min, max]; its refinement is always the
    /// Newton step to φ = 0 (|∇φ| ≈ 1, so α is not needed).
    pub zb_window: [f64; 2],
    /// Zhu–Bridson particle radius r̄, as a fraction of the kernel support.
    pub zb_radius: f64,
    /// Splat radius as a multiple of the template's mean point spacing 2R/√k.
    pub splat_scale: f64,
    /// 2D level curve: cells per side (N_res).
    pub resolution: u32,
    /// Spray: a particle with fewer neighbours than this fraction of a particle's inside
    /// a fluid at rest is a droplet, not part of the surface (0: none; docs/surface.md).
    pub spray: f64,
    /// The rim: a particle with fewer neighbours than this fraction of a particle's inside
    /// a fluid at rest is on the fluid's rim, and only the rim's particles test their
    /// template points (docs/surface.md, "Which particles"; 2 or more: every particle,
    /// the thesis's rule).
    pub rim: f64,
    /// The cap: a rim particle that leans out of its neighbourhood (`lean`) tests only
    /// the template points whose direction makes a cosine of at least this with its lean
    /// (−1: every point, the thesis's rule).
    pub cap: f64,
    /// A particle leans when it lies farther than this, in spacings, from the weighted
    /// centre of its neighbours; one that does not tests its whole template.
    pub lean: f64,
}

/// The product's surface: Zhu–Bridson, where the fluid ends (docs/surface.md).
impl Default for SurfaceParams {
    fn default() -> Self {
        Self { field: FieldKind::ZhuBridson, ..Self::thesis() }
    }
}

impl SurfaceParams {
    /// The thesis's surface: the colour field walked down to c ≈ 0 by descent.
    pub fn thesis() -> Self {
        Self {
            field: FieldKind::Colour,
            template_points: 96,
            template_radius: 0.85,
            min_colour: 1e-6,
            max_colour: 0.1,
            refine: Refine::Descent,
            descent_steps: 3,
            descent_alpha: 0.01,
            iso: 0.001,
            zb_window: [0.0, 1.0],
            zb_radius: ZB_RADIUS,
            splat_scale: 1.5,
            resolution: 200,
            spray: 0.1,
            rim: RIM,
            cap: CAP,
            lean: LEAN,
        }
    }
}

/// r̄ = 0.3 support (Zhu & Bridson take a kernel radius of 2–4 particle radii): the zero
/// level then lies where splashsurf_lib's mesh does on lattice balls of support 2 and
/// 2.6 spacings (docs/surface.md, "Which surface").
pub const ZB_RADIUS: f64 = 0.3;

/// A rim particle has lost 30 % of a resting neighbourhood: the outer layer of a lattice
/// ball at support 2.6 spacings (docs/surface.md, "Which particles").
pub const RIM: f64 = 0.7;

/// The cap's half-angle is 60°: on issue 19's ball the surfels of the points beyond it
/// lie within a splat of those inside it (docs/surface.md, "Which particles").
pub const CAP: f64 = 0.5;

/// A particle on a flat face lies about half a spacing out of its neighbourhood's centre;
/// one in a sheet one particle thick, none.
pub const LEAN: f64 = 0.2;

/// The lowest colour level: the field is summed in f32 (about 7 digits), so a lower
/// level is the edge of the supports itself, where the reference mesh degenerates.
pub const MIN_ISO: f64 = 1e-6;

/// Template points in a group of neighbours: the GPU's threads of one particle run in
/// lanes of 8 consecutive points, which then walk nearly the same cells and mostly pass
/// or fail the window together; the CPU sums half a group's fields over one gather.
pub const TEMPLATE_GROUP: usize = 8;

/// An order of `points` in groups of [`TEMPLATE_GROUP`]: the first point left, then the
/// points left nearest to it.
fn neighbourly(points: &[[f64; 3]]) -> Vec<usize> {
    let mut left: Vec<usize> = (0..points.len()).collect();
    let mut order = Vec::with_capacity(points.len());
    while let Some(&first) = left.first() {
        let d2 = |j: &usize| (0..3).map(|a| (points[*j][a] - points[first][a]).powi(2)).sum::<f64>();
        left.sort_by(|a, b| d2(a).total_cmp(&d2(b)));
        let take = left.len().min(TEMPLATE_GROUP);
        order.extend(left.drain(..take));
    }
    order
}

/// The neighbours (itself excluded) of a particle inside a fluid at rest on the lattice:
/// (4/3)π(s/Δx)³ − 1 in 3D, π(s/Δx)² − 1 in 2D.
fn resting_neighbours(dim: u32, support: f64, spacing: f64) -> f64 {
    let r = support / spacing;
    let full = if dim == 3 { 4.0 / 3.0 * std::f64::consts::PI * r.powi(3) } else { std::f64::consts::PI * r * r };
    (full - 1.0).max(0.0)
}

impl SurfaceParams {
    /// Checks the ranges; a bad value is a user error, not a panic.
    pub fn validate(&self) -> Result<(), SurfaceError> {
        let bad = |what, expected, got: String| Err(SurfaceError::Param { what, expected, got });
        if !(1..=4096).contains(&self.template_points) {
            return bad("the template point count", "in 1..=4096", self.template_points.to_string());
        }
        if !(self.template_radius > 0.0 && self.template_radius <= 1.0) {
            return bad("the template radius", "in (0, 1] supports", self.template_radius.to_string());
        }
        if !(self.min_colour > 0.0 && self.min_colour <= self.max_colour && self.max_colour.is_finite()) {
            return bad("the colour window", "0 < min ≤ max", format!("[{}, {}]", self.min_colour, self.max_colour));
        }
        if !(self.descent_alpha.is_finite() && self.descent_alpha >= 0.0) || self.descent_steps > 100 {
            return bad(
                "the descent",
                "α ≥ 0 and at most 100 steps",
                format!("α = {}, {} steps", self.descent_alpha, self.descent_steps),
            );
        }
        if !(MIN_ISO..1.0).contains(&self.iso) {
            return bad("the iso level", "in [1e-6, 1)", format!("{:e}", self.iso));
        }
        let [lo, hi] = self.zb_window;
        if !(lo <= hi && lo.is_finite() && hi.is_finite() && self.zb_radius > 0.0 && self.zb_radius.is_finite()) {
            return bad(
                "the Zhu–Bridson window and radius",
                "min ≤ max, r > 0",
                format!("[{lo}, {hi}], r = {}", self.zb_radius),
            );
        }
        if !(self.splat_scale > 0.0 && self.splat_scale.is_finite()) {
            return bad("the splat scale", "> 0", self.splat_scale.to_string());
        }
        if !(0.0..=1.0).contains(&self.spray) {
            return bad("the spray fraction", "in [0, 1]", self.spray.to_string());
        }
        if !(0.0..=4.0).contains(&self.rim) {
            return bad("the rim fraction", "in [0, 4]", self.rim.to_string());
        }
        if !(-1.0..=1.0).contains(&self.cap) {
            return bad("the cap's cosine", "in [-1, 1]", self.cap.to_string());
        }
        if !(self.lean >= 0.0 && self.lean.is_finite()) {
            return bad("the lean", "≥ 0 spacings", self.lean.to_string());
        }
        if !(50..=500).contains(&self.resolution) {
            return bad("the level-curve resolution N_res", "in 50..=500", self.resolution.to_string());
        }
        Ok(())
    }

    /// The template's points, `radius` from the centre: a Fibonacci sphere (golden-angle
    /// spiral, equal-area bands), as f32 so the CPU and the GPU use the same bits, in
    /// groups of [`TEMPLATE_GROUP`] neighbouring points ([`neighbourly`]).
    pub fn template(&self, support: f64) -> Vec<[f32; 3]> {
        let k = self.template_points as usize;
        let r = self.template_radius * support;
        let golden = std::f64::consts::PI * (3.0 - 5f64.sqrt());
        let spiral: Vec<[f64; 3]> = (0..k)
            .map(|i| {
                let z = 1.0 - (2.0 * i as f64 + 1.0) / k as f64;
                let s = (1.0 - z * z).sqrt();
                let a = golden * i as f64;
                [r * s * a.cos(), r * s * a.sin(), r * z]
            })
            .collect();
        neighbourly(&spiral).into_iter().map(|i| spiral[i].map(|x| x as f32)).collect()
    }

    /// The window [lo, hi] a point's field value must fall in: the colour window, or
    /// for Zhu–Bridson `zb_window` × support, and on the 2D curve's grid (`cell`: its
    /// cell sides) ± half a cell's diagonal around φ = 0, so that every cell the curve
    /// crosses has a corner in it to refine onto the curve.
    pub fn window(&self, support: f64, cell: Option<[f32; 2]>) -> (f64, f64) {
        match (self.field, cell) {
            (FieldKind::Colour, _) => (self.min_colour, self.max_colour),
            (FieldKind::ZhuBridson, None) => (self.zb_window[0] * support, self.zb_window[1] * support),
            (FieldKind::ZhuBridson, Some(c)) => {
                let d = 0.5 * f64::from(c[0]).hypot(f64::from(c[1]));
                (-d, d)
            }
        }
    }

    /// The fewest neighbours (within the support, itself excluded) a particle needs to
    /// carry the surface: `spray` × those of a particle inside a fluid at rest
    /// ([`resting_neighbours`]), rounded up.
    pub fn spray_neighbours(&self, dim: u32, support: f64, spacing: f64) -> u32 {
        (self.spray * resting_neighbours(dim, support, spacing)).ceil() as u32
    }

    /// The least lean, squared, in m², for the cap to apply.
    pub fn lean2(&self, spacing: f64) -> f64 {
        (self.lean * spacing).powi(2)
    }

    /// The neighbour count under which a particle is on the rim: `rim` × a resting
    /// particle's, rounded up, as [`Self::spray_neighbours`].
    pub fn rim_neighbours(&self, dim: u32, support: f64, spacing: f64) -> u32 {
        (self.rim * resting_neighbours(dim, support, spacing)).ceil() as u32
    }

    /// The radius of a 3D splat: `splat_scale` × 2R/√k, the spacing of k points spread
    /// evenly over a sphere of radius R (k discs of radius 2R/√k have the sphere's area).
    pub fn splat_radius(&self, support: f64) -> f64 {
        self.splat_scale * 2.0 * self.template_radius * support / f64::from(self.template_points).sqrt()
    }
}
