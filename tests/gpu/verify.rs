//! `sphview verify` passes on every shipped scene, the experimental ones included (a
//! few steps each): the GPU within the bounds f32 arithmetic on the CPU sets, pass by
//! pass (docs/model.md).

use crate::support;
#[test]
fn verify_passes_on_every_shipped_scene() {
    if support::gpu::context().is_none() {
        return;
    }
    let dir = support::scenes::shipped_dir();
    let mut scenes: Vec<_> = [dir.clone(), dir.join("experimental")]
        .iter()
        .flat_map(|d| std::fs::read_dir(d).expect("scenes/"))
        .map(|e| e.expect("a directory entry").path())
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .collect();
    scenes.sort();
    assert!(scenes.len() >= 7, "{scenes:?}");
    for scene in scenes {
        let out = support::cli::command().args(["verify", "--steps", "3"]).arg(&scene).output().expect("sphview runs");
        let text = String::from_utf8_lossy(&out.stdout);
        println!("{}\n{text}", scene.display());
        assert!(out.status.success(), "{}: {}\n{text}", scene.display(), String::from_utf8_lossy(&out.stderr));
    }
}

#[test]
fn a_field_or_integral_beyond_its_bound_fails_verification() {
    use sphview::study::verify::{DriftRow, FieldRow, Verification};
    let field =
        |abs| FieldRow { pass: "density", field: "density / ρ0", abs, cpu32: 1e-3, scale: 1000.0, floor: 1e-5 };
    // The floor (1e-5 × 1000) is above 8 × the CPU f32's error (8e-3): it is the bound.
    assert_eq!(field(0.0).bound(), 1e-2);
    assert_eq!(FieldRow { cpu32: 1e-2, ..field(0.0) }.bound(), 8e-2);
    let v = |abs, gpu| Verification {
        particles: 1,
        fields: vec![field(abs)],
        steps: 2,
        drift: vec![DriftRow { name: "kinetic energy", gpu, cpu: 1.0, bound: 0.02 }],
        outside: (0, 0),
        gpu_non_finite: 0,
    };
    assert!(v(5e-3, 1.01).failures().is_empty());
    assert_eq!(v(0.5, 1.01).failures(), ["density density / ρ0"]);
    assert_eq!(v(f64::NAN, 1.01).failures(), ["density density / ρ0"]);
    assert_eq!(v(5e-3, 1.5).failures(), ["kinetic energy"]);
    let mut outside = v(5e-3, 1.0);
    outside.outside = (3, 0);
    assert_eq!(outside.failures(), ["particles outside or non-finite"]);
}
