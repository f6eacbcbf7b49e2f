//! Every input bounded, as a rule (issue 20, item 2): each number on the command line
//! is finite and in its range, or a one-line usage error; each scene array has the
//! arity its field documents; every derived size is checked against a stated limit
//! before the work starts.

use crate::support::cli::*;
use clap::{CommandFactory, Parser};
use sphview::scene::{MAX_PARTICLES, Scene, init};
use std::any::TypeId;

/// Options whose value is a number.
fn numeric(a: &clap::Arg) -> bool {
    let t = a.get_value_parser().type_id();
    [TypeId::of::<f64>(), TypeId::of::<f32>(), TypeId::of::<u32>(), TypeId::of::<u64>(), TypeId::of::<usize>()]
        .iter()
        .any(|id| t == *id)
}

/// Every (sub)command with its path of names.
fn commands(cmd: &clap::Command, path: Vec<String>, out: &mut Vec<(Vec<String>, clap::Command)>) {
    for sub in cmd.get_subcommands() {
        let mut p = path.clone();
        p.push(sub.get_name().to_string());
        if sub.has_subcommands() {
            commands(sub, p, out);
        } else {
            out.push((p, sub.clone()));
        }
    }
}

/// The command's required arguments, filled with some value clap accepts.
fn required(cmd: &clap::Command) -> Vec<String> {
    let mut args = Vec::new();
    for a in cmd.get_arguments().filter(|a| a.is_required_set()) {
        let value = a.get_possible_values().first().map_or("x".to_string(), |v| v.get_name().to_string());
        match a.get_long() {
            Some(long) => args.extend([format!("--{long}"), value]),
            None => args.push(value),
        }
    }
    args
}

#[test]
fn no_number_on_the_command_line_may_be_non_finite() {
    let mut all = Vec::new();
    commands(&sphview::cli::Cli::command(), vec!["sphview".into()], &mut all);
    let mut checked = 0;
    for (path, cmd) in &all {
        for a in cmd.get_arguments().filter(|a| numeric(a)) {
            let long = format!("--{}", a.get_long().expect("numbers are options"));
            for bad in ["nan", "NaN", "inf", "-inf", "1e400", "-1e400", "", "1x"] {
                let mut args = path.clone();
                args.extend(required(cmd));
                args.extend([long.clone(), bad.to_string()]);
                let e = sphview::cli::Cli::try_parse_from(&args).expect_err(&format!("{args:?} was accepted"));
                // clap reads "-inf" as an option, not as a number: refused all the same.
                use clap::error::ErrorKind::{UnknownArgument, ValueValidation};
                assert!(matches!(e.kind(), ValueValidation | UnknownArgument), "{args:?}: {e}");
            }
            checked += 1;
        }
    }
    // The count keeps the test honest: the walk found the options.
    assert!(checked >= 30, "only {checked} numeric options found");
}

#[test]
fn a_number_out_of_range_is_one_line_naming_the_option_and_the_range() {
    for (args, wants) in [
        (&["surface", "--cell", "nan"][..], "--cell"),
        (&["surface", "--iso", "1e-30"], "[1e-6, 1)"),
        (&["surface", "--at", "-1"], "a time ≥ 0 s, got -1"),
        (&["snapshot", "--out", "x.png", "--at", "inf"], "--at"),
        (&["run", "--until", "NaN"], "--until"),
        (&["run", "--threads", "0"], "1..=4096"),
        (&["validate", "--until", "0"], "must be > 0"),
        (&["view", "--particles", "0"], "--particles"),
        (&["render", "run", "--antialias", "-0.5"], "[0, 3]"),
        (&["study", "error", "--spacing-factors", "0.5"], "[1, 16]"),
        (&["snapshot"], "--out"),
        (&["run", "--no-such-option"], "--no-such-option"),
    ] {
        let o = sphview(args);
        let err = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
        assert_eq!(err.lines().count(), 1, "{args:?}: {err}");
        assert!(err.starts_with("error: ") && err.contains(wants), "{args:?}: wanted {wants:?} in {err}");
    }
}

/// A 3D scene: a unit box, spacing `spacing`, `h`, and these `[[fluid.block]]`s
/// (`min`, `max` corners as TOML arrays).
fn blocks_scene(size: f64, spacing: f64, h: f64, blocks: &[(&str, &str)]) -> String {
    let mut s = format!(
        "dimension = 3\nduration = 0.1\ndt = 0.001\n[container]\nmin = [0.0, 0.0, 0.0]\nmax = [{size}, {size}, {size}]\n\
         corner_radius = 0.05\n[fluid]\nspacing = {spacing}\nparticle_mass = 1.0\n"
    );
    for (lo, hi) in blocks {
        s += &format!("[[fluid.block]]\nmin = {lo}\nmax = {hi}\n");
    }
    s + &format!("[sph]\nh = {h}\neos = {{ kind = \"linear\", k = 30.0 }}\n")
}

/// Runs sphview with `args`; kills it and fails the test after `secs` seconds.
fn sphview_within(secs: u64, args: &[&str]) -> std::process::Output {
    let mut c = command();
    c.args(args);
    within_secs(c, secs)
}

/// Runs `f` on a thread; fails the test when it takes longer than `secs`.
fn within<T: Send + 'static>(secs: u64, f: impl FnOnce() -> T + Send + 'static) -> T {
    let (tx, rx) = std::sync::mpsc::channel();
    std::thread::spawn(move || tx.send(f()));
    rx.recv_timeout(std::time::Duration::from_secs(secs)).unwrap_or_else(|_| panic!("still working after {secs} s"))
}

#[test]
fn the_lattice_fill_costs_the_shapes_sites_not_their_union_box() {
    // Two blocks of 8³ sites in opposite corners of a 1 km box at 1/8 m spacing: the
    // union's box holds 8000³ = 5e11 sites (hours), the blocks 1024.
    let text = blocks_scene(
        1000.0,
        0.125,
        2.0,
        &[("[1.0, 1.0, 1.0]", "[2.0, 2.0, 2.0]"), ("[998.0, 998.0, 998.0]", "[999.0, 999.0, 999.0]")],
    );
    let (n, points) = within(20, move || {
        let scene = Scene::parse(&text, "far-apart.toml").expect("valid");
        (init::particle_count(&scene), init::lattice_points(&scene))
    });
    assert_eq!(n, 2 * 8 * 8 * 8);
    assert_eq!(points.len(), n);
    // Still the lattice's z, y, x order over the whole scene.
    assert!(points.windows(2).all(|w| [w[0][2], w[0][1], w[0][0]] < [w[1][2], w[1][1], w[1][0]]));
}

#[test]
fn overlapping_shapes_are_counted_once_against_the_particle_limit() {
    // Two copies of a block of 297³ ≈ 26.2 M sites: 52.4 M counted twice, over the
    // limit of 50 M; one block's particles counted once.
    let block = ("[0.1, 0.1, 0.1]", "[0.9, 0.9, 0.9]");
    let twice = blocks_scene(1.0, 0.0027, 0.006, &[block, block]);
    let once = Scene::parse(&blocks_scene(1.0, 0.0027, 0.006, &[block]), "once.toml").expect("valid");
    let n = init::particle_count(&once) as u64;
    assert!(2 * n > MAX_PARTICLES && n < MAX_PARTICLES, "{n}");
    let twice = Scene::parse(&twice, "twice.toml").unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(init::particle_count(&twice) as u64, n);
}

#[test]
fn counting_the_particles_allocates_nothing_in_proportion_to_them() {
    // 1.3 M particles: filling them would allocate 40 MB.
    let text = blocks_scene(1.0, 0.0084, 0.02, &[("[0.05, 0.05, 0.05]", "[0.95, 0.95, 0.95]")]);
    let ((scene, n), largest) = crate::fuzz::largest_allocation(|| {
        let scene = Scene::parse(&text, "big.toml").expect("valid");
        let n = init::particle_count(&scene);
        (scene, n)
    });
    assert!(n > 1_000_000, "{n}");
    assert!(largest < 1 << 16, "largest allocation {largest} bytes for {n} particles");
    // `check` prints the same count.
    let tmp = tempfile::tempdir().unwrap();
    let out = sphview_ok(&["check", path(&write_scene(tmp.path(), "big.toml", &text))]);
    assert!(out.contains(&format!("particles      {n}\n")), "{out}");
    drop(scene);
}

#[test]
fn the_nearest_item_search_is_bounded_far_from_every_item() {
    use sphview::surface::reference::Buckets;
    // Two points in cells of 1 mm, asked from 10 m away: rings of up to 4096 cells
    // cost Σ (2r + 1)³ ≈ 3e14 lookups; the search looks at the items instead.
    let buckets = Buckets::of_points(1e-3, &[[0.0; 3], [1e-3, 0.0, 0.0]]);
    let far = [10.0, 0.0, 0.0];
    let d = |q: [f64; 3]| move |i: u32| (q[0] - 1e-3 * f64::from(i)).hypot(q[1]).hypot(q[2]);
    let (i, dist) = within(20, move || buckets.nearest(far, 1 << 12, d(far)).expect("an item"));
    assert_eq!(i, 1);
    assert!((dist - (10.0 - 1e-3)).abs() < 1e-12, "{dist}");
}

#[test]
fn the_surface_reference_grid_is_refused_over_its_limit() {
    let tmp = tempfile::tempdir().unwrap();
    let scene = tiny_scene(tmp.path());
    // A cube side of support/10⁴: (0.6 m / 10 µm)³ = 2e14 grid points; refused before
    // the 10⁶ steps to t = 1000 s are simulated.
    let o = sphview_within(60, &["surface", path(&scene), "--devices", "cpu", "--cell", "1e-4", "--at", "1000"]);
    assert_clean_failure(&o, "over the limit of 33554432");
    assert_eq!(stderr(&o).lines().count(), 1, "{}", stderr(&o));
}

#[test]
fn simulated_steps_are_refused_over_their_limit_before_any_step() {
    let tmp = tempfile::tempdir().unwrap();
    let run = tiny_run(tmp.path(), &["--backend", "cpu"]);
    let file = run.join(sphview::io::run_file::FILE_NAME);
    let before = std::fs::read(&file).unwrap();
    let scene = tmp.path().join("tiny.toml");
    for args in [
        vec!["run", path(&scene), "--backend", "cpu", "--until", "1e6", "--out", path(&run)],
        vec!["run", path(&scene), "--backend", "cpu", "--steps", "1000000000", "--out", path(&run)],
    ] {
        let o = sphview_within(60, &args);
        assert_clean_failure(&o, "1e9 steps of dt = 0.001 s, over the limit of 100000000 steps");
    }
    assert_eq!(std::fs::read(&file).unwrap(), before, "the earlier run was replaced");
    // A scene's own duration is bounded the same way, naming the field.
    let long = write_scene(tmp.path(), "long.toml", &TINY_SCENE.replace("duration = 0.15", "duration = 1e300"));
    for args in [vec!["check", path(&long)], vec!["surface", path(&long), "--at", "1e6", "--devices", "cpu"]] {
        let o = sphview_within(60, &args);
        assert_clean_failure(&o, "long.toml:4: duration: 1e300 s is 1e303 steps of dt, over the limit of 100000000");
    }
}

#[test]
fn check_runs_in_little_memory_whatever_the_scene_sizes() {
    // A grid of 500³ = 1.25e8 cells (the limit is 2²⁷ ≈ 1.34e8): building it took
    // 500 MB for `check` to print its shape. Under a 400 MB address-space limit.
    let tmp = tempfile::tempdir().unwrap();
    let text = blocks_scene(1000.0, 0.125, 2.0, &[("[1.0, 1.0, 1.0]", "[2.0, 2.0, 2.0]")]);
    let scene = write_scene(tmp.path(), "wide.toml", &text);
    let o = std::process::Command::new("sh")
        .arg("-c")
        .arg("ulimit -v 400000 && exec \"$0\" check \"$1\"")
        .arg(env!("CARGO_BIN_EXE_sphview"))
        .arg(&scene)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}{}", stdout(&o), stderr(&o));
    assert!(stdout(&o).contains("grid           500 × 500 × 500 = 125000000 cells"), "{}", stdout(&o));
}

#[test]
fn a_study_stops_when_its_reader_goes_away() {
    // `sphview study stability | head -1`: the header line is read, then the pipe
    // closes; the first case's row fails to write and the study stops there (the whole
    // matrix is about 50 cases of seconds each, DFSPH's included), exiting as a process killed by SIGPIPE.
    use std::io::BufRead;
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("study");
    let mut child = command()
        .args(["study", "stability", "--out", path(&out)])
        .stdout(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let mut first = String::new();
    std::io::BufReader::new(child.stdout.take().unwrap()).read_line(&mut first).unwrap();
    assert!(first.contains("cases"), "{first}");
    let start = std::time::Instant::now();
    let status = loop {
        if let Some(s) = child.try_wait().unwrap() {
            break s;
        }
        if start.elapsed().as_secs() > 30 {
            let _ = child.kill();
            let _ = child.wait();
            panic!("the study went on after its reader left");
        }
        std::thread::sleep(std::time::Duration::from_millis(50));
    };
    assert_eq!(status.code(), Some(141));
    assert!(!out.join("stability.csv").exists(), "a stopped study is not written as done");
}
