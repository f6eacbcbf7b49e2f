//! The CPU surface: marching spheres on a ball and a layer at rest, refinement, the
//! level curve, the sensor, and the marching-cubes reference.

mod surface_support;

use sphview::surface::field::Cloud;
use sphview::surface::reference::{Quality, marching_cubes};
use sphview::surface::{FieldKind, Refine, SurfaceParams, spheres};
use surface_support::*;

#[test]
fn explore_ball() {
    let (p, pts) = shell_ball(0.3, 0.05);
    let cloud = Cloud::<f64>::new(&p, &SurfaceParams::default(), &pts);
    println!("n = {}", pts.len());
    for (steps, refine, iso, kind) in [
        (0, Refine::Descent, 0.001, FieldKind::Colour),
        (3, Refine::Descent, 0.001, FieldKind::Colour),
        (3, Refine::Newton, 0.01, FieldKind::Colour),
        (3, Refine::Newton, 0.05, FieldKind::Colour),
        (0, Refine::Newton, 0.05, FieldKind::ZhuBridson),
        (3, Refine::Newton, 0.05, FieldKind::ZhuBridson),
    ] {
        let sp = SurfaceParams { descent_steps: steps, refine, iso, field: kind, ..Default::default() };
        let surf = spheres::extract(&cloud, &sp).unwrap();
        let r: Vec<f64> = surf
            .iter()
            .map(|s| {
                let d = s.pos.map(|x| f64::from(x) - 0.5);
                (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt()
            })
            .collect();
        let good = surf
            .iter()
            .filter(|s| {
                let d = s.pos.map(|x| f64::from(x) - 0.5);
                let r = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
                (0..3).map(|a| d[a] / r * f64::from(s.normal[a])).sum::<f64>() > 0.95
            })
            .count() as f64
            / surf.len() as f64;
        let mean = r.iter().sum::<f64>() / r.len() as f64;
        let (lo, hi) = r.iter().fold((9.0f64, 0.0f64), |(a, b), &x| (a.min(x), b.max(x)));
        let cs: Vec<f32> = surf.iter().map(|s| s.value).collect();
        println!(
            "steps {steps} {refine:?} {iso} {kind:?}: {} surfels, r mean {mean:.4} [{lo:.4}, {hi:.4}] c mean {} normals {good:.4}",
            surf.len(),
            cs.iter().sum::<f32>() / cs.len() as f32
        );
        for cell in [0.0125] {
            let mesh = marching_cubes(&cloud, kind, if kind == FieldKind::Colour { iso } else { 0.0 }, cell);
            let q = Quality::measure(&mesh, &surf, p.h);
            println!("  cell {cell}: mean {:.3} max {:.3} cov {:.3}", q.mean_distance, q.max_distance, q.coverage);
        }
    }
}
