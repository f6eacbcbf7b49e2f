//! The health check's physics rules through the program (docs/health.md, "Physics
//! rules"): a run that v_max keeps below the speed and energy bounds but that has
//! stopped being physics stops, naming the rule and where it began; the flag lets it go
//! on; a sane run is not stopped.

use crate::support::cli::*;
use crate::support::gpu;
use crate::support::scenes::{SceneToml, laplacian};
use sphview::drive::{Choice, DriveError, Engine, Outputs, Quiet, Watch, advance_to, drive, start};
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
    // Named where the run of capped steps began: the first step (every step is capped).
    assert_eq!(step, 1, "{e}");
    assert!(run.solver.steps() > CAPPED_STEPS, "stopped at the check past the cap's run");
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

/// The notes a drive gives its watch.
#[derive(Default)]
struct Notes(Vec<String>);

impl Watch for Notes {
    fn note(&mut self, line: &str) {
        self.0.push(line.to_string());
    }
}

#[test]
fn the_cfl_warning_names_the_first_step_over_the_bound() {
    let tmp = tempfile::tempdir().unwrap();
    // The tiny scene at twice its dt meets the bound at rest and breaks it as the block
    // falls: the first step whose CFL number is over 1, stepped here one at a time.
    let text = TINY_SCENE.replace("dt = 0.001", "dt = 0.002");
    let o = sphview(&["run", path(&write_scene(tmp.path(), "t.toml", &text)), "--backend", "cpu", "--quiet"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let scene = Scene::parse(&text, "tiny").unwrap();
    let mut run = start(&scene, Choice::Only(Engine::CpuF32), None).unwrap();
    assert!(run.rules.cfl_number(0.0) < 1.0);
    let first = loop {
        assert!(run.solver.time() < scene.duration, "the scene breaks the bound");
        run.solver.advance(1).unwrap();
        let s = run.solver.health().unwrap();
        if run.rules.cfl_number(s.max_speed) > 1.0 {
            break s.step;
        }
    };
    let said = format!("warning: from step {first} (t = {:.6} s) the CFL number", first as f64 * scene.dt);
    assert!(stderr(&o).contains(&said), "{said}\n{}", stderr(&o));
    assert_eq!(stderr(&o).matches("the CFL number dt").count(), 1, "once: {}", stderr(&o));
}

#[test]
fn a_jet_into_a_corner_breaks_the_energy_rule_where_the_stability_study_flags_it() {
    use sphview::study::stability;
    let case = stability::matrix(false, false)
        .unwrap()
        .into_iter()
        .find(|c| c.group == "jet 50 m/s" && c.label == "into a corner")
        .unwrap();
    let verdict = stability::run_case(&case, None).unwrap();
    let (flagged, ..) = verdict.nonphysical.clone().expect("the study flags the jet");
    // The run, allowed to go on, warns with the energy rule at the step the study
    // flags (each sums in its own order: a step either way).
    let mut scene = case.scene.clone();
    scene.allow_unphysical = true;
    let mut run = start(&scene, Choice::Only(case.engine), None).unwrap();
    assert!(run.rules.judges_energy(), "the study's box is closed and still");
    let mut notes = Notes::default();
    drive(&mut run, case.until, Outputs::default(), &mut notes, &mut |_, _| Ok(())).unwrap();
    let energy: Vec<&String> = notes.0.iter().filter(|n| n.contains("rule `energy` broken")).collect();
    assert_eq!(energy.len(), 1, "{:?}", notes.0);
    let step: u64 = energy[0].split("step ").nth(1).and_then(|s| s.split(',').next()).unwrap().parse().unwrap();
    assert!(step.abs_diff(flagged) <= 1, "rule at step {step}, study at {flagged}: {}", energy[0]);
    // Not allowed, the run stops there.
    let mut run = start(&case.scene, Choice::Only(case.engine), None).unwrap();
    let e = advance_to(&mut run, case.until, &mut Quiet).unwrap_err();
    assert!(e.to_string().contains("rule `"), "{e}");
}

#[test]
fn a_settled_column_keeps_its_energy_and_breaks_no_rule() {
    // The validation tank, a closed still box, over its first 0.5 s (it settles by 0.3 s).
    let text = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/scenes/validation-tank-2d.toml")).unwrap();
    let scene = Scene::parse(&text, "tank").unwrap();
    let mut run = start(&scene, Choice::Only(Engine::CpuF32), None).unwrap();
    assert!(run.rules.judges_energy());
    let mut notes = Notes::default();
    let driven = drive(&mut run, 0.5, Outputs::default(), &mut notes, &mut |_, _| Ok(())).unwrap();
    assert!(driven.stop.is_none() && notes.0.is_empty(), "{:?} {:?}", driven.stop, notes.0);
}

#[test]
fn a_dfsph_run_reports_its_steps_and_solves() {
    let scene = concat!(env!("CARGO_MANIFEST_DIR"), "/scenes/experimental/validation-dam-break-2d-dfsph.toml");
    let o = sphview(&["run", scene, "--backend", "cpu", "--quiet", "--until", "0.05"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let out = stdout(&o);
    let dt = out.lines().find(|l| l.starts_with("dfsph      dt from")).expect("the dt line");
    let [lo, hi]: [f64; 2] = [3, 5].map(|k| dt.split_whitespace().nth(k).unwrap().parse().unwrap());
    let p = Params::new(&Scene::parse(&std::fs::read_to_string(scene).unwrap(), "dfsph").unwrap());
    let d = p.dfsph.as_ref().unwrap();
    assert!(d.dt_min.unwrap() <= lo && lo <= hi && hi <= p.dt, "{dt}");
    let solves = out.lines().find(|l| l.contains("iterations per step: density mean")).expect("the solves line");
    let number = |after: &str| -> f64 {
        solves.split(after).nth(1).unwrap().split([',', ';', ' ']).find(|w| !w.is_empty()).unwrap().parse().unwrap()
    };
    let (mean, most) = (number("density mean "), number("most "));
    assert!(mean >= 1.0 && mean <= most && most <= f64::from(d.max_iterations), "{solves}");
    assert!(solves.ends_with("0 solves at the cap"), "{solves}");
    // WCSPH runs print no such lines.
    let tmp = tempfile::tempdir().unwrap();
    let o = sphview(&["run", path(&tiny_scene(tmp.path())), "--backend", "cpu", "--quiet"]);
    assert!(!stdout(&o).contains("dfsph"), "{}", stdout(&o));
}
