//! The one way to start and drive a run (src/drive/): the behaviours its callers used
//! to disagree on, each driven as a user meets it.

use crate::support::cli::*;
use crate::support::gpu;
use sphview::drive::{Choice, Engine, Initial, Outputs, Quiet, Source, drive, start};
use sphview::io::run_file::{self, RunWriter};
use sphview::scene::Scene;
use sphview::study::error::{Case, ErrorStudy, trace};
use std::path::Path;
use std::process::Command;

/// A block that moves at 0.5 m/s with no gravity, clear of the walls for the first
/// 0.1 s; its time step does not divide 0.01 s.
const GLIDE: &str = r#"
dimension = 2
duration = 0.1
dt = 0.0007
[container]
min = [0.0, 0.0]
max = [2.0, 1.0]
corner_radius = 0.05
[fluid]
spacing = 0.02
rest_density = 1000.0
[[fluid.block]]
min = [0.4, 0.4]
max = [0.6, 0.6]
velocity = [0.5, 0.0]
[sph]
h = 0.04
eos = { kind = "linear", k = 30.0 }
[timeline]
gravity = [[0.0, 0.0]]
"#;

#[test]
fn snapshot_surface_and_the_viewer_stop_a_blow_up() {
    let tmp = tempfile::tempdir().unwrap();
    let scene = stiff_scene(tmp.path());
    let png = tmp.path().join("x.png");
    let o = sphview(&["surface", path(&scene), "--at", "0.1", "--devices", "cpu", "--cell", "0"]);
    assert_clean_failure(&o, "health check: step 4, t = 0.004000 s: kinetic energy");
    if gpu::context().is_none() {
        return;
    }
    // The GPU takes the stiff scene in its stride; a particle mass f32 cannot hold
    // turns it to NaN from the first step.
    let scene = tmp.path().join("heavy.toml");
    std::fs::write(&scene, TINY_SCENE.replace("particle_mass = 2.0", "particle_mass = 1e39")).unwrap();
    let o = sphview(&["snapshot", path(&scene), "--at", "0.1", "--out", path(&png)]);
    assert_clean_failure(&o, "health check: step 1, t = 0.001000 s: particle 0 is not finite");
    assert!(!png.exists(), "no picture of a broken state");
    // The viewer's headless fallback (no display): it pauses at the broken rule and
    // the command fails when it ends.
    let o = Command::new(env!("CARGO_BIN_EXE_sphview"))
        .args(["view", path(&scene), "--particles", "384", "--exit-after-frames", "400"])
        .arg("--headless-out")
        .arg(&png)
        .env_remove("DISPLAY")
        .env_remove("WAYLAND_DISPLAY")
        .output()
        .unwrap();
    assert_clean_failure(&o, "stopped by its health check");
}

#[test]
fn the_state_at_t_is_the_latest_at_or_before_it_and_past_the_end_is_an_error() {
    let tmp = tempfile::tempdir().unwrap();
    let scene = tiny_scene(tmp.path());
    let dir = tmp.path().join("run");
    store_run(&scene, &dir, &["--backend", "cpu"]);
    // States at 0, 0.042, 0.084, 0.126 s: at 0.1 the one at 0.084.
    let out = sphview_ok(&["surface", path(&dir), "--at", "0.1", "--devices", "cpu", "--cell", "0"]);
    assert!(out.contains("t = 0.0840 s (step 84)"), "{out}");
    let source = Source::open(Some(&dir)).unwrap();
    let (_, s) = source.stored_at(0.1, &mut Quiet).unwrap();
    assert_eq!(s.step, 84);
    assert_eq!(source.stored_at(0.084, &mut Quiet).unwrap().1.step, 84, "at a state's own time, that state");
    let e = source.stored_at(0.2, &mut Quiet).unwrap_err().to_string();
    assert!(e.contains("past the end") && e.contains("0.126"), "{e}");
    let o = sphview(&["surface", path(&scene), "--at", "1e6", "--devices", "cpu"]);
    assert_clean_failure(&o, "past the end");
    assert!(stderr(&o).contains("its duration is 0.15 s"), "{}", stderr(&o));
    if gpu::context().is_none() {
        return;
    }
    let png = tmp.path().join("x.png");
    let out = sphview_ok(&["snapshot", path(&dir), "--at", "0.1", "--out", path(&png), "--size", "64x48"]);
    assert!(out.contains("the state at t = 0.084000 s"), "{out}");
    let o = sphview(&["snapshot", path(&scene), "--at", "1e6", "--out", path(&png)]);
    assert_clean_failure(&o, "past the end");
}

#[test]
fn view_and_snapshot_refuse_a_header_its_scene_cannot_have_made() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("run");
    std::fs::create_dir(&dir).unwrap();
    let w = RunWriter::create(&dir.join(run_file::FILE_NAME), TINY_SCENE, 3, 1_000_000).unwrap();
    drop(w);
    let wants = "the header says 1000000 particles, its scene makes at most";
    assert_clean_failure(&sphview(&["snapshot", path(&dir), "--out", path(&tmp.path().join("x.png"))]), wants);
    let o = Command::new(env!("CARGO_BIN_EXE_sphview"))
        .args(["view", path(&dir), "--exit-after-frames", "1"])
        .env_remove("DISPLAY")
        .env_remove("WAYLAND_DISPLAY")
        .output()
        .unwrap();
    assert_clean_failure(&o, wants);
    let o = sphview(&["view", path(&dir), "--particles", "5"]);
    assert_clean_failure(&o, "the header says");
}

#[test]
fn start_sets_the_shapes_initial_velocities_on_every_engine() {
    let scene = Scene::parse(GLIDE, "glide").unwrap();
    let ctx = gpu::context();
    let mut engines = vec![Engine::CpuF32, Engine::CpuF64];
    engines.extend(ctx.as_ref().map(|_| Engine::Gpu));
    for engine in engines {
        let mut run = start(&scene, Choice::Only(engine), ctx.as_ref()).unwrap();
        let state = run.solver.state().unwrap();
        assert!(state.len() > 50);
        assert!(state.vel.iter().all(|v| v[0] == 0.5 && v[1] == 0.0), "{engine:?}: {:?}", &state.vel[..3]);
        assert_eq!((run.particles, run.engine), (state.len(), engine));
    }
    // Given particles start from their own (zero) velocities.
    let initial = Initial { points: vec![[1.0, 0.5, 0.0]], velocities: vec![[0.0; 3]] };
    let mut run = sphview::drive::start_from(&scene, initial, Choice::Only(Engine::CpuF64), None).unwrap();
    assert_eq!(run.solver.state().unwrap().vel, vec![[0.0f32; 3]]);
}

#[test]
fn the_error_study_samples_a_moving_block_at_the_sample_times() {
    // Momentum is conserved clear of the walls, so the centre of mass moves at exactly
    // 0.5 m/s: read at the step after each sample time, it would be up to 0.5 · dt =
    // 3.5e-4 m ahead.
    let scene = Scene::parse(GLIDE, "glide").unwrap();
    let study = ErrorStudy { samples: 7, ..ErrorStudy::new(scene.clone(), 0.07) };
    let x0 = start(&scene, Choice::Only(Engine::CpuF64), None).unwrap().solver.diagnostics().unwrap().centre_of_mass[0];
    let case = Case { knob: None, label: "glide".into(), scene, engine: Engine::CpuF64 };
    let t = trace(&case, &study, None).unwrap();
    assert_eq!(t.times.len(), 7);
    for (k, (time, com)) in t.times.iter().zip(&t.com).enumerate() {
        let want = 0.01 * (k + 1) as f64;
        assert!((time - want).abs() < 1e-12, "sample {k} at {time}, not {want}");
        let drift = com[0] - (x0 + 0.5 * want);
        assert!(drift.abs() < 1e-9, "sample {k}: com x off by {drift:e} m");
    }
}

#[test]
fn a_stored_run_is_indexed_and_read_one_state_at_a_time_in_any_order() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tiny_run(tmp.path(), &["--backend", "cpu"]);
    let whole = run_file::read(&dir.join(run_file::FILE_NAME)).unwrap();
    let mut stored = Source::open(Some(&dir)).unwrap().stored_states(&mut Quiet).unwrap();
    assert_eq!(stored.entries().len(), TINY_STATES);
    for i in [3, 0, 2, 2, 1] {
        let s = stored.read(i).unwrap();
        assert_eq!((s.step, &s.pos, &s.vel), (whole.states[i].step, &whole.states[i].pos, &whole.states[i].vel));
        assert_eq!(stored.entries()[i].time, whole.states[i].time);
    }
    assert!(stored.read(TINY_STATES).is_err());
}

#[test]
fn states_up_to_until_are_the_same_from_a_scene_and_from_its_stored_run() {
    let tmp = tempfile::tempdir().unwrap();
    let scene = tiny_scene(tmp.path());
    let dir = tmp.path().join("run");
    store_run(&scene, &dir, &["--backend", "cpu"]);
    let frames = |input: &Path, out: &str| {
        let out = tmp.path().join(out);
        sphview_ok(&["pov", path(input), "--out", path(&out), "--until", "0.0839", "--quiet"]);
        std::fs::read_dir(&out)
            .unwrap()
            .filter(|e| e.as_ref().unwrap().path().extension().is_some_and(|x| x == "pov"))
            .count()
    };
    // States at 0 and 0.042 s; the one at 0.084 s is after 0.0839.
    assert_eq!((frames(&scene, "live"), frames(&dir, "stored")), (2, 2));
}

#[test]
fn a_drive_resumed_where_another_ended_keeps_each_state_once() {
    let scene = Scene::parse(TINY_SCENE, "tiny").unwrap();
    let mut run = start(&scene, Choice::Only(Engine::CpuF32), None).unwrap();
    let interval = run.params.output_interval();
    let mut steps = Vec::new();
    for k in 1..=2 {
        let out = Outputs { states: true, file: None };
        let until = run.params.output_time(k);
        let driven = drive(&mut run, until, out, &mut Quiet, &mut |_, tick| {
            steps.extend(tick.state.map(|(_, s)| s.step));
            Ok(())
        })
        .unwrap();
        assert!(driven.stop.is_none());
    }
    assert_eq!(steps, vec![0, interval, 2 * interval]);
}

#[test]
fn a_drive_resumed_between_output_times_keeps_the_output_times() {
    let scene = Scene::parse(TINY_SCENE, "tiny").unwrap();
    let mut run = start(&scene, Choice::Only(Engine::CpuF32), None).unwrap();
    let (period, interval, dt) = (run.params.output_period(), run.params.output_interval(), run.params.dt);
    assert!(interval > 2, "a mid-interval time to stop at");
    // Each drive's ticks: (output index, step, time, state kept, end reached).
    let drive_to = |run: &mut sphview::drive::Started, until: f64| {
        let mut ticks = Vec::new();
        let out = Outputs { states: true, file: None };
        let driven = drive(run, until, out, &mut Quiet, &mut |solver, tick| {
            let state = tick.state.map(|(_, s)| (s.step, s.time));
            ticks.push((tick.output, solver.steps(), solver.time(), state, tick.end));
            Ok(())
        })
        .unwrap();
        assert!(driven.stop.is_none());
        ticks
    };
    // To 1.5 output periods: the start, the first output time, the end between two.
    let mid = 1.5 * period;
    let first = drive_to(&mut run, mid);
    let at_mid = run.params.steps_at(mid);
    assert!(!at_mid.is_multiple_of(interval), "the first drive ends between output times");
    assert_eq!(
        first.iter().map(|t| (t.0, t.1)).collect::<Vec<_>>(),
        [(Some(0), 0), (Some(1), interval), (None, at_mid)]
    );
    assert_eq!(first.iter().map(|t| t.4).collect::<Vec<_>>(), [false, false, true]);
    assert_eq!(run.solver.steps(), at_mid);
    assert!((run.solver.time() - at_mid as f64 * dt).abs() < 1e-12);
    // Resumed: the next output times, not the state it starts from, each at its own time.
    let third = run.params.output_time(3);
    let second = drive_to(&mut run, third);
    let outputs: Vec<_> = second.iter().map(|t| (t.0, t.3.map(|s| s.0))).collect();
    assert_eq!(outputs, [(Some(2), Some(2 * interval)), (Some(3), Some(3 * interval))]);
    for (k, t) in [2, 3].into_iter().zip(&second) {
        let (_, time) = t.3.unwrap();
        assert!((time - run.params.output_time(k)).abs() < 1e-12, "state {k} at {time}");
    }
    assert!(second.last().unwrap().4, "the last tick is the end");
}

#[test]
fn advance_to_lands_on_the_whole_step_at_or_before_t() {
    // GLIDE's dt (0.7 ms) divides neither its output period nor round times.
    let scene = Scene::parse(GLIDE, "glide").unwrap();
    let ctx = gpu::context();
    let mut engines = vec![Engine::CpuF32];
    engines.extend(ctx.as_ref().map(|_| Engine::Gpu));
    for engine in engines {
        let mut run = start(&scene, Choice::Only(engine), ctx.as_ref()).unwrap();
        let dt = run.params.dt;
        // (asked for, the step it lands on): between steps the one before; within
        // 1e-9 s below a step, that step; a time already passed, no step.
        for (t, want) in [(3.5 * dt, 3), (5.0 * dt - 5e-10, 5), (2.0 * dt, 5), (0.01, 14), (20.5 * dt, 20)] {
            run.solver.advance_to(t).unwrap();
            assert_eq!(run.solver.steps(), want, "{engine:?}: advance_to({t})");
            assert!((run.solver.time() - want as f64 * dt).abs() < 1e-12, "{engine:?}: {}", run.solver.time());
        }
    }
}

#[test]
fn the_viewer_pauses_at_a_broken_rule_until_a_restart() {
    use sphview::view::controller::{Controller, Event};
    let Some(ctx) = gpu::context() else { return };
    let heavy = Scene::parse(&TINY_SCENE.replace("particle_mass = 2.0", "particle_mass = 1e39"), "heavy").unwrap();
    let mut c = Controller::new_live(ctx.clone(), heavy).unwrap();
    c.handle(Event::Substeps(Some(50))).unwrap();
    c.advance().unwrap();
    // The first frame's health log arrives a frame late: once the GPU is done with it,
    // the next frame's check reads it (without the wait, whether it had arrived by
    // then depended on the machine's load).
    ctx.wait().unwrap();
    c.advance().unwrap();
    let why = c.stopped().expect("stopped by the health check").to_string();
    assert!(why.contains("is not finite"), "{why}");
    assert!(c.status().paused && c.status().stopped.is_some());
    c.handle(Event::TogglePause).unwrap();
    assert!(c.status().paused, "space does not run a stopped simulation");
    let steps = c.status().steps;
    c.handle(Event::Step).unwrap();
    assert_eq!(c.status().steps, steps, "nor does a single step");
    c.handle(Event::Restart).unwrap();
    assert!(!c.status().paused && c.stopped().is_none() && c.status().steps == 0, "a restart runs it again");
}
