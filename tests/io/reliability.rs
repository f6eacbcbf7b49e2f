//! The seven failures of the reliability issue, each driven through the program as a
//! user met it: stored runs kept whole, locked and finished; blow-ups stopped; no
//! panics; crafted run files; runs cut short; the counts, rates and roundings.

use crate::support::cli::*;
use crate::support::scenes::{Raw, SceneToml, laplacian};
use sphview::io::run_file::{self, Ending, RunFolder, RunWriter};
use sphview::scene::Scene;
use sphview::sim::health::{Health, Summary, f32_rounding};
use sphview::sim::params::Params;
use std::path::Path;
use std::process::{Command, Stdio};

/// The tiny scene with `from` replaced by `to`.
fn variant(dir: &Path, name: &str, from: &str, to: &str) -> std::path::PathBuf {
    assert!(TINY_SCENE.contains(from), "{from}");
    write_scene(dir, name, &TINY_SCENE.replace(from, to))
}

/// Files whose name starts with `.sphview-` (temporaries) anywhere below `dir`.
fn temporaries(dir: &Path) -> Vec<String> {
    let mut out = Vec::new();
    for e in std::fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        if p.is_dir() {
            out.extend(temporaries(&p));
        } else if p.file_name().unwrap().to_string_lossy().starts_with(".sphview-") {
            out.push(p.display().to_string());
        }
    }
    out
}

// 1. A failed start destroys an earlier run.
#[test]
fn a_failed_start_leaves_an_earlier_run_untouched() {
    let tmp = tempfile::tempdir().unwrap();
    let scene = tiny_scene(tmp.path());
    let dir = tmp.path().join("run");
    store_run(&scene, &dir, &["--backend", "cpu"]);
    let file = dir.join(run_file::FILE_NAME);
    let before = std::fs::read(&file).unwrap();

    let o = sphview(&["run", path(&scene), "--out", path(&dir), "--backend", "gpu", "--precision", "f64"]);
    assert_clean_failure(&o, "f32 only");
    let o = command()
        .args(["run", path(&scene), "--out", path(&dir), "--backend", "gpu"])
        .env("WGPU_ADAPTER_NAME", "no such adapter")
        .output()
        .unwrap();
    assert_clean_failure(&o, "names no adapter");
    let o = sphview(&["run", path(&tmp.path().join("missing.toml")), "--out", path(&dir)]);
    assert!(!o.status.success());
    assert_eq!(std::fs::read(&file).unwrap(), before, "the earlier run changed");

    // A scene text too long for a header fails before the file is touched.
    let long = "#".repeat((64 << 20) + 1);
    assert!(RunWriter::create(&file, &long, 3, 384).is_err());
    assert_eq!(std::fs::read(&file).unwrap(), before);
    assert_eq!(temporaries(tmp.path()), Vec::<String>::new());
}

// 2. Two runs into one folder; stale state files; temporaries; modes.
#[test]
fn a_second_run_into_a_locked_folder_fails() {
    let tmp = tempfile::tempdir().unwrap();
    let scene = tiny_scene(tmp.path());
    let dir = tmp.path().join("run");
    let held = RunFolder::lock(&dir).unwrap();
    let o = sphview(&["run", path(&scene), "--out", path(&dir), "--backend", "cpu", "--quiet"]);
    assert_clean_failure(&o, "another sphview run is writing into this folder");
    assert!(!dir.join(run_file::FILE_NAME).exists());
    drop(held);
    store_run(&scene, &dir, &["--backend", "cpu"]);
    assert_eq!(run_file::read(&dir.join(run_file::FILE_NAME)).unwrap().states.len(), TINY_STATES);
}

#[test]
fn a_new_run_removes_the_state_files_of_the_old_one_and_says_so() {
    let tmp = tempfile::tempdir().unwrap();
    let scene = tiny_scene(tmp.path());
    let dir = tmp.path().join("run");
    store_run(&scene, &dir, &["--backend", "cpu", "--format", "csv"]);
    assert!(dir.join("state_000003.csv").exists());
    let o = sphview(&["run", path(&scene), "--out", path(&dir), "--backend", "cpu", "--quiet", "--steps", "50"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stderr(&o).contains("removed 4 state files of an earlier run"), "{}", stderr(&o));
    let left: Vec<_> = std::fs::read_dir(&dir).unwrap().map(|e| e.unwrap().file_name()).collect();
    assert!(!left.iter().any(|n| n.to_string_lossy().starts_with("state_")), "{left:?}");
    assert_eq!(run_file::read(&dir.join(run_file::FILE_NAME)).unwrap().states.len(), 2);
}

#[cfg(unix)]
#[test]
fn output_files_have_the_usual_mode_and_no_temporaries_are_left() {
    use std::os::unix::fs::PermissionsExt;
    let tmp = tempfile::tempdir().unwrap();
    let dir = tiny_run(tmp.path(), &["--backend", "cpu", "--format", "csv"]);
    sphview_ok(&["export", path(&dir), "--format", "vtk"]);
    sphview_ok(&["pov", path(&dir), "--out", path(&tmp.path().join("pov")), "--quiet"]);
    // What File::create gives under this process's umask (0644 under the usual 022).
    let plain = tmp.path().join("plain");
    std::fs::File::create(&plain).unwrap();
    let mode = |p: &Path| std::fs::metadata(p).unwrap().permissions().mode() & 0o777;
    let want = mode(&plain);
    for f in [
        dir.join("run.sphrun"),
        dir.join("state_000000.csv"),
        dir.join("vtk/state_000000.vtk"),
        dir.join("vtk/states.vtk.series"),
        tmp.path().join("pov/frame_000000.pov"),
    ] {
        assert_eq!(mode(&f), want, "{}", f.display());
    }
    assert_eq!(temporaries(tmp.path()), Vec::<String>::new());
}

#[cfg(unix)]
#[test]
fn an_interrupted_run_ends_its_file_and_leaves_no_temporaries() {
    let tmp = tempfile::tempdir().unwrap();
    let scene = variant(tmp.path(), "long.toml", "duration = 0.15", "duration = 1000.0");
    let dir = tmp.path().join("run");
    // Wait for a few states, then Ctrl-C.
    let args = ["run", path(&scene), "--out", path(&dir), "--backend", "cpu", "--quiet", "--format", "vtk"];
    let out = signal_when(&args, &dir.join("state_000002.vtk"), "INT");
    assert_clean_failure(&out, "interrupted at t =");
    let run = run_file::read(&dir.join(run_file::FILE_NAME)).unwrap();
    assert_eq!(run.damage, None);
    let end = run.end.expect("an end record");
    assert_eq!(end.ending, Ending::Interrupted);
    assert!(run.states.len() >= 3 && end.time >= run.states.last().unwrap().time);
    assert_eq!(temporaries(tmp.path()), Vec::<String>::new());
    let o = sphview(&["replay", path(&dir)]);
    assert_clean_failure(&o, "interrupted");
}

/// Starts `args`, waits until `ready` exists (60 s at most), then sends `signal`.
#[cfg(unix)]
fn signal_when(args: &[&str], ready: &Path, signal: &str) -> std::process::Output {
    let child = command().args(args).stdout(Stdio::null()).stderr(Stdio::piped()).spawn().unwrap();
    let start = std::time::Instant::now();
    while !ready.exists() {
        assert!(start.elapsed().as_secs() < 60, "{} never appeared", ready.display());
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    let kill = Command::new("sh").args(["-c", &format!("kill -{signal} {}", child.id())]).status().unwrap();
    assert!(kill.success());
    child.wait_with_output().unwrap()
}

#[cfg(unix)]
#[test]
fn a_killed_run_keeps_its_states_and_a_new_run_replaces_it() {
    let tmp = tempfile::tempdir().unwrap();
    let scene = variant(tmp.path(), "long.toml", "duration = 0.15", "duration = 1000.0");
    let dir = tmp.path().join("run");
    let args = ["run", path(&scene), "--out", path(&dir), "--backend", "cpu", "--quiet", "--format", "csv"];
    let o = signal_when(&args, &dir.join("state_000002.csv"), "KILL");
    assert!(!o.status.success());
    // SIGKILL leaves no end record: the states written are read back, and said so.
    let run = run_file::read(&dir.join(run_file::FILE_NAME)).unwrap();
    assert!(run.end.is_none() && run.states.len() >= 3, "{:?}", run.end);
    let o = sphview(&["replay", path(&dir)]);
    assert_clean_failure(&o, "or is still being written");
    let png = tmp.path().join("last.png");
    let o = sphview(&["snapshot", path(&dir), "--out", path(&png)]);
    assert!(o.status.success() && png.exists(), "{}", stderr(&o));
    // A new, short run into the folder replaces the killed one, its exports and the
    // temporary a write cut short leaves (one is planted, as the kill may land between
    // writes); a file of the user's stays.
    std::fs::write(dir.join(".sphview-cut.partial"), b"half a state").unwrap();
    std::fs::write(dir.join(".sphview-notes.txt"), b"mine").unwrap();
    let short = tiny_scene(tmp.path());
    let o = sphview(&["run", path(&short), "--out", path(&dir), "--backend", "cpu", "--quiet"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(!dir.join("state_000002.csv").exists(), "the killed run's exports are gone");
    assert_eq!(run_file::read(&dir.join(run_file::FILE_NAME)).unwrap().states.len(), TINY_STATES);
    assert!(stderr(&o).contains("temporaries a killed writer left"), "{}", stderr(&o));
    assert!(dir.join(".sphview-notes.txt").exists());
    std::fs::remove_file(dir.join(".sphview-notes.txt")).unwrap();
    assert_eq!(temporaries(tmp.path()), Vec::<String>::new());
}

#[cfg(unix)]
#[test]
fn interrupted_frames_are_listed_and_a_later_run_removes_them() {
    let tmp = tempfile::tempdir().unwrap();
    let scene = variant(tmp.path(), "long.toml", "duration = 0.15", "duration = 1000.0");
    let frames = tmp.path().join("frames");
    let args = ["pov", path(&scene), "--out", path(&frames), "--quiet"];
    let o = signal_when(&args, &frames.join("frame_000003.pov"), "INT");
    assert!(!o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let manifest = std::fs::read_to_string(frames.join("sphview.manifest")).expect("a manifest");
    for k in 0..=3 {
        assert!(manifest.contains(&format!("frame_{k:06}.pov")), "{manifest}");
    }
    assert_eq!(temporaries(tmp.path()), Vec::<String>::new());
    // A shorter set into the folder removes the interrupted set's extra frames, and
    // keeps a file of the user's.
    std::fs::write(frames.join("notes.txt"), "mine").unwrap();
    let o = sphview(&["pov", path(&tiny_scene(tmp.path())), "--out", path(&frames), "--quiet", "--every", "4"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(!frames.join("frame_000003.pov").exists() && frames.join("notes.txt").exists());
}

// 3. Blow-ups are caught at the step they happen, on both backends.
#[test]
fn a_blow_up_stops_the_run_and_keeps_the_states_before_it() {
    let tmp = tempfile::tempdir().unwrap();
    let scene = stiff_scene(tmp.path());
    let dir = tmp.path().join("run");
    let o = sphview(&["run", path(&scene), "--out", path(&dir), "--backend", "cpu", "--quiet", "--format", "csv"]);
    assert_clean_failure(&o, "stopped by its health check: step 4, t = 0.004000 s: kinetic energy");
    assert!(stderr(&o).contains("over the limit"), "{}", stderr(&o));
    let run = run_file::read(&dir.join(run_file::FILE_NAME)).unwrap();
    assert_eq!((run.states.len(), run.damage.as_deref()), (1, None));
    assert!(matches!(run.end.unwrap().ending, Ending::Stopped(why) if why.contains("particle")));
    assert!(dir.join("state_000000.csv").exists() && !dir.join("state_000001.csv").exists());
    for s in &run.states {
        assert!(s.pos.iter().chain(&s.vel).flatten().all(|x| x.is_finite()));
    }
    let o = sphview(&["replay", path(&dir)]);
    assert_clean_failure(&o, "stopped by its health check");
    assert!(stdout(&o).contains("end        the run was stopped by its health check"), "{}", stdout(&o));
}

#[test]
fn a_scene_f32_cannot_hold_is_warned_of_and_its_nan_run_fails_saying_so() {
    let tmp = tempfile::tempdir().unwrap();
    let heavy = variant(tmp.path(), "heavy.toml", "particle_mass = 2.0", "particle_mass = 1e39");
    let o = sphview(&["check", path(&heavy)]);
    assert!(o.status.success());
    assert!(stdout(&o).contains("warning: particle mass 1.000e39 is out of f32's safe range"), "{}", stdout(&o));
    let o = sphview(&["run", path(&heavy), "--backend", "cpu", "--quiet"]);
    assert_clean_failure(&o, "is not finite (");
    assert!(stderr(&o).contains("warning: particle mass"), "{}", stderr(&o));
    // The summary does not pass the NaN particles off as speed 0.
    assert!(stdout(&o).contains("not finite"), "{}", stdout(&o));

    // A 10 µm box: the kernel constants overflow f32.
    let small = TINY_SCENE
        .replace("1.0, 1.0, 1.0", "1e-5, 1e-5, 1e-5")
        .replace("[0.3, 0.05, 0.3]", "[0.3e-5, 0.05e-5, 0.3e-5]")
        .replace("[0.7, 0.35, 0.7]", "[0.7e-5, 0.35e-5, 0.7e-5]")
        .replace("spacing = 0.05", "spacing = 0.05e-5")
        .replace("h = 0.1", "h = 0.1e-5")
        .replace("corner_radius = 0.05", "corner_radius = 0.05e-5");
    let path_small = tmp.path().join("small.toml");
    std::fs::write(&path_small, small).unwrap();
    let o = sphview(&["check", path(&path_small)]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stdout(&o).contains("out of f32's safe range"), "{}", stdout(&o));
    let o = sphview(&["check", path(&tiny_scene(tmp.path()))]);
    assert!(!stdout(&o).contains("f32's safe range"), "{}", stdout(&o));
}

// 4. Panics.
#[test]
fn an_adapter_name_that_matches_nothing_is_an_error_or_a_cpu_fallback() {
    let tmp = tempfile::tempdir().unwrap();
    let scene = tiny_scene(tmp.path());
    let with_env = |args: &[&str]| command().args(args).env("WGPU_ADAPTER_NAME", "no such adapter").output().unwrap();
    assert_clean_failure(&with_env(&["adapters"]), "WGPU_ADAPTER_NAME=no such adapter names no adapter");
    assert_clean_failure(&with_env(&["verify", path(&scene), "--steps", "2"]), "names no adapter");
    assert_clean_failure(&with_env(&["run", path(&scene), "--backend", "gpu", "--steps", "2"]), "names no adapter");
    let o = with_env(&["run", path(&scene), "--steps", "2", "--quiet"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stderr(&o).contains("note: running on the CPU: WGPU_ADAPTER_NAME"), "{}", stderr(&o));
    assert!(stdout(&o).contains("backend    cpu"), "{}", stdout(&o));
}

#[test]
fn a_huge_log_interval_logs_only_the_end() {
    let tmp = tempfile::tempdir().unwrap();
    let scene = tiny_scene(tmp.path());
    let out = sphview_ok(&["run", path(&scene), "--backend", "cpu", "--quiet", "--log-every", "1e300"]);
    assert_eq!(out.lines().filter(|l| l.starts_with("t ")).count(), 1, "{out}");
    let out = sphview_ok(&["run", path(&scene), "--backend", "cpu", "--quiet", "--log-every", "0.04"]);
    assert_eq!(out.lines().filter(|l| l.starts_with("t ")).count(), 4, "{out}");
}

/// Every subcommand, with its arguments, against a stored run and a scene in `dir`.
fn every_subcommand(dir: &Path) -> Vec<Vec<String>> {
    let scene = path(&dir.join("tiny.toml")).to_string();
    let run = path(&dir.join("run")).to_string();
    let o = |p: &str| path(&dir.join(p)).to_string();
    [
        vec!["--help"],
        vec!["--version"],
        vec!["check", &scene],
        vec!["adapters"],
        vec!["run", &scene, "--backend", "cpu", "--steps", "5", "--quiet"],
        vec!["run", &scene, "--steps", "5", "--quiet", "--out", &o("out-run")],
        vec!["verify", &scene, "--steps", "2"],
        vec!["bench", "--backend", "cpu", "--sizes", "100", "--seconds", "0.01"],
        vec!["replay", &run],
        vec!["pov", &run, "--out", &o("out-pov"), "--quiet", "--every", "4"],
        vec!["render", &run, "--out", &o("out-render"), "--size", "8x6", "--quiet", "--every", "4"],
        vec!["export", &run, "--format", "ply", "--out", &o("out-export")],
        vec!["study", "error", &scene, "--out", &o("out-study"), "--until", "0.01", "--samples", "1", "--knobs", "dt"],
    ]
    .into_iter()
    // verify needs an adapter: without one (and CI unset) it fails before writing.
    .filter(|v| v[0] != "verify" || std::env::var_os("CI").is_some() || sphview::gpu::Context::new().is_ok())
    .map(|v| v.into_iter().map(String::from).collect())
    .collect()
}

fn prepared() -> tempfile::TempDir {
    let tmp = tempfile::tempdir().unwrap();
    let scene = tiny_scene(tmp.path());
    store_run(&scene, &tmp.path().join("run"), &["--backend", "cpu"]);
    tmp
}

#[test]
fn every_subcommand_survives_a_closed_or_full_stdout() {
    let tmp = prepared();
    for args in every_subcommand(tmp.path()) {
        // A pipe whose reader is gone: every write fails with EPIPE.
        let (reader, writer) = std::io::pipe().unwrap();
        drop(reader);
        let o = command().args(&args).stdout(writer).output().unwrap();
        assert!(!stderr(&o).contains("panicked"), "{args:?}: {}", stderr(&o));
        assert_eq!(o.status.code(), Some(141), "{args:?}: {}", stderr(&o));

        #[cfg(target_os = "linux")]
        {
            let full = std::fs::OpenOptions::new().write(true).open("/dev/full").unwrap();
            let o = command().args(&args).stdout(full).output().unwrap();
            assert_clean_failure(&o, "cannot write to stdout: No space left on device");
        }
    }
}

#[test]
fn every_subcommand_survives_bad_environment_variables() {
    let tmp = prepared();
    let bad = [
        ("WGPU_BACKEND", "no-such-backend"),
        ("WGPU_POWER_PREF", "sideways"),
        ("WGPU_ADAPTER_NAME", "\u{1F4A5}"),
        ("RAYON_NUM_THREADS", "many"),
    ];
    for args in every_subcommand(tmp.path()) {
        let o = command().args(&args).envs(bad).output().unwrap();
        let err = stderr(&o);
        assert!(!err.contains("panicked"), "{args:?}: {err}");
        if !o.status.success() {
            assert_eq!(err.lines().filter(|l| l.starts_with("error:")).count(), 1, "{args:?}: {err}");
        }
    }
}

#[test]
fn unwritable_paths_are_one_line_errors() {
    let tmp = prepared();
    let (scene, run) = (tmp.path().join("tiny.toml"), tmp.path().join("run"));
    // A path below a file cannot be created, even by root.
    let blocked = tmp.path().join("tiny.toml/below");
    for args in [
        vec!["run", path(&scene), "--backend", "cpu", "--steps", "5", "--quiet", "--out", path(&blocked)],
        vec!["pov", path(&run), "--out", path(&blocked), "--quiet"],
        vec!["render", path(&run), "--out", path(&blocked), "--quiet"],
        vec!["export", path(&run), "--format", "vtk", "--out", path(&blocked)],
        vec!["render", path(&run), "--out", path(&tmp.path().join("r")), "--quiet", "--video", path(&blocked)],
    ] {
        let o = sphview(&args);
        assert_clean_failure(&o, "error: ");
        assert_eq!(stderr(&o).lines().count(), 1, "{args:?}: {}", stderr(&o));
    }
}

// 5. Crafted run files.

/// A run file header with a consistent checksum.
fn header(scene: &str, dim: u32, particles: u64) -> Vec<u8> {
    let version = env!("CARGO_PKG_VERSION");
    let mut h = b"SPHVRUN\n".to_vec();
    h.extend_from_slice(&run_file::VERSION.to_le_bytes());
    h.extend_from_slice(&dim.to_le_bytes());
    h.extend_from_slice(&particles.to_le_bytes());
    h.extend_from_slice(&(version.len() as u32).to_le_bytes());
    h.extend_from_slice(&(scene.len() as u32).to_le_bytes());
    h.extend_from_slice(version.as_bytes());
    h.extend_from_slice(scene.as_bytes());
    let crc = crc32fast::hash(&h);
    h.extend_from_slice(&crc.to_le_bytes());
    h
}

/// A state record around `payload`.
fn record(payload: &[u8]) -> Vec<u8> {
    let mut r = b"STAT".to_vec();
    r.extend_from_slice(&(payload.len() as u64).to_le_bytes());
    r.extend_from_slice(&crc32fast::hash(payload).to_le_bytes());
    r.extend_from_slice(payload);
    r
}

/// The tiny scene's run file written again from `run`'s states, each state's encoding
/// passed through `edit` (with its index) before it is framed: no end record.
fn rewritten(run: &run_file::Run, mut edit: impl FnMut(usize, &mut Vec<u8>)) -> Vec<u8> {
    let mut bytes = header(TINY_SCENE, 3, 384);
    for (i, s) in run.states.iter().enumerate() {
        let mut payload = Vec::new();
        sphview::io::state_file::write_bin(&mut payload, s).unwrap();
        edit(i, &mut payload);
        bytes.extend_from_slice(&record(&payload));
    }
    bytes
}

#[test]
fn a_header_claiming_billions_of_particles_is_refused_before_allocating() {
    let tmp = tempfile::tempdir().unwrap();
    let file = tmp.path().join("crafted.sphrun");
    let n = 1u64 << 33;
    let mut bytes = header(TINY_SCENE, 3, n);
    let mut head = b"STAT".to_vec();
    head.extend_from_slice(&(40 + 32 * n).to_le_bytes());
    head.extend_from_slice(&0u32.to_le_bytes());
    bytes.extend_from_slice(&head);
    std::fs::write(&file, &bytes).unwrap();
    // Sparse: as long as the header says, without the disk space.
    let f = std::fs::OpenOptions::new().write(true).open(&file).unwrap();
    f.set_len(bytes.len() as u64 + 40 + 32 * n).unwrap();
    drop(f);
    for args in [vec!["replay", path(&file)], vec!["export", path(&file), "--format", "csv"]] {
        assert_clean_failure(&sphview(&args), "claims 8589934592 particles");
    }
    // Within the limit but more than the scene can make: refused by the commands too.
    std::fs::write(&file, header(TINY_SCENE, 3, 1000)).unwrap();
    assert_clean_failure(&sphview(&["replay", path(&file)]), "the header says 1000 particles, its scene makes at most");
}

#[test]
fn a_state_with_time_nan_is_damage_everywhere() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tiny_run(tmp.path(), &["--backend", "cpu"]);
    let file = dir.join(run_file::FILE_NAME);
    let run = run_file::read(&file).unwrap();
    let bytes = rewritten(&run, |i, payload| {
        if i == 2 {
            payload[24..32].copy_from_slice(&f64::NAN.to_le_bytes());
        }
    });
    std::fs::write(&file, &bytes).unwrap();
    let read = run_file::read(&file).unwrap();
    assert_eq!(read.states.len(), 2);
    assert!(read.damage.unwrap().contains("state 2"));
    assert_clean_failure(&sphview(&["replay", path(&dir)]), "time is NaN");
    let o = sphview(&["export", path(&dir), "--format", "vtk"]);
    assert!(o.status.success());
    let series = std::fs::read_to_string(dir.join("vtk/states.vtk.series")).unwrap();
    assert!(!series.contains("NaN") && series.matches("\"name\"").count() == 2, "{series}");
}

// 6. A run cut short; replay's figures over every state.
#[test]
fn a_run_without_its_end_record_is_reported_cut_short() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tiny_run(tmp.path(), &["--backend", "cpu"]);
    let file = dir.join(run_file::FILE_NAME);
    let out = sphview_ok(&["replay", path(&dir)]);
    assert!(out.contains("end        the run ended as planned at t = 0.1500 s (step 150)"), "{out}");
    // Without its end record: what SIGKILL leaves.
    let bytes = std::fs::read(&file).unwrap();
    std::fs::write(&file, &bytes[..bytes.len() - 36]).unwrap();
    let o = sphview(&["replay", path(&dir)]);
    assert_clean_failure(&o, "the run was cut short at t = 0.1260 s");
    // A run another sphview is still writing looks the same; the message says so.
    assert!(stderr(&o).contains("or is still being written"), "{}", stderr(&o));
    assert!(stdout(&o).contains("states     4"));
    let o = sphview(&["export", path(&dir), "--format", "csv"]);
    assert!(o.status.success());
    assert!(stderr(&o).contains("warning: the run was cut short at t = 0.1260 s"), "{}", stderr(&o));
}

#[test]
fn replay_checks_every_state_not_only_the_last() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tiny_run(tmp.path(), &["--backend", "cpu"]);
    let file = dir.join(run_file::FILE_NAME);
    let mut run = run_file::read(&file).unwrap();
    run.states[1].pos[17][1] = f32::NAN;
    let mut bytes = rewritten(&run, |_, _| {});
    let mut w = std::fs::read(&file).unwrap();
    bytes.extend_from_slice(&w.split_off(w.len() - 36));
    std::fs::write(&file, &bytes).unwrap();
    let o = sphview(&["replay", path(&dir)]);
    assert_clean_failure(&o, "state 1 fails the health check: step 42, t = 0.042000 s: particle 17 is not finite");
    assert!(stdout(&o).contains("non-finite 1 (most in one state)"), "{}", stdout(&o));
    // pov does not draw it.
    let o = sphview(&["pov", path(&dir), "--out", path(&tmp.path().join("pov")), "--quiet"]);
    assert!(o.status.success());
    assert!(stderr(&o).contains("state 1 fails the health check"), "{}", stderr(&o));
    assert!(!tmp.path().join("pov/frame_000001.pov").exists());
}

// 7. Smaller.
#[test]
fn check_predicts_the_states_run_stores() {
    let tmp = tempfile::tempdir().unwrap();
    // 0.126 s = 3 × 42 steps: the old estimate (⌊0.126 · 24⌋ + 1) said 4.
    for (name, duration) in [("a.toml", "0.15"), ("b.toml", "0.126"), ("c.toml", "0.125")] {
        let scene = variant(tmp.path(), name, "duration = 0.15", &format!("duration = {duration}"));
        let check = sphview_ok(&["check", path(&scene)]);
        let predicted: usize = check
            .lines()
            .find_map(|l| l.strip_prefix("duration")?.split(", ").nth(2)?.split(' ').next()?.parse().ok())
            .unwrap_or_else(|| panic!("{check}"));
        let dir = tmp.path().join(name).with_extension("run");
        store_run(&scene, &dir, &["--backend", "cpu"]);
        assert_eq!(run_file::read(&dir.join(run_file::FILE_NAME)).unwrap().states.len(), predicted, "{check}");
    }
}

#[test]
fn frames_play_at_the_stored_states_own_rate() {
    let tmp = prepared();
    let out = sphview_ok(&["pov", path(&tmp.path().join("run")), "--out", path(&tmp.path().join("pov")), "--quiet"]);
    // 42 steps of 1 ms between states: 23.809524 per s, not the scene's 24.
    assert!(out.contains("(4 new or changed, 23.809524 fps)"), "{out}");
    assert_eq!(sphview::io::render::frame_rate_arg(1.0 / (42.0 * 0.001)), "500/21");
    assert_eq!(sphview::io::render::frame_rate_arg(24.0), "24/1");
    assert_eq!(sphview::io::render::frame_rate_arg(12.5), "25/2");
}

#[test]
fn an_f64_run_replays_with_no_particle_outside() {
    let tmp = tempfile::tempdir().unwrap();
    // A coarse dam break: its front reaches the wall at x = 1.6, where f32's spacing is
    // 1.2e-7 m, and before the fix a replay of it counted a particle outside.
    let text = SceneToml::new(2)
        .set("duration", 2.0)
        .set("dt", 0.0004)
        .set("container.max", [1.6, 1.0])
        .set("container.corner_radius", 0.01)
        .set("fluid.spacing", 0.04)
        .set("fluid.rest_density", 1000.0)
        .block(&[0.0, 0.0], &[0.5, 0.6])
        .set("sph.h", 0.08)
        .set("sph.eos", Raw("{ kind = \"tait\", b = 32143.0, gamma = 7.0 }".to_string()))
        .set("sph.viscosity", laplacian(0.9))
        .set("timeline.gravity", [[0.0, 9.81]])
        .text();
    let dam = write_scene(tmp.path(), "dam.toml", &text);
    let dir = tmp.path().join("dam");
    // Coarse (h = 2 spacings), it gains energy at the wall: the energy rule would stop it.
    store_run(&dam, &dir, &["--backend", "cpu", "--precision", "f64", "--allow-unphysical"]);
    let out = sphview_ok(&["replay", path(&dir)]);
    assert!(out.contains("states     48, up to t = 1.9740 s"), "{out}");
    assert!(out.contains("outside container 0, non-finite 0"), "{out}");

    let dir = tiny_run(tmp.path(), &["--backend", "cpu", "--precision", "f64"]);

    // A position rounded to f32 just past the wall is inside within f32's rounding; a
    // real escape is not.
    let tiny = Scene::parse(TINY_SCENE, "tiny").unwrap();
    let params = Params::new(&tiny);
    let mut s = run_file::read(&dir.join(run_file::FILE_NAME)).unwrap().states[0].clone();
    let health = Health::new(&params, s.len());
    s.pos[0] = [0.5, 1.0 + 0.5 * f32_rounding(&params) as f32, 0.5];
    assert_eq!(health.check(&Summary::of_state(&params, &s)), Ok(()));
    s.pos[0][1] = 1.001;
    assert!(health.check(&Summary::of_state(&params, &s)).unwrap_err().to_string().contains("particle 0 is outside"));
}

#[test]
fn check_says_what_wall_stiffness_does() {
    let tmp = tempfile::tempdir().unwrap();
    let out = sphview_ok(&["check", path(&tiny_scene(tmp.path()))]);
    assert!(out.contains("K = 500000 sets only the contact time"), "{out}");
}

#[test]
fn view_refuses_zero_frames() {
    // Zero frames used to open the window and draw one anyway.
    let o = sphview(&["view", "--exit-after-frames", "0"]);
    assert_clean_failure(&o, "--exit-after-frames");
    assert!(stderr(&o).contains("≥ 1"), "the range is named: {}", stderr(&o));
}

#[test]
fn view_of_a_stored_run_refuses_particles() {
    // --particles scales a scene; a stored run's count used to be kept without a word.
    let tmp = tempfile::tempdir().unwrap();
    let dir = tiny_run(tmp.path(), &["--backend", "cpu"]);
    let o = sphview(&["view", dir.to_str().unwrap(), "--particles", "5"]);
    assert_clean_failure(&o, "--particles");
}

/// The viewer simulates a DFSPH scene on the GPU: its time is the GPU clock's, read a
/// frame late with the health log, so it moves on though no step reads anything back.
#[test]
fn the_viewer_simulates_a_dfsph_scene() {
    let scene = crate::support::scenes::shipped_dir().join("experimental/validation-dam-break-2d-dfsph.toml");
    let tmp = tempfile::tempdir().unwrap();
    let png = tmp.path().join("v.png");
    let o = sphview(&[
        "view",
        scene.to_str().unwrap(),
        "--exit-after-frames",
        "30",
        "--headless-out",
        png.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let out = stdout(&o);
    let t: f64 = out.split("(t = ").nth(1).and_then(|s| s.split(' ').next()).and_then(|s| s.parse().ok()).expect(&out);
    assert!(t > 0.0, "the clock stood still: {out}");
    assert!(png.exists());
}
