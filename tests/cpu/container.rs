//! The rounded box and the wall response (docs/model.md, walls), as properties over random
//! boxes, radii and segments in 2D and 3D.

use proptest::prelude::*;
use sphview::scene::init::ContainerSdf;
use sphview::sim::container::{RoundedBox, WallResponse, restitution};
use sphview::sim::real::Vec3;

type V = Vec3<f64>;

#[derive(Debug, Clone)]
struct Case {
    dim: u32,
    min: [f64; 3],
    max: [f64; 3],
    radius_frac: f64,
}

fn boxes() -> impl Strategy<Value = Case> {
    (
        prop_oneof![Just(2u32), Just(3u32)],
        prop::array::uniform3(-5.0..5.0f64),
        prop::array::uniform3(0.05..4.0f64),
        0.01..1.0f64,
    )
        .prop_map(|(dim, lo, size, radius_frac)| Case {
            dim,
            min: lo,
            max: [lo[0] + size[0], lo[1] + size[1], lo[2] + size[2]],
            radius_frac,
        })
}

impl Case {
    fn container(&self) -> RoundedBox<f64> {
        let shortest = (0..self.dim as usize).map(|k| self.max[k] - self.min[k]).fold(f64::INFINITY, f64::min);
        RoundedBox::new(self.dim, self.min, self.max, 0.5 * shortest * self.radius_frac)
    }
    fn size(&self) -> f64 {
        (0..self.dim as usize).map(|k| self.max[k] - self.min[k]).fold(0.0, f64::max)
    }
    /// Maps unit-cube coordinates u ∈ [0, 1]³ to a point, 2D points with z = 0.
    fn at(&self, u: [f64; 3], spread: f64) -> V {
        let c = |k: usize| {
            let mid = 0.5 * (self.min[k] + self.max[k]);
            mid + (u[k] - 0.5) * (self.max[k] - self.min[k]) * spread
        };
        Vec3::new(c(0), c(1), if self.dim == 3 { c(2) } else { 0.0 })
    }
    /// A point inside: shrink towards the centre until the sdf says inside.
    fn inside(&self, u: [f64; 3]) -> V {
        let b = self.container();
        let centre = self.at([0.5; 3], 1.0);
        let mut p = self.at(u, 1.0);
        while b.sdf(p) > 0.0 {
            p = centre + (p - centre) * 0.9;
        }
        p
    }
}

/// Checks everything a contact must satisfy.
fn check_contact(case: &Case, a: V, b: V) -> Result<(), TestCaseError> {
    let boxx = case.container();
    let size = case.size();
    let hit = boxx.intersect(a, b);
    if boxx.sdf(b) <= 0.0 {
        prop_assert!(hit.is_none(), "b inside but a contact was reported");
        return Ok(());
    }
    let c = hit.ok_or_else(|| TestCaseError::fail("b outside but no contact"))?;
    prop_assert!(c.point.is_finite() && c.normal.is_finite(), "NaN contact {c:?}");
    prop_assert!(boxx.sdf(c.point).abs() <= 1e-6 * size, "contact off the surface: sdf {}", boxx.sdf(c.point));
    prop_assert!((c.normal.norm() - 1.0).abs() < 1e-9, "normal not unit");
    // Normal = normalised numerical gradient of the sdf.
    let e = 1e-7 * size;
    let mut g = [0.0; 3];
    for (k, gk) in g.iter_mut().enumerate().take(case.dim as usize) {
        let mut d = [0.0; 3];
        d[k] = e;
        let d = Vec3::from_array(d);
        *gk = (boxx.sdf(c.point + d) - boxx.sdf(c.point - d)) / (2.0 * e);
    }
    let g = Vec3::from_array(g);
    let g = g / g.norm();
    prop_assert!((g - c.normal).norm() < 1e-4, "normal {:?} vs sdf gradient {:?}", c.normal, g);
    // The contact is on the segment, and nothing before it is outside.
    let ab = b - a;
    let t = if ab.norm() > 0.0 { (c.point - a).dot(ab) / ab.norm2() } else { 0.0 };
    prop_assert!((-1e-9..=1.0 + 1e-9).contains(&t), "contact parameter {t}");
    prop_assert!((a + ab * t - c.point).norm() <= 1e-6 * size, "contact off the segment");
    for i in 0..64 {
        let s = t * i as f64 / 64.0;
        prop_assert!(boxx.sdf(a + ab * s) <= 1e-9 * size, "crossed before the contact at s = {s}");
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(2000))]

    #[test]
    fn segments_from_inside_meet_the_surface_exactly(case in boxes(), ua in prop::array::uniform3(0.0..1.0f64), ub in prop::array::uniform3(0.0..1.0f64), spread in prop_oneof![Just(1.2), Just(3.0), Just(2000.0)]) {
        let a = case.inside(ua);
        let b = case.at(ub, spread);
        check_contact(&case, a, b)?;
    }

    #[test]
    fn corner_and_edge_hits(case in boxes(), signs in prop::array::uniform3(prop::bool::ANY), axis_mask in 1usize..8) {
        // From the centre towards a corner (all axes) or an edge (two axes) and beyond.
        let pick = |k: usize| if axis_mask >> k & 1 == 1 { if signs[k] { 1.0 } else { 0.0 } } else { 0.5 };
        let a = case.at([0.5; 3], 1.0);
        let b = case.at([pick(0), pick(1), pick(2)], 1.5);
        check_contact(&case, a, b)?;
    }

    #[test]
    fn degenerate_segments_never_give_nan(case in boxes(), ua in prop::array::uniform3(0.0..1.0f64), ub in prop::array::uniform3(0.0..1.0f64)) {
        let boxx = case.container();
        let a = case.inside(ua);
        // b = a.
        prop_assert!(boxx.intersect(a, a).is_none());
        // a on the surface (the exit towards a far point), then b = a and tangent moves.
        let far = case.at(ub, 3.0);
        if let Some(c) = boxx.intersect(a, far) {
            let s = c.point;
            if let Some(c2) = boxx.intersect(s, s) {
                prop_assert!(c2.point.is_finite() && boxx.sdf(c2.point).abs() <= 1e-6 * case.size());
            }
            // Tangent: perpendicular to the normal, within the plane in 2D.
            let n = c.normal;
            let helper = if n.x.abs() < 0.9 { Vec3::new(1.0, 0.0, 0.0) } else { Vec3::new(0.0, 1.0, 0.0) };
            let mut tan = helper - n * helper.dot(n);
            if case.dim == 2 { tan.z = 0.0; }
            let tan = tan / tan.norm();
            let b = s + tan * (0.3 * case.size());
            if let Some(c3) = boxx.intersect(s, b) {
                prop_assert!(c3.point.is_finite() && c3.normal.is_finite());
                prop_assert!(boxx.sdf(c3.point).abs() <= 1e-6 * case.size());
            }
            // b exactly on the surface: the contact, if any, is b itself.
            if let Some(c4) = boxx.intersect(a, s) {
                prop_assert!((c4.point - s).norm() <= 1e-6 * case.size());
            }
        }
    }

    #[test]
    fn the_wall_never_adds_speed_and_keeps_the_tangent(v in prop::array::uniform3(-20.0..20.0f64), n in prop::array::uniform3(-1.0..1.0f64), xi in 0.0..0.99f64) {
        let n = Vec3::from_array(n);
        prop_assume!(n.norm() > 1e-3);
        let n = n / n.norm();
        let v = Vec3::from_array(v);
        let wall = WallResponse::<f64>::new(xi);
        let out = wall.respond(v, n);
        prop_assert!(out.norm() <= v.norm() * (1.0 + 1e-12));
        let tangent = |x: V| x - n * x.dot(n);
        prop_assert!((tangent(out) - tangent(v)).norm() <= 1e-9 * v.norm().max(1.0));
        if v.dot(n) > 0.0 {
            prop_assert!((out.dot(n) + wall.factor * v.dot(n)).abs() <= 1e-9 * v.norm().max(1.0));
        }
    }

    #[test]
    fn advancing_never_leaves_the_container(case in boxes(), ua in prop::array::uniform3(0.0..1.0f64), v in prop::array::uniform3(-50.0..50.0f64)) {
        let boxx = case.container();
        let wall = WallResponse::<f64>::new(0.2);
        let mut x = case.inside(ua);
        let mut vel = Vec3::from_array(v);
        if case.dim == 2 { vel.z = 0.0; }
        let speed = vel.norm();
        for _ in 0..50 {
            let (nx, nv) = boxx.advance(&wall, x, vel, 0.01);
            prop_assert!(boxx.sdf(nx) <= 0.0, "left the container: sdf {}", boxx.sdf(nx));
            prop_assert!(nv.norm() <= speed * (1.0 + 1e-12));
            x = nx;
            vel = nv;
        }
        let f32box = boxx.cast::<f32>();
        let w32 = WallResponse::<f32>::new(0.2);
        let (nx, _) = f32box.advance(&w32, x.cast(), Vec3::from_array(v).cast(), 0.05);
        prop_assert!(f32box.sdf(nx) <= 0.0, "f32: left the container: sdf {}", f32box.sdf(nx));
    }

    /// The scene's lattice filter measures the box with its own f64 copy of the sdf; it
    /// must give the solver's bits, inside, outside and in the rounded corners.
    #[test]
    fn the_scenes_sdf_is_the_solvers(case in boxes(), u in prop::array::uniform3(0.0..1.0f64), spread in prop_oneof![Just(1.0), Just(1.5), Just(3.0)]) {
        let boxx = case.container();
        let scene_box = ContainerSdf::new(case.dim, case.min, case.max, boxx.radius);
        let p = case.at(u, spread);
        prop_assert_eq!(scene_box.sdf(p.to_array()).to_bits(), boxx.sdf(p).to_bits());
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(4000))]

    /// In f32 too, a step that hits the wall ends inside: the contact with a small corner
    /// from far away must not lose r² to rounding (it once landed 6.6e-5 outside).
    #[test]
    fn f32_contacts_stay_inside(case in boxes(), ua in prop::array::uniform3(0.0..1.0f64), ub in prop::array::uniform3(0.0..1.0f64), spread in prop_oneof![Just(1.5), Just(3.0), Just(2000.0)], signs in prop::array::uniform3(prop::bool::ANY), corner in prop::bool::ANY) {
        let boxx = case.container().cast::<f32>();
        let wall = WallResponse::<f32>::new(0.2);
        let a = case.inside(ua);
        let b = if corner {
            case.at([signs[0] as u8 as f64, signs[1] as u8 as f64, signs[2] as u8 as f64], spread)
        } else {
            case.at(ub, spread)
        };
        let (a, v) = (a.cast::<f32>(), (b - a).cast::<f32>());
        prop_assume!(boxx.sdf(a) <= 0.0);
        let (x, nv) = boxx.advance(&wall, a, v, 1.0);
        prop_assert!(x.is_finite() && nv.is_finite());
        prop_assert!(boxx.sdf(x) <= 0.0, "f32 step ended outside: sdf {}", boxx.sdf(x));
    }
}

#[test]
fn restitution_at_xi_0_2_is_0_527() {
    let e = restitution(0.2);
    assert!((e - (-std::f64::consts::PI * 0.2 / (1.0f64 - 0.04).sqrt()).exp()).abs() < 1e-15);
    assert!((e - 0.527).abs() < 5e-4, "{e}");
    assert_eq!(restitution(0.0), 1.0);
}

#[test]
fn corner_hit_lands_on_the_corner_sphere() {
    let b = RoundedBox::<f64>::new(3, [0.0; 3], [1.0; 3], 0.1);
    let c = b.intersect(Vec3::splat(0.5), Vec3::splat(2.0)).expect("a contact");
    let corner = Vec3::splat(0.9);
    assert!(((c.point - corner).norm() - 0.1).abs() < 1e-12);
    assert!((c.normal - Vec3::splat(1.0 / 3f64.sqrt())).norm() < 1e-12);
}
