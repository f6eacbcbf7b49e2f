//! Running the program as a user does, and the tiny 3D scene the stored-run tests share.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// 384 particles in a unit box for 0.15 s: four stored states (t = 0, 0.042, 0.084,
/// 0.126 s) while the box turns from 0° to 30°. Kept as text: run files store it
/// verbatim, and the tests compare and edit it as text.
pub const TINY_SCENE: &str = r#"
title = "tiny 3D test"
dimension = 3
duration = 0.15
dt = 0.001
[container]
min = [0.0, 0.0, 0.0]
max = [1.0, 1.0, 1.0]
corner_radius = 0.05
[fluid]
spacing = 0.05
particle_mass = 2.0
[[fluid.block]]
min = [0.3, 0.05, 0.3]
max = [0.7, 0.35, 0.7]
[sph]
h = 0.1
eos = { kind = "linear", k = 30.0 }
[timeline]
box_angle = [[0.0, 0.0], [0.15, 30.0]]
"#;

/// The states the tiny scene stores.
pub const TINY_STATES: usize = 4;

/// Writes the tiny scene into `dir`.
pub fn tiny_scene(dir: &Path) -> PathBuf {
    write_scene(dir, "tiny.toml", TINY_SCENE)
}

/// Writes a scene file `name` into `dir`.
pub fn write_scene(dir: &Path, name: &str, text: &str) -> PathBuf {
    let path = dir.join(name);
    std::fs::write(&path, text).expect("write the scene");
    path
}

/// The program under test, to be given arguments and environment.
pub fn command() -> Command {
    Command::new(env!("CARGO_BIN_EXE_sphview"))
}

/// Runs sphview with `args`.
pub fn sphview(args: &[&str]) -> Output {
    command().args(args).output().expect("run sphview")
}

/// Runs sphview and fails the test when it fails; its stdout.
pub fn sphview_ok(args: &[&str]) -> String {
    let out = sphview(args);
    assert!(out.status.success(), "sphview {args:?} failed:\n{}\n{}", stdout(&out), stderr(&out));
    stdout(&out)
}

/// `sphview run SCENE --out DIR --quiet` plus `extra`.
pub fn store_run(scene: &Path, dir: &Path, extra: &[&str]) {
    let mut args = vec!["run", path(scene), "--out", path(dir), "--quiet"];
    args.extend_from_slice(extra);
    sphview_ok(&args);
}

/// The tiny scene written into `tmp` and stored as a run in `tmp`/run (`extra` as for
/// [`store_run`]); the run folder.
pub fn tiny_run(tmp: &Path, extra: &[&str]) -> PathBuf {
    let dir = tmp.join("run");
    store_run(&tiny_scene(tmp), &dir, extra);
    dir
}

pub fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

pub fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// A failure with a one-line error and no panic.
pub fn assert_clean_failure(o: &Output, wants: &str) {
    let err = stderr(o);
    assert!(!o.status.success(), "expected a failure, got success:\n{}", stdout(o));
    assert!(!err.contains("panicked"), "{err}");
    assert!(err.contains(wants), "wanted {wants:?} in: {err}");
}

/// The tiny scene too stiff for its time step, without terminal velocity: its kinetic
/// energy is over the bound at step 4 on the CPU (with the thesis's model: Müller's pressure force and walls
/// that do not count, which give way fastest).
pub fn stiff_scene(dir: &Path) -> PathBuf {
    let text = TINY_SCENE
        .replace("k = 30.0 }", "k = 3.0e6 }\npressure_force = \"muller\"")
        .replace("dt = 0.001", "dt = 0.001\nv_max = \"off\"")
        + "[wall]\ndensity = false\n";
    write_scene(dir, "stiff.toml", &text)
}

pub fn path(p: &Path) -> &str {
    p.to_str().expect("a UTF-8 temporary path")
}

/// Runs `cmd` (its output piped); fails the test when it runs longer than `secs`.
pub fn within_secs(mut cmd: Command, secs: u64) -> std::process::Output {
    use std::process::Stdio;
    let mut child = cmd.stdout(Stdio::piped()).stderr(Stdio::piped()).spawn().unwrap();
    let start = std::time::Instant::now();
    while child.try_wait().unwrap().is_none() {
        if start.elapsed().as_secs() >= secs {
            let _ = child.kill();
            let _ = child.wait();
            panic!("{cmd:?} still running after {secs} s");
        }
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    child.wait_with_output().unwrap()
}
