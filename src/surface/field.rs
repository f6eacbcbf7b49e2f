//! The particles a surface is extracted from, in cell order with the density at their
//! current positions, and the two surface fields with their gradients: the colour
//! field and Zhu–Bridson's (docs/surface.md). The sums run over `sums::FieldParticles`
//! in fixed lanes; the GPU sums the same terms one after another (shaders/field.wgsl),
//! so the two agree to rounding.

use super::carriers;
use super::sums::{FieldParticles, ZbSums};
use super::{FieldKind, Refine, SurfaceParams};
use crate::sim::container::RoundedBox;
use crate::sim::cpu::grid::{self, Grid};
use crate::sim::cpu::{Consts, Particles, density};
use crate::sim::params::Params;
use crate::sim::real::{Real, Vec3};

/// Particles sorted into the uniform grid, with ρ and p recomputed where they are now.
pub struct Cloud<R> {
    pub grid: Grid,
    pub consts: Consts<R>,
    pub container: RoundedBox<R>,
    pub dim: u32,
    /// Sorted positions, densities, pressures; `id[i]` is the input index of sorted i.
    pub pos: Vec<Vec3<R>>,
    pub density: Vec<R>,
    pub pressure: Vec<R>,
    pub id: Vec<u32>,
    /// m/ρ per sorted particle.
    pub volume: Vec<R>,
    /// Zhu–Bridson particle radius r̄.
    pub zb_radius: R,
    /// Each sorted particle's neighbours within the support (itself excluded).
    pub neighbours: density::Neighbours,
    /// Spray: sorted particles with too few neighbours to carry the surface
    /// ([`SurfaceParams::spray_neighbours`]); the fields leave them out.
    pub spray: Vec<bool>,
    /// The sorted particles whose template marching spheres tests (`carriers::find`).
    pub carries: Vec<bool>,
    /// Each carrier's lean, zero where it tests its whole template (`carriers::find`).
    pub lean: Vec<Vec3<R>>,
    /// A droplet's radius: the particle's, half the spacing.
    pub droplet_radius: f32,
    /// What the fields sum over.
    sums: FieldParticles<R>,
}

/// A field value and its gradient.
#[derive(Clone, Copy, Debug)]
pub struct Sample<R> {
    pub value: R,
    pub grad: Vec3<R>,
}

impl<R: Real> Cloud<R> {
    /// Sorts `pos` (any order) into cells and computes the density there.
    pub fn new(params: &Params, sp: &SurfaceParams, pos: &[[f32; 3]]) -> Self {
        let points: Vec<[f64; 3]> = pos.iter().map(|p| p.map(f64::from)).collect();
        let mut particles = Particles::<R>::new(&points);
        // The CPU solver's finer cells: about half the candidates of the GPU's.
        let mut grid = Grid::fine(params);
        grid::build(&mut grid, &mut particles);
        let consts = Consts::<R>::new(params);
        let (mut rho, mut p) = (vec![R::zero(); pos.len()], vec![R::zero(); pos.len()]);
        let neighbours = density::compute(&grid, &particles.pos, &consts, &mut rho, &mut p);
        let volume: Vec<R> = rho.iter().map(|&r| consts.mass / r).collect();
        let fewest = sp.spray_neighbours(params.dim, params.support, params.spacing) as usize;
        let spray: Vec<bool> = (0..pos.len()).map(|i| neighbours.of(i).len() < fewest).collect();
        let carriers::Carriers { carries, lean } = carriers::find(params, sp, &particles.pos, &neighbours, &spray);
        let sums = FieldParticles::new(&grid, &particles.pos, &volume, &spray);
        Self {
            grid,
            consts,
            container: params.container.cast(),
            dim: params.dim,
            pos: particles.pos,
            density: rho,
            pressure: p,
            id: particles.id,
            volume,
            zb_radius: R::c(sp.zb_radius * params.support),
            neighbours,
            spray,
            carries,
            lean,
            droplet_radius: (0.5 * params.spacing) as f32,
            sums,
        }
    }

    /// Sorted copy of a per-input-particle array.
    pub fn sorted<T: Copy>(&self, by_input: &[T]) -> Vec<T> {
        self.id.iter().map(|&i| by_input[i as usize]).collect()
    }

    /// c(q) and ∇c(q) (as every field here, over the particles that are not spray).
    pub fn colour(&self, q: Vec3<R>) -> Sample<R> {
        self.colour_sums::<true>(q)
    }

    /// c(q), and ∇c(q) when `GRAD` (the window test needs no gradient).
    #[inline(always)]
    fn colour_sums<const GRAD: bool>(&self, q: Vec3<R>) -> Sample<R> {
        let k = &self.consts.kernels;
        let c = self.sums.colour::<GRAD>(q, self.consts.support2, k.poly6_c);
        Sample { value: c.value, grad: c.grad }
    }

    /// The part of c(q) from sorted particle i and its neighbours: a lower bound of c(q)
    /// (every term is ≥ 0), from about 34 terms instead of the cells' 200 or so.
    pub fn colour_from(&self, i: usize, q: Vec3<R>) -> R {
        let k = &self.consts.kernels;
        let term =
            |j: usize| if self.spray[j] { R::zero() } else { self.volume[j] * k.poly6((q - self.pos[j]).norm2()) };
        self.neighbours.of(i).iter().fold(term(i), |c, &j| c + term(j as usize))
    }

    /// φ(q) = |q − q̄| − r̄ and ∇φ, with weights k(s) = max(0, (1 − s²)³), s = |q − q_j|/support.
    /// All radii equal, so ∇r̄ = 0; ∇q̄ comes from the weights' gradients (docs/surface.md).
    /// Where no particle is within the support, φ = support (outside) and ∇φ = 0.
    pub fn zhu_bridson(&self, q: Vec3<R>) -> Sample<R> {
        self.zhu_bridson_sums::<true>(q)
    }

    /// φ(q), and ∇φ when `GRAD`: the value's sums are the same either way, so is its bits.
    #[inline(always)]
    fn zhu_bridson_sums<const GRAD: bool>(&self, q: Vec3<R>) -> Sample<R> {
        self.zb_sample(self.sums.zhu_bridson::<GRAD>(q, R::one() / self.consts.support2), GRAD)
    }

    /// φ and (when `grad`) ∇φ from Zhu–Bridson's sums.
    fn zb_sample(&self, sums: ZbSums<R>, grad: bool) -> Sample<R> {
        let ZbSums { k: s, kd: sd, grad_k: gs, m } = sums;
        let value = self.zb_value(s, sd);
        if !grad || s <= R::zero() {
            return Sample { value, grad: Vec3::zero() };
        }
        // q̄ − q = sd / s; u = (q − q̄)/|q − q̄|.
        let off = sd / s;
        let dist = off.norm();
        if dist <= R::zero() {
            return Sample { value, grad: Vec3::zero() };
        }
        let u = -off / dist;
        let ou = off.dot(u);
        let grad = Vec3::new(
            u.x - (m[0].dot(u) - gs.x * ou) / s,
            u.y - (m[1].dot(u) - gs.y * ou) / s,
            u.z - (m[2].dot(u) - gs.z * ou) / s,
        );
        Sample { value, grad }
    }

    /// φ from Zhu–Bridson's value sums Σ K and Σ K d: |q − q̄| − r̄ with q̄ − q = Σ K d / Σ K;
    /// `support` (outside) where no particle is near, −r̄ where q = q̄.
    fn zb_value(&self, s: R, sd: Vec3<R>) -> R {
        if s <= R::zero() {
            return self.consts.kernels.support;
        }
        let dist = (sd / s).norm();
        if dist <= R::zero() { -self.zb_radius } else { dist - self.zb_radius }
    }

    /// The chosen field's values at G points, their candidates gathered once where the
    /// points lie close enough for the grid's spans to fit (a template group's do: about
    /// half a support apart), else one by one; to rounding, [`Self::value`] at each.
    pub fn values<const G: usize>(&self, kind: FieldKind, qs: &[Vec3<R>; G]) -> [R; G] {
        if !self.near(qs) {
            return qs.map(|q| self.value(kind, q));
        }
        match kind {
            FieldKind::Colour => self.sums.colour_values(qs, self.consts.support2, self.consts.kernels.poly6_c),
            FieldKind::ZhuBridson => {
                self.sums.zhu_bridson_values(qs, R::one() / self.consts.support2).map(|z| self.zb_value(z.k, z.kd))
            }
        }
    }

    /// Whether the points' box is no wider than the grid takes (`Grid::widest_box`).
    fn near(&self, qs: &[Vec3<R>]) -> bool {
        let reach = R::c(self.grid.widest_box());
        let spread = |a: fn(&Vec3<R>) -> R| {
            let (lo, hi) = qs.iter().fold((a(&qs[0]), a(&qs[0])), |(l, h), q| (l.min(a(q)), h.max(a(q))));
            hi - lo <= reach
        };
        spread(|q| q.x) && spread(|q| q.y) && spread(|q| q.z)
    }

    /// The chosen field.
    pub fn field(&self, kind: FieldKind, q: Vec3<R>) -> Sample<R> {
        match kind {
            FieldKind::Colour => self.colour(q),
            FieldKind::ZhuBridson => self.zhu_bridson(q),
        }
    }

    /// The chosen field's value alone (the same bits as [`Self::field`]'s).
    pub fn value(&self, kind: FieldKind, q: Vec3<R>) -> R {
        match kind {
            FieldKind::Colour => self.colour_sums::<false>(q).value,
            FieldKind::ZhuBridson => self.zhu_bridson_sums::<false>(q).value,
        }
    }
}

/// How a field's samples are judged and refined: one rule for both fields.
#[derive(Clone, Copy, Debug)]
pub struct Rule<R> {
    pub kind: FieldKind,
    pub refine: Refine,
    pub lo: R,
    pub hi: R,
    pub steps: u32,
    pub alpha: R,
    pub iso: R,
}

/// Halvings of a descent step that would leave the window.
pub const HALVINGS: u32 = 4;

impl<R: Real> Rule<R> {
    /// `window`: [`SurfaceParams::window`].
    pub fn new(sp: &SurfaceParams, (lo, hi): (f64, f64)) -> Self {
        Self {
            kind: sp.field,
            refine: sp.refine,
            lo: R::c(lo),
            hi: R::c(hi),
            steps: sp.descent_steps,
            alpha: R::c(sp.descent_alpha),
            iso: R::c(sp.iso),
        }
    }

    /// Whether a field value is in the window.
    pub fn accepts(&self, value: R) -> bool {
        value >= self.lo && value <= self.hi
    }

    /// The level Newton steps refine onto (φ = 0, or the colour's iso level); `None` for
    /// the thesis's descent.
    pub fn newton_target(&self) -> Option<R> {
        match (self.kind, self.refine) {
            (FieldKind::ZhuBridson, _) => Some(R::zero()),
            (FieldKind::Colour, Refine::Newton) => Some(self.iso),
            (FieldKind::Colour, Refine::Descent) => None,
        }
    }

    /// One Newton step from `q` (sample `s`) onto the level `target`.
    pub fn newton(target: R, q: Vec3<R>, s: &Sample<R>) -> Vec3<R> {
        let g2 = s.grad.norm2();
        if g2 > R::zero() { q - s.grad * ((s.value - target) / g2) } else { q }
    }

    /// `steps` refinement steps from `q` (sample `s`): the point and its sample.
    pub fn refine(&self, cloud: &Cloud<R>, mut q: Vec3<R>, mut s: Sample<R>) -> (Vec3<R>, Sample<R>) {
        for _ in 0..self.steps {
            match self.newton_target() {
                Some(target) => q = Self::newton(target, q, &s),
                None => {
                    let mut step = s.grad * self.alpha;
                    for _ in 0..=HALVINGS {
                        let t = cloud.field(self.kind, q - step);
                        if t.value >= self.lo {
                            q -= step;
                            s = t;
                            break;
                        }
                        step = step * R::c(0.5);
                    }
                    continue;
                }
            }
            s = cloud.field(self.kind, q);
        }
        (q, s)
    }

    /// The outward unit normal, `None` where the gradient vanishes.
    pub fn normal(&self, s: &Sample<R>) -> Option<Vec3<R>> {
        let g = s.grad.norm();
        if g.is_nan() || g <= R::zero() {
            return None;
        }
        Some(match self.kind {
            FieldKind::Colour => -s.grad / g,
            FieldKind::ZhuBridson => s.grad / g,
        })
    }
}
