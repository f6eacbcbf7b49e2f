//! The health check's physics rules through the program (docs/health.md, "Physics
//! rules"): a run that v_max keeps below the speed and energy bounds but that has
//! stopped being physics stops, naming the rule and where it began; the flag lets it go
//! on; a sane run is not stopped.

use crate::support::cli::*;
use crate::support::gpu;
use crate::support::scenes::{SceneToml, laplacian};
use sphview::drive::{Choice, DriveError, Engine, Quiet, advance_to, start};
use sphview::scene::Scene;
use sphview::sim::health::HealthError;
use sphview::sim::health::rules::{CAPPED_STEPS, Rule};
use sphview::sim::limits::dt_limit;
use sphview::sim::params::Params;
use std::path::{Path, PathBuf};
use std::process::Command;

/// The tiny scene at 20 × the largest dt its limits allow, v_max at its default 10 m/s.
fn fast_scene(dir: &Path) -> PathBuf {
    let p = Params::new(&Scene::parse(TINY_SCENE, "tiny").unwrap());
    let dt = 20.0 * dt_limit(&p);
    write_scene(dir, "fast.toml", &TINY_SCENE.replace("dt = 0.001", &format!("dt = {dt}")))
}

const CFL_BROKEN: &str =
    "step 0, t = 0.000000 s: rule `cfl` broken (dt (c₀ + |v|max) / (0.25 h) over 2 × the CFL bound";

#[test]
fn a_run_at_twenty_times_its_time_step_bound_stops_naming_the_cfl_rule() {
    let tmp = tempfile::tempdir().unwrap();
    let scene = fast_scene(tmp.path());
    let o = sphview(&["run", path(&scene), "--backend", "cpu", "--quiet"]);
    assert_clean_failure(&o, CFL_BROKEN);
    assert!(stderr(&o).contains("--allow-unphysical goes on"), "{}", stderr(&o));
    assert_eq!(stderr(&o).lines().filter(|l| l.starts_with("error")).count(), 1, "{}", stderr(&o));
    // The flag lets it go on, with the rule as a warning.
    let o = sphview(&["run", path(&scene), "--backend", "cpu", "--quiet", "--allow-unphysical"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stderr(&o).contains(&format!("warning: going on as the scene allows: {CFL_BROKEN}")), "{}", stderr(&o));
    // `surface` drives its run through the same loop.
    let o = sphview(&["surface", path(&scene), "--at", "0.1", "--devices", "cpu", "--cell", "0"]);
    assert_clean_failure(&o, CFL_BROKEN);
    if gpu::context().is_none() {
        return;
    }
    let o = sphview(&["run", path(&scene), "--backend", "gpu", "--quiet"]);
    assert_clean_failure(&o, CFL_BROKEN);
    let o = sphview(&["run", path(&scene), "--backend", "gpu", "--quiet", "--allow-unphysical"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let png = tmp.path().join("x.png");
    let o = sphview(&["snapshot", path(&scene), "--at", "0.1", "--out", path(&png)]);
    assert_clean_failure(&o, CFL_BROKEN);
    // The viewer's headless fallback pauses at the rule and fails when it ends.
    let o = Command::new(env!("CARGO_BIN_EXE_sphview"))
        .args(["view", path(&scene), "--exit-after-frames", "400", "--headless-out", path(&png)])
        .env_remove("DISPLAY")
        .env_remove("WAYLAND_DISPLAY")
        .output()
        .unwrap();
    assert_clean_failure(&o, "rule `cfl` broken");
}

#[test]
fn an_eos_ten_thousand_times_too_stiff_stops_the_run() {
    let tmp = tempfile::tempdir().unwrap();
    let scene = write_scene(tmp.path(), "stiff.toml", &TINY_SCENE.replace("k = 30.0 }", "k = 3.0e5 }"));
    let o = sphview(&["run", path(&scene), "--backend", "cpu", "--quiet"]);
    assert_clean_failure(&o, CFL_BROKEN);
}

#[test]
fn a_sane_run_is_not_stopped() {
    let tmp = tempfile::tempdir().unwrap();
    let o = sphview(&["run", path(&tiny_scene(tmp.path())), "--backend", "cpu", "--quiet"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(!stderr(&o).contains("rule `"), "{}", stderr(&o));
}

/// A small DFSPH column at rest; `capped`: one iteration to a tolerance no solve meets.
fn column(capped: bool) -> Scene {
    let s = SceneToml::new(2)
        .set("duration", 1.0)
        .set("dt", 0.004)
        .set("v_max", "off")
        .set("container.max", [0.2, 0.3])
        .set("container.corner_radius", 0.0)
        .set("fluid.spacing", 0.01)
        .set("fluid.rest_density", 1000.0)
        .block(&[0.0, 0.0], &[0.2, 0.1])
        .set("sph.h", 0.013)
        .set("sph.kernel", "bspline")
        .set("sph.solver", "dfsph")
        .set("sph.viscosity", laplacian(0.001))
        .set("timeline.gravity", [[0.0, 9.81]]);
    let s = if capped { s.set("sph.dfsph.max_iterations", 1u32).set("sph.dfsph.density_error", 1e-6) } else { s };
    s.scene("dfsph column")
}

#[test]
fn a_dfsph_density_solve_at_its_cap_step_after_step_stops_the_run() {
    let mut run = start(&column(true), Choice::Only(Engine::CpuF64), None).unwrap();
    let e = advance_to(&mut run, 0.5, &mut Quiet).unwrap_err();
    let DriveError::Health(HealthError::Unphysical { rule: Rule::DensitySolve, step, .. }) = e else { panic!("{e}") };
    assert_eq!(step, CAPPED_STEPS + 1, "the first step past the cap's run");
    assert!(e.to_string().contains("rule `density-solve` broken"), "{e}");
    // Allowed, it goes on.
    let mut scene = column(true);
    scene.allow_unphysical = true;
    let mut run = start(&scene, Choice::Only(Engine::CpuF64), None).unwrap();
    advance_to(&mut run, 0.3, &mut Quiet).unwrap();
    // The same column with the default cap and tolerance is not stopped.
    let mut run = start(&column(false), Choice::Only(Engine::CpuF64), None).unwrap();
    advance_to(&mut run, 0.3, &mut Quiet).unwrap();
}
