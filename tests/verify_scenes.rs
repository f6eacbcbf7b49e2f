//! `sphview verify` passes on every shipped scene (a few steps each): the GPU within
//! the bounds f32 arithmetic on the CPU sets, pass by pass (docs/model.md).

mod gpu_common;

use std::process::Command;

#[test]
fn verify_passes_on_every_shipped_scene() {
    if gpu_common::context().is_none() {
        return;
    }
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes");
    let mut scenes: Vec<_> = std::fs::read_dir(&dir)
        .expect("scenes/")
        .map(|e| e.expect("a directory entry").path())
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .collect();
    scenes.sort();
    assert!(scenes.len() >= 7, "{scenes:?}");
    for scene in scenes {
        let out = Command::new(env!("CARGO_BIN_EXE_sphview"))
            .args(["verify", "--steps", "3"])
            .arg(&scene)
            .output()
            .expect("sphview runs");
        let text = String::from_utf8_lossy(&out.stdout);
        println!("{}\n{text}", scene.display());
        assert!(out.status.success(), "{}: {}\n{text}", scene.display(), String::from_utf8_lossy(&out.stderr));
    }
}
