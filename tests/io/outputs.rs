//! Outputs touch only what is ours and lose no error (docs/health.md, "Outputs"), driven
//! through the program with faults made in a temporary folder, never the system's /dev:
//! a FIFO is written in place, a link keeps being a link, a folder is refused, a copy of
//! /dev/full (made with mknod where that is permitted) fails with ENOSPC.

use crate::support::cli::*;
use std::fs::FileType;
use std::os::unix::fs::FileTypeExt;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// `sphview surface` of the tiny scene's first state on the CPU, its surfels to `out`.
fn surface_to(dir: &Path, out: &Path) -> Output {
    let scene = tiny_scene(dir);
    sphview(&["surface", path(&scene), "--devices", "cpu", "--cell", "0", "--out", path(out)])
}

fn kind(p: &Path) -> FileType {
    std::fs::symlink_metadata(p).unwrap().file_type()
}

/// A FIFO at `p`, made with the system's mkfifo.
fn mkfifo(p: &Path) {
    let st = Command::new("mkfifo").arg(p).status().expect("run mkfifo");
    assert!(st.success(), "mkfifo {}", p.display());
}

/// A character device with /dev/full's numbers (1, 7) at `p`, or None (and why, printed)
/// where mknod is refused: it needs root, or CAP_MKNOD in a container.
fn full_device(p: &Path) -> Option<PathBuf> {
    match Command::new("mknod").arg(p).args(["c", "1", "7"]).output() {
        Ok(o) if o.status.success() => Some(p.to_path_buf()),
        Ok(o) => {
            eprintln!("skipping the /dev/full case: mknod refused: {}", stderr(&o).trim());
            None
        }
        Err(e) => {
            eprintln!("skipping the /dev/full case: cannot run mknod: {e}");
            None
        }
    }
}

/// Only temporaries named `.sphview-*` count as left behind.
fn leftovers(dir: &Path) -> Vec<String> {
    std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.starts_with(".sphview-"))
        .collect()
}

/// Asserts a failed exit, one error line that contains `wants` (a software Vulkan
/// driver may print its own warnings), and no "wrote".
fn assert_one_line_failure(o: &Output, wants: &str) {
    assert_clean_failure(o, wants);
    let err = stderr(o);
    let errors: Vec<&str> = err.lines().filter(|l| l.starts_with("error:")).collect();
    assert!(errors.len() == 1 && errors[0].contains(wants), "not one error line with {wants:?}: {err}");
    assert!(!stdout(o).contains("wrote"), "said it wrote: {}", stdout(o));
}

#[test]
fn a_fifo_is_written_in_place_and_stays_a_fifo() {
    let tmp = tempfile::tempdir().unwrap();
    let fifo = tmp.path().join("surfels.ply");
    mkfifo(&fifo);
    // The reader waits for a writer; a FIFO renamed over is never opened, so the test
    // gives up on it rather than hang (the process exits past a blocked thread).
    let (tx, rx) = std::sync::mpsc::channel();
    let reader = fifo.clone();
    std::thread::spawn(move || tx.send(std::fs::read(reader)));
    let o = surface_to(tmp.path(), &fifo);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(kind(&fifo).is_fifo(), "the FIFO was replaced");
    let got = rx.recv_timeout(std::time::Duration::from_secs(60)).expect("the FIFO was never written").unwrap();
    assert!(got.starts_with(b"ply\n"), "the reader got {} bytes, not a PLY", got.len());
    assert_eq!(leftovers(tmp.path()), Vec::<String>::new());
}

#[test]
fn a_link_stays_a_link_and_its_target_gets_the_content() {
    let tmp = tempfile::tempdir().unwrap();
    let elsewhere = tmp.path().join("elsewhere");
    std::fs::create_dir(&elsewhere).unwrap();
    let real = elsewhere.join("real.ply");
    std::fs::write(&real, b"old").unwrap();
    let link = tmp.path().join("surfels.ply");
    std::os::unix::fs::symlink(&real, &link).unwrap();
    let o = surface_to(tmp.path(), &link);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(kind(&link).is_symlink(), "the link was replaced by a file");
    assert_eq!(std::fs::read_link(&link).unwrap(), real);
    assert!(std::fs::read(&real).unwrap().starts_with(b"ply\n"), "the target was not written");
    assert_eq!(leftovers(tmp.path()), Vec::<String>::new());
    assert_eq!(leftovers(&elsewhere), Vec::<String>::new());
}

#[test]
fn a_folder_as_an_output_is_one_line_that_names_it() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("a-folder");
    std::fs::create_dir(&dir).unwrap();
    let o = surface_to(tmp.path(), &dir);
    assert_one_line_failure(&o, &format!("cannot write {}: it is a folder, not a file", dir.display()));
    assert!(kind(&dir).is_dir());
    assert_eq!(std::fs::read_dir(&dir).unwrap().count(), 0);
    assert_eq!(leftovers(tmp.path()), Vec::<String>::new());
}

#[test]
fn a_file_where_a_folder_should_be_says_so() {
    let tmp = tempfile::tempdir().unwrap();
    let scene = tiny_scene(tmp.path());
    let file = tmp.path().join("taken");
    std::fs::write(&file, b"mine").unwrap();
    for args in [
        vec!["run", path(&scene), "--out", path(&file), "--backend", "cpu", "--quiet"],
        vec!["pov", path(&scene), "--out", path(&file), "--quiet"],
    ] {
        let o = sphview(&args);
        assert_one_line_failure(&o, &format!("{} is a file, not a folder", file.display()));
        assert!(!stderr(&o).contains("File exists"), "{}", stderr(&o));
    }
    assert_eq!(std::fs::read(&file).unwrap(), b"mine");
}

#[test]
fn a_full_device_is_written_in_place_and_its_error_is_reported() {
    let tmp = tempfile::tempdir().unwrap();
    let Some(full) = full_device(&tmp.path().join("full")) else {
        return;
    };
    let o = surface_to(tmp.path(), &full);
    assert_one_line_failure(&o, &format!("cannot write {}: No space left on device (os error 28)", full.display()));
    assert!(kind(&full).is_char_device(), "the device node was replaced");
    assert_eq!(leftovers(tmp.path()), Vec::<String>::new());
}

#[test]
fn a_snapshot_to_a_full_device_fails_and_does_not_say_it_wrote() {
    let tmp = tempfile::tempdir().unwrap();
    let Some(full) = full_device(&tmp.path().join("full")) else {
        return;
    };
    if crate::support::gpu::context().is_none() {
        return;
    }
    let scene = tiny_scene(tmp.path());
    // A small picture: its PNG fits the write buffer, so the error comes at the last flush.
    for size in ["32x24", "1280x720"] {
        let o = sphview(&["snapshot", path(&scene), "--size", size, "--out", path(&full)]);
        assert_one_line_failure(&o, &format!("cannot write {}: No space left on device", full.display()));
        assert!(kind(&full).is_char_device(), "the device node was replaced");
    }
    assert_eq!(leftovers(tmp.path()), Vec::<String>::new());
}
