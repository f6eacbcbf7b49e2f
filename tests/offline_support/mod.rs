//! Shared by the offline tests: a tiny 3D scene and a way to run the program.

#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// 384 particles in a unit box for 0.15 s: four stored states (t = 0, 0.042, 0.084,
/// 0.126 s) while the box turns from 0° to 30°.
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
    let path = dir.join("tiny.toml");
    std::fs::write(&path, TINY_SCENE).expect("write the scene");
    path
}

/// Runs sphview with `args`.
pub fn sphview(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_sphview")).args(args).output().expect("run sphview")
}

/// Runs sphview and fails the test when it fails; its stdout.
pub fn sphview_ok(args: &[&str]) -> String {
    let out = sphview(args);
    assert!(
        out.status.success(),
        "sphview {args:?} failed:\n{}\n{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8_lossy(&out.stdout).into_owned()
}

/// `sphview run SCENE --out DIR --quiet` plus `extra`.
pub fn store_run(scene: &Path, dir: &Path, extra: &[&str]) {
    let mut args = vec!["run", path(scene), "--out", path(dir), "--quiet"];
    args.extend_from_slice(extra);
    sphview_ok(&args);
}

pub fn path(p: &Path) -> &str {
    p.to_str().expect("a UTF-8 temporary path")
}
