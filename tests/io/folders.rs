//! What a new run, export or set of frames may remove from a folder: what sphview
//! wrote there before (its manifest), never the user's files (issue 20, item 4).

use crate::support::cli::*;
use sphview::io::run_file;

#[test]
fn a_new_run_removes_what_sphview_made_from_the_old_one_and_nothing_else() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tiny_run(tmp.path(), &["--backend", "cpu"]);
    sphview_ok(&["export", path(&dir), "--format", "csv"]);
    sphview_ok(&["pov", path(&dir), "--out", path(&dir), "--quiet"]);
    let frame = |i: usize| dir.join(format!("frame_{i:06}.pov"));
    assert!(dir.join("csv/state_000003.csv").is_file() && frame(3).is_file());
    // The user's own files, beside and among sphview's.
    std::fs::write(dir.join("notes.txt"), "mine").unwrap();
    std::fs::write(dir.join("csv/mine.txt"), "mine").unwrap();

    let o = sphview(&["run", path(&tmp.path().join("tiny.toml")), "--out", path(&dir), "--backend", "cpu", "--quiet"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stderr(&o).contains("made from an earlier run"), "{}", stderr(&o));
    assert!(!dir.join("csv/state_000000.csv").exists() && !frame(0).exists(), "the old run's exports and frames stay");
    assert_eq!(std::fs::read_to_string(dir.join("notes.txt")).unwrap(), "mine");
    assert_eq!(std::fs::read_to_string(dir.join("csv/mine.txt")).unwrap(), "mine");
    assert!(dir.join(run_file::FILE_NAME).is_file());

    // Fewer frames into the same folder: the earlier set's extra frames go, so a render
    // of the folder does not take them for this run's.
    let frames = tmp.path().join("frames");
    sphview_ok(&["pov", path(&dir), "--out", path(&frames), "--quiet"]);
    sphview_ok(&["pov", path(&dir), "--out", path(&frames), "--quiet", "--every", "2"]);
    let count = std::fs::read_dir(&frames)
        .unwrap()
        .filter(|e| e.as_ref().unwrap().path().extension().is_some_and(|x| x == "pov"))
        .count();
    assert_eq!(count, TINY_STATES.div_ceil(2));

    // A shorter export into the same folder: the longer one's extra states go.
    let csv = tmp.path().join("csv");
    sphview_ok(&["export", path(&dir), "--format", "csv", "--out", path(&csv)]);
    sphview_ok(&["export", path(&dir), "--format", "csv", "--out", path(&csv), "--every", "2"]);
    assert!(csv.join("state_000001.csv").is_file() && !csv.join("state_000002.csv").exists());
}

#[cfg(unix)]
#[test]
fn a_manifest_never_reaches_outside_its_folder() {
    let tmp = tempfile::tempdir().unwrap();
    let scene = tiny_scene(tmp.path());
    let (dir, elsewhere) = (tmp.path().join("run"), tmp.path().join("elsewhere"));
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::create_dir_all(&elsewhere).unwrap();
    for name in ["victim.txt", "through-link.txt", "linked.txt"] {
        std::fs::write(elsewhere.join(name), "keep").unwrap();
    }
    std::os::unix::fs::symlink(&elsewhere, dir.join("link")).unwrap();
    std::os::unix::fs::symlink(elsewhere.join("linked.txt"), dir.join("file-link")).unwrap();
    // A crafted manifest: a way out, an absolute path, a name through a link to a
    // folder, a link to a file, a linked folder as a folder.
    let crafted = format!(
        "../elsewhere/victim.txt\n{}\nlink/through-link.txt\nfile-link\nlink/\n",
        elsewhere.join("victim.txt").display()
    );
    std::fs::write(dir.join(sphview::io::manifest::FILE_NAME), crafted).unwrap();
    store_run(&scene, &dir, &["--backend", "cpu"]);
    for name in ["victim.txt", "through-link.txt", "linked.txt"] {
        assert_eq!(std::fs::read_to_string(elsewhere.join(name)).unwrap(), "keep", "{name} was removed");
    }
    assert!(dir.join("link").is_symlink() && dir.join("file-link").is_symlink());
}
