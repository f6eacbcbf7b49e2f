//! The error study in reduced form: a coarse 2D dam break, a short run, every knob.
//! Its outputs are checked for shape and sanity, not for figures.

use crate::support;
use sphview::scene::Scene;
use sphview::study::error::{self, ErrorStudy, Knob, Row, order};
use sphview::study::{plot, vary};
use std::ops::ControlFlow;

/// The shipped 2D dam break at twice its spacing and dt (its CFL bound there).
fn base() -> Scene {
    let coarse = vary::with_resolution(&support::scenes::shipped("dam-break-2d.toml"), 2.0).unwrap();
    vary::with_dt(&coarse, 2.0 * coarse.dt).unwrap()
}

fn series<'a>(rows: &'a [Row], knob: &str) -> Vec<&'a Row> {
    rows.iter().filter(|r| r.knob == knob).collect()
}

#[test]
fn error_study_reduced() {
    let ctx = support::gpu::context();
    let mut study = ErrorStudy::new(base(), 0.1);
    study.samples = 4;
    study.dt_factors = vec![1.0, 0.5];
    study.spacing_factors = vec![2.5, 1.25, 1.0];
    if ctx.is_none() {
        study.knobs.retain(|&k| k != Knob::Backend);
    }
    let mut seen = 0;
    let rows = error::run(&study, ctx.as_ref(), &mut |r| {
        seen += 1;
        eprintln!("{r:?}");
        ControlFlow::Continue(())
    })
    .unwrap();
    assert_eq!(seen, rows.len());
    let h = study.base.sph.h;
    // The reference: finer than every case in spacing and in dt.
    let reference = &rows[0];
    assert_eq!(reference.knob, "reference");
    assert_eq!((reference.com, reference.profile, reference.density), (0.0, 0.0, 0.0));
    assert!(rows[1..].iter().all(|r| r.spacing >= 2.0 * reference.spacing - 1e-12), "{rows:#?}");
    assert!(rows[1..].iter().filter(|r| r.knob != error::DFSPH).all(|r| r.dt >= 2.0 * reference.dt), "{rows:#?}");
    assert!(rows.iter().all(|r| r.unstable.is_none() && r.wall_s > 0.0), "every case is stable here");

    // Resolution: the centre of mass converges monotonically towards the reference, the
    // base (finest) no longer reads 0, at a positive order (measured 0.66 fitted).
    let res = series(&rows, "resolution");
    assert_eq!(res.len(), 3);
    assert!(res[0].particles < res[1].particles && res[1].particles < res[2].particles);
    assert!(res[0].com > res[1].com && res[1].com > res[2].com && res[2].com > 0.0, "{res:#?}");
    let orders = order::orders(&rows);
    let com = orders.iter().find(|o| o.knob == "resolution" && o.measure == "centre of mass").unwrap();
    assert!(com.fit > 0.3 && com.steps.iter().all(|&p| p > 0.0), "{com:?}");
    // Time step: at the CFL bound its error is far below the resolution's, so halving
    // dt leaves the error against the finer reference where the base's spacing puts it.
    let dt = series(&rows, "dt");
    assert_eq!(dt.len(), 2);
    assert_eq!(dt[0].com, res[2].com, "the base case twice");
    assert!((dt[1].com - dt[0].com).abs() < 0.05 * dt[0].com, "{dt:#?}");
    for r in dt.iter().chain(&res) {
        assert!(r.com < 0.5 * h, "{r:?}");
    }
    // Precision and backend: f32 on the GPU is as far from the reference as f32 on
    // the CPU (the same rounding, summed in another order), within a factor 3.
    // With the product's model (docs/model.md) f32 rounding is below what separates the
    // base case from the reference: f32 and f64 are equally far from it, within 2 ×.
    let prec = series(&rows, "precision");
    let f32_err = prec[0].com;
    assert!(f32_err < 2.0 * prec[1].com && prec[1].com < 2.0 * f32_err, "f32 against f64: {prec:#?}");
    if let [cpu, gpu] = series(&rows, "backend")[..] {
        assert_eq!(cpu.com, f32_err);
        assert!(gpu.com < 3.0 * f32_err + 1e-6, "gpu {gpu:?} vs cpu f32 {cpu:?}");
    }
    // Solver: each WCSPH stiffness is followed by DFSPH at (at most) its density error,
    // in a quarter of the steps or fewer, as close to the reference as the coarse lattice allows.
    let (wcsph, dfsph) = (series(&rows, error::WCSPH), series(&rows, error::DFSPH));
    assert_eq!((wcsph.len(), dfsph.len()), (2, 2));
    for (w, d) in wcsph.iter().zip(&dfsph) {
        assert!(d.compression <= 1.2 * w.compression && 4 * d.steps < w.steps, "{w:?} {d:?}");
        assert!(d.com < 0.5 * h && d.particles == w.particles, "{d:?}");
    }
    assert!(wcsph[1].compression < 0.5 * wcsph[0].compression, "a stiffer EOS compresses less: {wcsph:#?}");
    assert_eq!(error::report::solver_lines(&rows).len(), 2);

    let dir = tempfile::tempdir().unwrap();
    let csv = error::csv(&rows);
    assert_eq!(csv.lines().count(), rows.len() + 1);
    assert!(csv.lines().all(|l| l.split(',').count() >= 13));
    let md = error::markdown(&rows);
    assert_eq!(md.lines().filter(|l| l.starts_with('|')).count(), rows.len() + 2);
    assert!(md.contains("centre of mass error ∝ spacing^p"), "{md}");
    let png = dir.path().join("error.png");
    plot::work_precision(&rows, &study.base.title).unwrap().save(&png).unwrap();
    let img = png::Decoder::new(std::io::BufReader::new(std::fs::File::open(&png).unwrap())).read_info().unwrap();
    assert_eq!((img.info().width, img.info().height), (1400, 600));
}

#[test]
fn variations_are_validated() {
    let b = base();
    assert!(vary::with_dt(&b, -1.0).is_err());
    assert!(vary::with_resolution(&b, 1e3).unwrap_err().to_string().contains("spacing"));
    // 0.015 m fills 0.495 m of the 0.5 m column: another volume, another centre of mass.
    let e = vary::with_resolution(&b, 0.75).unwrap_err().to_string();
    assert!(e.contains("does not divide"), "{e}");
    let k = vary::with_kernel(&b, sphview::scene::KernelSet::Muller).unwrap();
    assert_eq!(k.sph.h, 2.0 * b.sph.h);
    let stiff = vary::with_stiffness(&b, 4.0).unwrap();
    assert!((stiff.dt - b.dt / 2.0).abs() < 1e-15);
    let d = vary::with_dfsph(&b, 1e-3).unwrap();
    assert!(d.sph.eos.is_none() && matches!(d.sph.viscosity, sphview::scene::Viscosity::Laplacian { mu } if mu > 1.0));
    let mut study = ErrorStudy::new(b, 0.1);
    study.spacing_factors = vec![0.5];
    assert!(error::cases(&study).is_err(), "a spacing factor below 1 would be finer than the base");
}

#[test]
fn stability_reduced() {
    use sphview::study::stability;
    let cases = stability::matrix(false, false).unwrap();
    assert!(cases.len() >= 20, "the whole matrix is built");
    let pick = |group: &str, label: &str| {
        cases.iter().find(|c| c.group == group && c.label == label).unwrap_or_else(|| panic!("{group}/{label}")).clone()
    };
    // DFSPH holds at every case of the matrix (measured): its CFL rule shortens the step
    // as the fluid speeds up, and the least two iterations keep the density near ρ0.
    let known_stable = [
        pick("EOS stiffness", "× 1"),
        pick("count", "one particle"),
        pick("container", "corner radius 0"),
        pick("DFSPH λ", "λ = 0.4, dt ≤ 20 ms"),
        pick("DFSPH λ", "λ = 0.95, dt ≤ 20 ms"),
        pick("DFSPH inviscid", "λ = 0.95, ω = 1"),
        pick("DFSPH extreme", "64 in one cell"),
    ];
    // Deterministic CPU f32 runs (bit-identical for any thread count), so cases near a
    // bound keep their verdict.
    let known_nonphysical = [pick("inviscid, no v_max", "dt × 16 limit"), pick("jet 50 m/s", "into a corner")];
    let known_unstable = [pick("inviscid, no v_max", "dt × 64 limit"), pick("inviscid, no v_max", "dt × 256 limit")];
    let rows = stability::run(&known_stable, None, &mut |_| ControlFlow::Continue(())).unwrap();
    for (o, c) in rows.iter().zip(&known_stable) {
        assert!(o.stable() && o.nonphysical.is_none(), "{o:?}");
        // DFSPH picks its own steps: its last one may pass the end.
        assert!(o.steps > 0 && o.time > c.until - 1e-9 && o.time < c.until + c.scene.dt, "ran to its end: {o:?}");
        assert!(o.energy_drift <= stability::ENERGY_GROWTH, "{o:?}");
    }
    // λ sets DFSPH's step: 0.95 takes fewer than 0.4 (measured 22 and 49 over 0.4 s).
    assert!(2 * rows[4].steps < rows[3].steps, "{:?} {:?}", rows[3], rows[4]);
    let odd = stability::run(&known_nonphysical, None, &mut |_| ControlFlow::Continue(())).unwrap();
    for (o, c) in odd.iter().zip(&known_nonphysical) {
        let (step, t, why) = o.nonphysical.clone().unwrap_or_else(|| panic!("{o:?} should be flagged"));
        let to_end = (o.time - c.until).abs() < 1e-9;
        assert!(o.stable() && to_end && step < o.steps && t < c.until && why.contains("energy"), "{o:?}");
    }
    let bad = stability::run(&known_unstable, None, &mut |_| ControlFlow::Continue(())).unwrap();
    for (o, c) in bad.iter().zip(&known_unstable) {
        // Stopped by the run's own health check, at the step it names.
        let (step, t, why) = o.failure.clone().unwrap_or_else(|| panic!("{o:?} should fail"));
        assert!(step == o.steps && t == o.time && t < c.until - 1e-9 && t > 0.0, "{o:?}");
        assert!(why.contains(&format!("step {step},")), "{why}");
    }
    let all: Vec<_> = rows.into_iter().chain(odd).chain(bad).collect();
    assert_eq!(stability::markdown(&all).matches("**unstable**").count(), 2);
    assert_eq!(stability::markdown(&all).matches("nonphysical from step").count(), 2);
    assert_eq!(stability::csv(&all).lines().count(), all.len() + 1);
    let dir = tempfile::tempdir().unwrap();
    let png = dir.path().join("stability.png");
    sphview::study::plot::stability_matrix(&all, "stability base").unwrap().save(&png).unwrap();
    assert!(std::fs::metadata(&png).unwrap().len() > 1000);
}

#[test]
fn internal_energy_is_the_integral_of_p_over_rho_squared() {
    use sphview::sim::health::energy::internal_energy;
    use sphview::sim::params::Params;
    use sphview::study::stability;
    let p = Params::new(&stability::base());
    let rho = 1.05 * p.rest_density;
    // Trapezoid rule over [ρ0, ρ] of p(ρ')/ρ'² with the scene's Tait law.
    let (b, gamma) = match p.eos {
        Some(sphview::scene::Eos::Tait { b, gamma }) => (b, gamma),
        _ => unreachable!("the base scene is Tait"),
    };
    let f = |r: f64| b * ((r / p.rest_density).powf(gamma) - 1.0) / (r * r);
    let n = 10_000;
    let dr = (rho - p.rest_density) / n as f64;
    let integral: f64 =
        (0..n).map(|i| 0.5 * dr * (f(p.rest_density + i as f64 * dr) + f(p.rest_density + (i + 1) as f64 * dr))).sum();
    let u = internal_energy(&p, &[rho as f32]);
    assert!((u - p.mass * integral).abs() <= 1e-4 * u.abs(), "{u} vs {}", p.mass * integral);
    assert_eq!(internal_energy(&p, &[(0.9 * p.rest_density) as f32]), 0.0, "clamped below ρ0");
}
