//! The CPU surface (src/surface/): marching spheres on a ball and a layer at rest, the
//! refinement measured against the marching-cubes reference, the Zhu–Bridson field,
//! the 2D level curve, the sensor in a settled column, and bad parameters.

use crate::support::surface::*;
use sphview::sim::cpu::CpuSolver;
use sphview::sim::real::Vec3;
use sphview::sim::solver::Solver;
use sphview::surface::field::Cloud;
use sphview::surface::reference::{Quality, marching_cubes};
use sphview::surface::sensor::{self, Motion, Quantity, SensorParams, SliceFrame};
use sphview::surface::{
    FieldKind, Preset, Refine, SurfaceError, SurfaceParams, Surfel, carriers, curve, spheres, spray,
};

const CENTRE: [f64; 3] = [0.5; 3];

fn radial(s: &Surfel) -> (f64, [f64; 3]) {
    let d = [0, 1, 2].map(|a| f64::from(s.pos[a]) - CENTRE[a]);
    let r = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
    (r, d.map(|x| x / r))
}

/// The radius along `u` from the centre where the colour field crosses `iso`.
fn iso_radius(cloud: &Cloud<f64>, u: [f64; 3], iso: f64) -> f64 {
    let (mut lo, mut hi) = (0.2, 0.5);
    for _ in 0..50 {
        let m = 0.5 * (lo + hi);
        let q = Vec3::from_f64([0, 1, 2].map(|a| CENTRE[a] + m * u[a]));
        if cloud.colour(q).value > iso { lo = m } else { hi = m }
    }
    0.5 * (lo + hi)
}

fn outward_share(surf: &[Surfel]) -> f64 {
    let good = surf
        .iter()
        .filter(|s| {
            let (_, u) = radial(s);
            (0..3).map(|a| u[a] * f64::from(s.normal[a])).sum::<f64>() > 0.95
        })
        .count();
    good as f64 / surf.len() as f64
}

#[test]
fn thesis_ball_surfels_sit_on_the_level_set_face_out_and_cover_the_reference() {
    let (p, pts) = shell_ball(0.3, 0.05);
    let sp = SurfaceParams::thesis();
    let cloud = Cloud::<f64>::new(&p, &sp, &pts);
    let surf = spheres::extract(&cloud, &sp).unwrap();
    assert!(surf.len() > 1000, "{} surfels", surf.len());
    let worst = surf
        .iter()
        .map(|s| {
            let (r, u) = radial(s);
            (r - iso_radius(&cloud, u, sp.iso)).abs() / p.h
        })
        .fold(0.0, f64::max);
    let outward = outward_share(&surf);
    let mesh = marching_cubes(&cloud, FieldKind::Colour, sp.iso, p.support / 8.0).unwrap();
    let q = Quality::measure(&mesh, &surf, p.h);
    println!("{} surfels; worst |r − r_iso| = {worst:.3} h; outward {outward:.4}; {q:?}", surf.len());
    assert!(worst <= 0.1, "a surfel is {worst} h from the level set");
    assert!(outward >= 0.99, "only {outward} of the normals face outward");
    assert!(q.coverage >= 0.95, "coverage {}", q.coverage);
    assert!(q.max_distance <= 0.1, "max distance to the reference {} h", q.max_distance);
}

#[test]
fn refinement_brings_surfels_closer_to_the_reference_surface() {
    let (p, pts) = points(&ball(0.2));
    let cloud = Cloud::<f64>::new(&p, &SurfaceParams::thesis(), &pts);
    for (refine, iso) in [(Refine::Descent, 0.001), (Refine::Newton, 0.05)] {
        let mesh = marching_cubes(&cloud, FieldKind::Colour, iso, p.support / 8.0).unwrap();
        let distance = |steps| {
            let sp = SurfaceParams { refine, iso, descent_steps: steps, ..SurfaceParams::thesis() };
            Quality::measure(&mesh, &spheres::extract(&cloud, &sp).unwrap(), p.h).mean_distance
        };
        let (before, after) = (distance(0), distance(3));
        println!("{refine:?} to c = {iso}: mean distance {before:.3} h unrefined, {after:.3} h after 3 steps");
        assert!(after < 0.5 * before, "{refine:?}: {before} h → {after} h");
    }
}

#[test]
fn zhu_bridson_surfels_sit_on_its_zero_level_and_face_out() {
    let (p, pts) = shell_ball(0.2, 0.05);
    let sp = SurfaceParams::default();
    assert_eq!(sp.field, FieldKind::ZhuBridson, "the default surface is where the fluid ends");
    let cloud = Cloud::<f64>::new(&p, &sp, &pts);
    let surf = spheres::extract(&cloud, &sp).unwrap();
    let mesh = marching_cubes(&cloud, FieldKind::ZhuBridson, 0.0, p.support / 8.0).unwrap();
    let q = Quality::measure(&mesh, &surf, p.h);
    let outward = outward_share(&surf);
    println!("Zhu–Bridson: outward {outward:.4}; {q:?}");
    assert!(outward >= 0.99 && q.coverage >= 0.95 && q.max_distance <= 0.1, "{outward} {q:?}");
}

#[test]
fn a_flat_layer_has_upward_normals_just_above_its_top() {
    let (p, pts) = points(&layer(3, 0.2));
    let top = pts.iter().map(|q| f64::from(q[1])).fold(0.0, f64::max);
    let sp = SurfaceParams::default();
    let surf = spheres::extract(&Cloud::<f64>::new(&p, &sp, &pts), &sp).unwrap();
    let inner: Vec<&Surfel> =
        surf.iter().filter(|s| (0.3..0.7).contains(&s.pos[0]) && (0.3..0.7).contains(&s.pos[2])).collect();
    assert!(inner.len() > 100, "{} surfels over the middle", inner.len());
    let up = inner.iter().filter(|s| s.normal[1] > 0.95).count() as f64 / inner.len() as f64;
    let (lo, hi) =
        inner.iter().fold((9.0f64, 0.0f64), |(a, b), s| (a.min(f64::from(s.pos[1])), b.max(f64::from(s.pos[1]))));
    println!("top particle {top}; middle surfels at y ∈ [{lo:.4}, {hi:.4}], {up:.4} facing up");
    assert!(up >= 0.99, "{up}");
    assert!(lo > top && hi < top + p.h, "surfels at y ∈ [{lo}, {hi}], top particle {top}");
}

#[test]
fn the_level_curve_of_a_layer_lies_flat_above_it() {
    let (p, pts) = points(&layer(2, 0.3));
    let top = pts.iter().map(|q| f64::from(q[1])).fold(0.0, f64::max);
    let sp = SurfaceParams { resolution: 100, ..Default::default() };
    let segs = curve::extract(&Cloud::<f64>::new(&p, &sp, &pts), &sp).unwrap();
    let inner: Vec<&Surfel> = segs.iter().filter(|s| (0.3..0.7).contains(&s.pos[0])).collect();
    assert!(inner.len() >= 20, "{} segments over the middle", inner.len());
    for s in &inner {
        assert!(s.normal[1] > 0.95 && s.pos[2] == 0.0 && s.normal[2] == 0.0, "{s:?}");
        assert!(f64::from(s.pos[1]) > top && f64::from(s.pos[1]) < top + p.h, "{s:?}, top {top}");
        assert!((f64::from(s.radius) - 0.01).abs() < 1e-6, "half length {} ≠ one cell", s.radius);
    }
}

#[test]
fn sensor_reads_zero_speed_at_rest_zero_outside_and_pressure_growing_with_depth() {
    let scene = column();
    let mut sv =
        CpuSolver::<f32>::new(sphview::sim::params::Params::new(&scene), &sphview::scene::init::lattice_points(&scene));
    let p = sv.params.clone();
    let (lo, hi) = ((p.container.centre - p.container.half).to_f64(), (p.container.centre + p.container.half).to_f64());
    let k = 40;
    let side = (k + 1) as usize;
    let sample = |sv: &CpuSolver<f32>, quantity| {
        let part = &sv.particles;
        let f = |v: &[Vec3<f32>]| v.iter().map(|x| x.to_array()).collect::<Vec<_>>();
        let cloud = Cloud::<f32>::new(&p, &SurfaceParams::default(), &f(&part.pos));
        let frame = SliceFrame::new(&SensorParams { k, quantity, ..Default::default() }, 2, lo, hi).unwrap();
        sensor::sample(&cloud, &frame, quantity, &Motion { vel: &f(&part.vel), accel: &f(&part.accel) })
    };
    assert!(sample(&sv, Quantity::Speed).iter().all(|s| s[0] == 0.0 && s[1] == 0.0 && s[2] == 0.0));
    sv.advance(3000).unwrap();
    let pressure = sample(&sv, Quantity::Pressure);
    // A corner farther than the support from every particle reads exactly 0.
    let frame = SliceFrame::new(&SensorParams { k, ..Default::default() }, 2, lo, hi).unwrap();
    let corners: Vec<[f32; 3]> = (0..side * side).map(|t| frame.corner((t % side) as u32, (t / side) as u32)).collect();
    let particles: Vec<[f32; 3]> = sv.particles.pos.iter().map(|x| x.to_array()).collect();
    let gaps = nearest_distances(&corners, &particles, p.support);
    let outside = gaps.iter().filter(|&&g| g >= p.support).count();
    assert!(outside > side, "only {outside} corners outside the fluid");
    for (t, s) in pressure.iter().enumerate() {
        if gaps[t] >= p.support {
            assert_eq!(*s, [0.0; 4], "corner {t} is outside the fluid");
        }
    }
    // Mean pressure per row inside the fluid, away from the floor and the surface: it
    // falls with height, with the noise of SPH pressures in a fluid still settling
    // (R² ≥ 0.6 for the straight line).
    let y = |j: usize| 0.6 * j as f64 / k as f64;
    let (ys, rows): (Vec<f64>, Vec<f64>) = (0..side)
        .filter(|&j| y(j) > 2.0 * p.support && y(j) < 0.4 - 2.0 * p.support)
        .map(|j| (y(j), (0..side).map(|i| f64::from(pressure[j * side + i][0])).sum::<f64>() / side as f64))
        .unzip();
    let (slope, r2) = fit(&ys, &rows);
    println!(
        "row-mean pressure, bottom to top: {rows:.0?}; dp/dy = {slope:.0} (−ρ0 g = {:.0}), R² = {r2:.2}",
        -p.rest_density * 9.81
    );
    assert!(slope < 0.0 && r2 >= 0.6, "dp/dy = {slope}, R² = {r2}");
}

#[test]
fn bad_parameters_are_errors() {
    let (p, pts) = points(&layer(2, 0.3));
    let cloud = Cloud::<f32>::new(&p, &SurfaceParams::default(), &pts);
    assert!(matches!(spheres::extract(&cloud, &SurfaceParams::default()), Err(SurfaceError::Dimension(2))));
    for bad in [
        SurfaceParams { resolution: 20, ..Default::default() },
        SurfaceParams { max_colour: 0.0, ..Default::default() },
        SurfaceParams { template_points: 0, ..Default::default() },
        SurfaceParams { descent_alpha: f64::NAN, ..Default::default() },
        SurfaceParams { rim: -1.0, ..Default::default() },
        SurfaceParams { cap: 1.5, ..Default::default() },
        SurfaceParams { lean: f64::INFINITY, ..Default::default() },
    ] {
        assert!(matches!(curve::extract(&cloud, &bad), Err(SurfaceError::Param { .. })), "{bad:?}");
    }
    let frame = SliceFrame::new(&SensorParams { k: 0, ..Default::default() }, 3, [0.0; 3], [1.0; 3]);
    assert!(frame.is_err());
}

#[test]
fn the_sensor_range_fits_the_middle_of_the_non_zero_samples() {
    use sphview::surface::sensor::fit_range;
    // Zeros (outside the fluid) are left out; 2 % at each end is cut.
    let mut samples: Vec<[f32; 4]> = (1..=100).map(|i| [i as f32, 0.0, 0.0, 0.0]).collect();
    samples.extend([[0.0; 4]; 50]);
    samples.push([f32::NAN, 0.0, 0.0, 0.0]);
    let [lo, hi] = fit_range(&samples).expect("non-zero samples");
    assert!((2.0..=4.0).contains(&lo) && (97.0..=99.0).contains(&hi), "{lo} … {hi}");
    // All equal: a range around the value, not an empty one.
    let [lo, hi] = fit_range(&[[5.0, 0.0, 0.0, 0.0]; 10]).expect("one value");
    assert!(lo < 5.0 && hi > 5.0);
    assert_eq!(fit_range(&[[0.0; 4]; 10]), None);
}

#[test]
fn each_sensor_quantity_has_its_own_default_range() {
    use sphview::surface::sensor::Quantity;
    let p = sphview::sim::params::Params::new(&sphview::scene::Scene::builtin_default());
    let rho = p.rest_density as f32;
    let density = Quantity::Density.default_range(&p);
    assert!(density[0] < rho && rho < density[1], "{density:?}");
    for q in Quantity::ALL {
        let r = q.default_range(&p);
        assert!(r[0] < r[1] && r.iter().all(|x| x.is_finite()), "{q:?}: {r:?}");
    }
}

#[test]
fn the_reference_mesh_of_a_ball_is_closed_and_faces_out() {
    let (p, pts) = shell_ball(0.2, 0.05);
    let cloud = Cloud::<f64>::new(&p, &SurfaceParams::default(), &pts);
    let mesh = marching_cubes(&cloud, FieldKind::Colour, 0.05, p.support / 4.0).unwrap();
    assert!(mesh.triangles.len() > 500, "{} triangles", mesh.triangles.len());
    // Closed: every edge is shared by exactly two triangles, once in each direction.
    let mut edges = std::collections::HashMap::new();
    for t in &mesh.triangles {
        for k in 0..3 {
            *edges.entry((t[k], t[(k + 1) % 3])).or_insert(0) += 1;
        }
    }
    let open = edges.iter().filter(|&(&(a, b), &n)| n != 1 || edges.get(&(b, a)) != Some(&1)).count();
    assert_eq!(open, 0, "{open} of {} directed edges have no single opposite", edges.len());
    // Out: each triangle's normal points away from the ball's centre.
    let centre = [0.5, 0.5, 0.5];
    let out = mesh
        .triangles
        .iter()
        .filter(|t| {
            let [a, b, c] = t.map(|i| mesh.vertices[i as usize]);
            let (u, v) = ([0, 1, 2].map(|x| b[x] - a[x]), [0, 1, 2].map(|x| c[x] - a[x]));
            let n = [u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]];
            (0..3).map(|x| n[x] * (a[x] - centre[x])).sum::<f64>() > 0.0
        })
        .count();
    assert_eq!(out, mesh.triangles.len(), "triangles facing in");
}

#[test]
fn zhu_bridson_surfels_agree_with_splashsurf_on_a_ball() {
    // An independent implementation (splashsurf_lib: its own SPH density, level 0.6 ρ0)
    // must find the same ball where the Zhu–Bridson zero level is.
    let (p, pts) = points(&ball(0.2));
    let sp = SurfaceParams::default();
    let surf = spheres::extract(&Cloud::<f32>::new(&p, &sp, &pts), &sp).unwrap();
    let s = sphview::study::surface::splashsurf(&p, &pts, p.support / 4.0, &surf).unwrap();
    let q = s.agreement;
    println!("splashsurf: {} triangles in {:.3} s; {q:?}", s.mesh.triangles.len(), s.seconds);
    assert!(q.mean_distance < 0.1 && q.coverage > 0.95, "{q:?}");
}

#[test]
fn the_default_surface_is_where_the_water_ball_ends() {
    // Issue 19's acceptance figures on its ball (33 552 particles, support 2.6 spacings):
    // the default surfels agree with splashsurf_lib's mesh to a mean ≤ 0.1 h and a max
    // ≤ 0.3 h with ≥ 95 % coverage, and the level they follow (its marching-cubes
    // reference) has the area of the particles' ball (radius 0.5 + half a spacing) within 3 %.
    let (p, pts) = points(&water_ball());
    assert_eq!(pts.len(), 33_552);
    let sp = SurfaceParams::default();
    let cloud = Cloud::<f32>::new(&p, &sp, &pts);
    let surf = spheres::extract(&cloud, &sp).unwrap();
    let cell = p.support / 8.0;
    let s = sphview::study::surface::splashsurf(&p, &pts, cell, &surf).unwrap();
    let q = s.agreement;
    let mesh = marching_cubes(&Cloud::<f64>::new(&p, &sp, &pts), sp.field, 0.0, cell).unwrap();
    let area = Quality::measure(&mesh, &surf, p.h).mesh_area;
    let ball = 4.0 * std::f64::consts::PI * (0.5 + 0.5 * p.spacing).powi(2);
    println!("{} surfels; against splashsurf_lib {q:?}; area {area:.4} m² (particles' ball {ball:.4} m²)", surf.len());
    assert!(q.mean_distance <= 0.1 && q.max_distance <= 0.3 && q.coverage >= 0.95, "{q:?}");
    assert!((area / ball - 1.0).abs() <= 0.03, "area {area} m², the particles' ball {ball} m²");
    // The thesis's surface is the inflated one, 1.6 h out: it fails the same figures.
    let thesis = SurfaceParams::thesis();
    let far = spheres::extract(&Cloud::<f32>::new(&p, &thesis, &pts), &thesis).unwrap();
    let t = Quality::measure(&s.mesh, &far, p.h);
    println!("thesis surface against splashsurf_lib: {t:?}");
    assert!(t.mean_distance > 1.0, "{t:?}");
}

/// The share of `all`'s surfels within a splat radius of one of `some`'s.
fn covered(all: &[Surfel], some: &[Surfel]) -> f64 {
    use sphview::surface::reference::Buckets;
    let r = all.iter().chain(some).map(|s| f64::from(s.radius)).fold(0.0, f64::max);
    let at = |s: &Surfel| s.pos.map(f64::from);
    let buckets = Buckets::of_points(r, &some.iter().map(at).collect::<Vec<_>>());
    let hit = |s: &Surfel| {
        let mut hit = false;
        buckets.near(at(s), 1, |j| {
            let d2: f64 = (0..3).map(|a| f64::from(s.pos[a] - some[j as usize].pos[a]).powi(2)).sum();
            hit |= d2 <= r * r;
        });
        hit
    };
    all.iter().filter(|s| hit(s)).count() as f64 / all.len() as f64
}

#[test]
fn only_the_rim_tests_its_template_within_its_cap_and_covers_the_full_test() {
    // docs/surface.md, "Which particles": the interior carries no template and a
    // leaning rim particle tests only its cap. The thesis's full test (rim 4, cap −1:
    // every particle, every point) gives these surfels among its own, bit for bit and
    // in the same order, and each of its own lies within a splat of one of these; a sheet
    // one particle thick is all rim.
    for (what, (p, pts)) in [("water ball", points(&water_ball())), ("sheet", points(&layer(3, 0.03)))] {
        let sp = SurfaceParams::default();
        let every = SurfaceParams { rim: 4.0, cap: -1.0, ..sp };
        let (cloud, all) = (Cloud::<f32>::new(&p, &sp, &pts), Cloud::<f32>::new(&p, &every, &pts));
        let carriers = carriers::extract(&cloud.carries).len();
        // Spray particles are droplets: they never carry one.
        let fluid = cloud.spray.iter().filter(|&&s| !s).count();
        assert_eq!(carriers::extract(&all.carries).len(), fluid, "{what}");
        assert!(all.lean.iter().zip(&all.carries).all(|(l, &c)| c || l.norm2() == 0.0), "{what}");
        let (some, full) = (spheres::extract(&cloud, &sp).unwrap(), spheres::extract(&all, &every).unwrap());
        let share = covered(&full, &some);
        println!(
            "{what}: {carriers} of {} particles carry a template, {} surfels of the full test's {}; {:.4} of those covered",
            pts.len(),
            some.len(),
            full.len(),
            share
        );
        assert!(some.len() > 1000, "{what}: {} surfels", some.len());
        let mut rest = full.iter();
        assert!(some.iter().all(|s| rest.any(|f| f == s)), "{what}: a surfel the full test does not make");
        assert!(share >= 0.999, "{what}: {share:.4} of the full test's surfels covered");
        if what == "sheet" {
            assert_eq!(carriers, fluid, "every particle of the sheet is on the rim");
        } else {
            assert!(carriers * 10 < pts.len(), "{carriers} of {} carry a template", pts.len());
            assert!(some.len() * 3 < full.len(), "{} of the full test's {} surfels", some.len(), full.len());
        }
    }
}

#[test]
fn a_wall_is_not_where_the_fluid_leans_out() {
    // docs/surface.md, "Which particles": a lean counts the container's mirror images,
    // so a particle on the floor under the fluid does not lean into the floor (without
    // the images it would, by half a spacing) and one in the top row leans up.
    let (p, pts) = points(&layer(3, 0.3));
    let sp = SurfaceParams { rim: 4.0, ..Default::default() };
    let cloud = Cloud::<f32>::new(&p, &sp, &pts);
    let top = cloud.pos.iter().map(|x| x.y).fold(f32::MIN, f32::max);
    let inner =
        cloud.pos.iter().zip(&cloud.lean).filter(|(x, _)| (0.3..0.7).contains(&x.x) && (0.3..0.7).contains(&x.z));
    let (mut floor, mut upper) = (0, 0);
    for (x, l) in inner {
        if f64::from(x.y) < p.spacing {
            floor += 1;
            assert_eq!(l.norm2(), 0.0, "a floor particle at {x:?} leans {l:?}");
        } else if x.y > top - 0.01 {
            upper += 1;
            assert!(l.y > 0.0 && l.x.abs() < 0.1 * l.y && l.z.abs() < 0.1 * l.y, "a top particle at {x:?} leans {l:?}");
        }
    }
    assert!(floor >= 16 && upper >= 16, "{floor} floor and {upper} top particles");
}

#[test]
fn an_isolated_particle_is_one_droplet_with_no_surfels_around_it() {
    // docs/surface.md, "Spray": below the threshold a particle is a droplet of its own
    // radius; the fields leave it out, so neither its template nor its neighbours'
    // wrap it in a sphere of surfels (one support and more across without the rule).
    for (dim, (p, pts, lone)) in [(3, ball_and_drop()), (2, layer_and_drop())] {
        for preset in [Preset::Fluid, Preset::Thesis] {
            let sp = SurfaceParams { resolution: 100, ..preset.params() };
            let extract = |sp: &SurfaceParams| {
                let cloud = Cloud::<f32>::new(&p, sp, &pts);
                let surf = if dim == 3 { spheres::extract(&cloud, sp) } else { curve::extract(&cloud, sp) };
                (surf.unwrap(), spray::extract(&cloud))
            };
            let (surf, drops) = extract(&sp);
            assert_eq!(drops.len(), 1, "{dim}D {preset:?}: {drops:?}");
            let d = drops[0];
            assert_eq!((d.pos, d.value), (pts[lone], 0.0), "{dim}D {preset:?}");
            assert!((f64::from(d.radius) - 0.5 * p.spacing).abs() < 1e-7, "{d:?}");
            assert!(surf.len() > 20, "{dim}D {preset:?}: the fluid keeps its surface ({})", surf.len());
            assert_eq!(within(&surf, pts[lone], 1.5 * p.support), 0, "{dim}D {preset:?}: surfels around the drop");
            // Without the rule the drop is wrapped in surfels.
            let (bare, none) = extract(&SurfaceParams { spray: 0.0, ..sp });
            assert!(none.is_empty() && within(&bare, pts[lone], 1.5 * p.support) > 0, "{dim}D {preset:?}");
        }
    }
}

#[test]
fn the_spray_threshold_is_a_tenth_of_a_resting_neighbourhood() {
    let sp = SurfaceParams::default();
    // Cubic B-spline at h = 1.3 spacings (support 2.6): 72.6 neighbours at rest → 8.
    assert_eq!(sp.spray_neighbours(3, 2.6, 1.0), 8);
    // Müller at h = 2 spacings (support 2): 32.5 → 4; in 2D 11.6 → 2.
    assert_eq!(sp.spray_neighbours(3, 2.0, 1.0), 4);
    assert_eq!(sp.spray_neighbours(2, 2.0, 1.0), 2);
    assert_eq!(SurfaceParams { spray: 0.0, ..sp }.spray_neighbours(3, 2.6, 1.0), 0);
    assert!(SurfaceParams { spray: 1.5, ..sp }.validate().is_err());
}
