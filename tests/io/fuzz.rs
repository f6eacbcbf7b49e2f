//! Property tests with a bounded number of cases (seconds in CI): the scene parser and
//! validation, the program on damaged scenes, and the run-file reader, on damaged
//! input. Each case must give a clear error or a valid result: never a panic, never a
//! hang, for the reader never an allocation larger than the file (a counting allocator
//! records the largest one), and for the program never more address space than a base
//! and a stated multiple of the scene's particles and grid cells (`ulimit -v`).

use crate::support::scenes::{SceneToml, linear};
use proptest::prelude::*;
use sphview::io::run_file::{self, Ending, RunEnd, RunWriter};
use sphview::scene::{MAX_PARTICLES, Scene};
use sphview::sim::params::Params;
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::time::{Duration, Instant};

/// Records, per thread, the largest allocation asked for.
struct Counting;

thread_local! {
    static LARGEST: Cell<usize> = const { Cell::new(0) };
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        let _ = LARGEST.try_with(|m| m.set(m.get().max(layout.size())));
        // SAFETY: forwarded unchanged to the system allocator.
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: `ptr` came from `alloc` above, i.e. from the system allocator.
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        let _ = LARGEST.try_with(|m| m.set(m.get().max(new_size)));
        // SAFETY: as for `dealloc`.
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static ALLOC: Counting = Counting;

/// Runs `f`, returning its result and the largest allocation it made on this thread.
pub(crate) fn largest_allocation<T>(f: impl FnOnce() -> T) -> (T, usize) {
    LARGEST.with(|m| m.set(0));
    let out = f();
    (out, LARGEST.with(|m| m.get()))
}

// ---- scenes ----

/// Every value path of the tiny scene (keys, and array indices as numbers).
fn paths(v: &toml::Value, prefix: Vec<String>, out: &mut Vec<Vec<String>>) {
    match v {
        toml::Value::Table(t) => {
            for (k, x) in t {
                let mut p = prefix.clone();
                p.push(k.clone());
                out.push(p.clone());
                paths(x, p, out);
            }
        }
        toml::Value::Array(a) => {
            for (i, x) in a.iter().enumerate() {
                let mut p = prefix.clone();
                p.push(i.to_string());
                out.push(p.clone());
                paths(x, p, out);
            }
        }
        _ => {}
    }
}

/// The value at `path`, if an earlier edit has not replaced what held it.
fn at<'a>(v: &'a mut toml::Value, path: &[String]) -> Option<&'a mut toml::Value> {
    path.iter().try_fold(v, |v, k| match v {
        toml::Value::Table(t) => t.get_mut(k),
        toml::Value::Array(a) => k.parse::<usize>().ok().and_then(|i| a.get_mut(i)),
        _ => None,
    })
}

/// Bad values of every kind: wrong types, non-finite, huge, tiny, wrong arity.
fn bad_value() -> impl Strategy<Value = toml::Value> {
    use toml::Value as V;
    let float = prop_oneof![
        Just(f64::NAN),
        Just(f64::INFINITY),
        Just(f64::NEG_INFINITY),
        Just(1e300),
        Just(-1e300),
        Just(1e-300),
        Just(0.0),
        Just(-0.0),
        Just(-1.0),
        Just(1e30),
        Just(1e-30),
        -10.0..10.0f64,
    ];
    let leaf = prop_oneof![
        float.clone().prop_map(V::Float),
        prop_oneof![Just(i64::MIN), Just(i64::MAX), Just(0i64), Just(-1i64), Just(3i64), Just(4i64)]
            .prop_map(V::Integer),
        any::<bool>().prop_map(V::Boolean),
        prop_oneof![Just(""), Just("off"), Just("linear"), Just("tait"), Just("bspline"), Just("\u{0}x")]
            .prop_map(|s| V::String(s.to_string())),
    ];
    prop_oneof![
        4 => leaf.clone(),
        2 => proptest::collection::vec(float.clone().prop_map(V::Float), 0..6).prop_map(V::Array),
        1 => proptest::collection::vec(leaf.clone(), 0..4).prop_map(V::Array),
        1 => proptest::collection::vec(proptest::collection::vec(float.prop_map(V::Float), 0..3).prop_map(V::Array), 0..4)
            .prop_map(V::Array),
        1 => leaf.prop_map(|x| {
            let mut t = toml::map::Map::new();
            t.insert("kind".into(), x);
            V::Table(t)
        }),
    ]
}

/// A valid scene that sets every field of the format (both shapes, both tables of the
/// timeline), so that every field gets damaged.
const EVERY_FIELD: &str = r#"
title = "every field"
dimension = 3
duration = 0.05
dt = 0.001
output_rate = 24.0
v_max = 10.0
[container]
min = [0.0, 0.0, 0.0]
max = [1.0, 1.0, 1.0]
corner_radius = 0.05
[fluid]
spacing = 0.05
jitter = 0.1
seed = 3
particle_mass = 0.1
rest_density = 1000.0
[[fluid.ball]]
centre = [0.5, 0.7, 0.5]
radius = 0.1
[[fluid.block]]
min = [0.3, 0.05, 0.3]
max = [0.5, 0.25, 0.5]
[sph]
h = 0.1
kernel = "muller"
eos = { kind = "tait", b = 1000.0, gamma = 7.0 }
negative_pressure = "clamp"
viscosity = { kind = "monaghan", alpha = 0.1, beta = 0.0, eta2 = 0.01 }
[wall]
stiffness = 500000.0
damping_ratio = 0.2
[timeline]
gravity = [[0.0, 9.81], [0.02, 0.0]]
box_angle = [[0.0, 0.0], [0.05, 30.0]]
[[timeline.central_force]]
start = 0.01
end = 0.03
force = 0.5
radius = 0.5
centre = [0.5, 0.5, 0.5]
friction = 0.01
"#;

/// The every-field scene with up to three values replaced and maybe an unknown key.
fn mutated_scene() -> impl Strategy<Value = String> {
    let base: toml::Value = toml::from_str(EVERY_FIELD).expect("the scene is TOML");
    let mut all = Vec::new();
    paths(&base, Vec::new(), &mut all);
    let n = all.len();
    (proptest::collection::vec((0..n, bad_value()), 1..4), any::<bool>()).prop_map(move |(edits, extra)| {
        let mut v = base.clone();
        for (i, value) in edits {
            if let Some(slot) = at(&mut v, &all[i]) {
                *slot = value;
            }
        }
        if extra && let toml::Value::Table(t) = &mut v {
            t.insert("surprise".into(), toml::Value::Integer(1));
        }
        toml::to_string(&v).unwrap_or_default()
    })
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 400, failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn a_damaged_scene_is_a_clear_error_or_a_valid_scene(text in mutated_scene()) {
        let start = Instant::now();
        match Scene::parse(&text, "fuzz.toml") {
            Err(e) => {
                let msg = e.to_string();
                prop_assert!(msg.starts_with("fuzz.toml"), "{msg}");
                prop_assert_eq!(msg.lines().count(), 1, "{}", msg);
            }
            Ok(scene) => {
                // A valid scene resolves to finite, positive parameters.
                let p = Params::new(&scene);
                for (what, x) in [("dt", p.dt), ("h", p.h), ("mass", p.mass), ("rho0", p.rest_density), ("c0", p.speed_of_sound)] {
                    prop_assert!(x.is_finite() && x > 0.0, "{} = {} in\n{}", what, x, text);
                }
                prop_assert!(sphview::scene::init::lattice_bound(&scene) > 0);
            }
        }
        prop_assert!(start.elapsed() < Duration::from_secs(5), "slow case:\n{}", text);
    }
}

/// The every-field scene with up to three of its numbers scaled (most stay valid, with
/// extreme sizes: a finer lattice, a larger box, a longer support).
fn scaled_scene() -> impl Strategy<Value = String> {
    let base: toml::Value = toml::from_str(EVERY_FIELD).expect("the scene is TOML");
    let mut all = Vec::new();
    paths(&base, Vec::new(), &mut all);
    let mut probe = base.clone();
    all.retain(|p| matches!(at(&mut probe, p), Some(toml::Value::Float(_))));
    let n = all.len();
    let factor = prop_oneof![Just(1e-3), Just(0.1), Just(0.3), Just(0.5), Just(2.0), Just(4.0), Just(10.0), Just(1e3)];
    proptest::collection::vec((0..n, factor), 1..4).prop_map(move |edits| {
        let mut v = base.clone();
        for (i, f) in edits {
            if let Some(toml::Value::Float(x)) = at(&mut v, &all[i]) {
                *x *= f;
            }
        }
        toml::to_string(&v).unwrap_or_default()
    })
}

/// The address space a command may use, KiB: a base (the program, its threads and
/// their allocator arenas, two at most) and a stated multiple of the scene's declared
/// sizes, its particles and its grid cells (as `check` reports them).
const BASE_KIB: u64 = 512 * 1024;
const KIB_PER_PARTICLE: u64 = 4;
const BYTES_PER_CELL: u64 = 16;
/// A run is tried only on scenes this small (the time bound is for a few steps).
const RUN_PARTICLES: u64 = 20_000;
const RUN_CELLS: u64 = 1 << 22;

/// `sphview args` under an address-space limit of `kib`, in 60 s at most.
fn limited(kib: u64, args: &[&str]) -> std::process::Output {
    limited_in(&std::env::temp_dir(), kib, args)
}

/// [`limited`] in the folder `cwd`.
fn limited_in(cwd: &std::path::Path, kib: u64, args: &[&str]) -> std::process::Output {
    let mut c = std::process::Command::new("sh");
    c.current_dir(cwd);
    c.args(["-c", &format!("ulimit -v {kib} && exec \"$0\" \"$@\""), env!("CARGO_BIN_EXE_sphview")])
        .args(args)
        .env("MALLOC_ARENA_MAX", "2")
        .env("NODEVICE_SELECT", "1");
    crate::support::cli::within_secs(c, 60)
}

/// A failure is one of the program's own: a clear message and exit status 1 or 2, no
/// panic, no abort, no signal.
fn clean(o: &std::process::Output, what: &str) -> Result<(), TestCaseError> {
    let err = String::from_utf8_lossy(&o.stderr);
    prop_assert!(!err.contains("panicked") && !err.contains("memory allocation"), "{what}: {err}");
    prop_assert!(matches!(o.status.code(), Some(0..=2)), "{what}: {:?}\n{err}", o.status);
    Ok(())
}

/// A number after `key` on the line of `out` that starts with `line`.
fn reported(out: &str, line: &str, key: &str) -> Option<u64> {
    let l = out.lines().find(|l| l.starts_with(line))?;
    l.split(key).nth(1)?.split_whitespace().next()?.parse().ok()
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 48, failure_persistence: None, ..ProptestConfig::default() })]

    /// A damaged scene through the program: `check` in the base address space, then a
    /// few steps of `run` within the base and its declared sizes; each ends cleanly,
    /// in time (60 s), within its address space.
    #[test]
    fn a_damaged_scene_runs_or_fails_cleanly_within_its_address_space(
        text in prop_oneof![1 => mutated_scene(), 3 => scaled_scene()],
    ) {
        let dir = tempfile::tempdir().unwrap();
        let scene = dir.path().join("fuzz.toml");
        std::fs::write(&scene, &text).unwrap();
        let scene = scene.to_str().unwrap();
        let o = limited(BASE_KIB, &["check", scene]);
        clean(&o, &format!("check of\n{text}"))?;
        if !o.status.success() {
            return Ok(());
        }
        let out = String::from_utf8_lossy(&o.stdout);
        let particles = reported(&out, "particles", "particles").unwrap_or(0);
        let cells = reported(&out, "grid", "= ").expect("check reports the grid");
        if particles > RUN_PARTICLES || cells > RUN_CELLS {
            return Ok(());
        }
        let kib = BASE_KIB + KIB_PER_PARTICLE * particles + BYTES_PER_CELL * cells / 1024;
        let o = limited(kib, &["run", scene, "--backend", "cpu", "--steps", "5", "--quiet"]);
        clean(&o, &format!("run ({particles} particles, {cells} cells, {kib} KiB) of\n{text}"))?;
    }
}

#[test]
fn the_address_space_limit_binds() {
    // The test's limit binds: the tiny scene runs within it, and not within a tenth.
    let dir = tempfile::tempdir().unwrap();
    let scene = crate::support::cli::tiny_scene(dir.path());
    let args = ["run", scene.to_str().unwrap(), "--backend", "cpu", "--steps", "5", "--quiet"];
    assert!(limited(BASE_KIB, &args).status.success());
    assert!(!limited(BASE_KIB / 40, &args).status.success());
}

// ---- run files ----

/// A small valid 2D run file (16 particles, three states and an end record).
fn good_run() -> Vec<u8> {
    let toml = SceneToml::new(2)
        .set("duration", 0.05)
        .set("dt", 0.001)
        .set("fluid.spacing", 0.1)
        .set("fluid.particle_mass", 1.0)
        .block(&[0.2, 0.2], &[0.5, 0.5])
        .set("sph.h", 0.2)
        .set("sph.eos", linear(100.0));
    let scene_text = &toml.text();
    let scene = toml.scene("fuzz run");
    let params = Params::new(&scene);
    let points = sphview::scene::init::lattice_points(&scene);
    let mut solver = sphview::sim::cpu::CpuSolver::<f32>::new(params, &points);
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("run.sphrun");
    let mut w = RunWriter::create(&path, scene_text, 2, points.len()).unwrap();
    for _ in 0..3 {
        w.append(&solver.state()).unwrap();
        for _ in 0..10 {
            solver.step();
        }
    }
    w.finish(&RunEnd { ending: Ending::Planned, time: solver.time, step: solver.step }).unwrap();
    std::fs::read(&path).unwrap()
}

/// How the reader is fed damage.
#[derive(Clone, Debug)]
enum Damage {
    Truncate(usize),
    Flip(Vec<(usize, u8)>),
    /// Overwrite the header's particle count, dimension or text lengths with `value`
    /// and recompute the header checksum, so only the claim is wrong.
    Claim {
        field: usize,
        value: u64,
    },
    /// Overwrite eight bytes at an offset with `value` (record lengths, tags, times).
    Word {
        at: usize,
        value: u64,
    },
}

fn damage(len: usize) -> impl Strategy<Value = Damage> {
    let big = prop_oneof![
        Just(0u64),
        Just(1u64),
        Just(u64::MAX),
        Just(1u64 << 33),
        Just(MAX_PARTICLES),
        Just(MAX_PARTICLES + 1),
        Just(u32::MAX as u64),
        any::<u64>(),
        0..100u64,
    ];
    prop_oneof![
        (0..len).prop_map(Damage::Truncate),
        proptest::collection::vec((0..len, 1..=255u8), 1..8).prop_map(Damage::Flip),
        (0..4usize, big.clone()).prop_map(|(field, value)| Damage::Claim { field, value }),
        (0..len, big).prop_map(|(at, value)| Damage::Word { at, value }),
    ]
}

fn apply(good: &[u8], d: &Damage) -> Vec<u8> {
    let mut b = good.to_vec();
    match d {
        Damage::Truncate(n) => b.truncate(*n),
        Damage::Flip(flips) => flips.iter().for_each(|&(i, x)| b[i] ^= x),
        Damage::Claim { field, value } => {
            let a = u32::from_le_bytes(b[24..28].try_into().unwrap()) as usize;
            let s = u32::from_le_bytes(b[28..32].try_into().unwrap()) as usize;
            let crc_at = 32 + a + s;
            match field {
                0 => b[16..24].copy_from_slice(&value.to_le_bytes()),
                1 => b[12..16].copy_from_slice(&(*value as u32).to_le_bytes()),
                2 => b[24..28].copy_from_slice(&(*value as u32).to_le_bytes()),
                _ => b[28..32].copy_from_slice(&(*value as u32).to_le_bytes()),
            }
            let crc = crc32fast::hash(&b[..crc_at]);
            b[crc_at..crc_at + 4].copy_from_slice(&crc.to_le_bytes());
        }
        Damage::Word { at, value } => {
            let end = (*at + 8).min(b.len());
            b[*at..end].copy_from_slice(&value.to_le_bytes()[..end - at]);
        }
    }
    b
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 300, failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn a_damaged_run_file_is_a_clear_error_or_its_intact_states(d in damage(good_run().len())) {
        let good = good_run();
        let bytes = apply(&good, &d);
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("run.sphrun");
        std::fs::write(&path, &bytes).unwrap();
        let start = Instant::now();
        let (result, largest) = largest_allocation(|| run_file::read(&path));
        prop_assert!(start.elapsed() < Duration::from_secs(5), "{:?} hangs", d);
        // BufReader's 8 KiB buffer and the like aside, nothing is larger than the file.
        prop_assert!(largest <= bytes.len() + 16 * 1024, "{:?}: an allocation of {} bytes for a file of {}", d, largest, bytes.len());
        match result {
            Err(e) => {
                let msg = format!("{e:#}");
                prop_assert!(msg.contains("run.sphrun") && msg.lines().count() == 1, "{}", msg);
            }
            Ok(run) => {
                for s in &run.states {
                    prop_assert_eq!(s.len() as u64, run.header.particles);
                    prop_assert!(s.time.is_finite() && s.time >= 0.0);
                }
                if let Some(msg) = &run.damage {
                    prop_assert!(msg.contains("state ") && msg.lines().count() == 1, "{}", msg);
                }
                // An end record is there only when nothing after it was lost.
                prop_assert!(run.end.is_none() || run.damage.is_none());
            }
        }
    }
}

#[test]
fn the_every_field_scene_is_valid() {
    Scene::parse(EVERY_FIELD, "every field").unwrap();
}

#[test]
fn the_undamaged_run_file_reads_whole() {
    let good = good_run();
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("run.sphrun");
    std::fs::write(&path, &good).unwrap();
    let (run, largest) = largest_allocation(|| run_file::read(&path).unwrap());
    assert_eq!((run.states.len(), run.damage), (3, None));
    // The counter sees the reader's allocations: a state's payload at least.
    assert!(largest >= 40 + 32 * run.states[0].len(), "{largest}");
    assert_eq!(run.end.map(|e| e.ending), Some(Ending::Planned));
}

/// Every subcommand with each of its long options, from clap's own description.
fn vocabulary() -> Vec<(String, Vec<String>)> {
    use clap::CommandFactory;
    sphview::cli::Cli::command()
        .get_subcommands()
        .map(|c| {
            let longs = c.get_arguments().filter_map(|a| a.get_long().map(|l| format!("--{l}"))).collect();
            (c.get_name().to_string(), longs)
        })
        .collect()
}

/// Values a hostile user might give any option.
const NASTY: &[&str] = &[
    "nan",
    "NaN",
    "inf",
    "-inf",
    "1e400",
    "-1e400",
    "-1",
    "0",
    "-0",
    "1e-30",
    "1e-320",
    "",
    "1x",
    "0x10",
    "99999999999999999999999",
    "0.5",
    "3",
    "1,2",
    "1e308",
    "/dev/null",
    "/",
    "💥",
    "--",
    "-",
    "true",
];

proptest! {
    #![proptest_config(ProptestConfig { cases: 300, failure_persistence: None, ..ProptestConfig::default() })]

    /// Random command lines built from the real subcommands, options and hostile values
    /// are parsed to a result or a usage error; none panics (a value parser's panic
    /// would surface here) and every error renders.
    #[test]
    fn random_command_lines_never_panic(
        pick in any::<prop::sample::Index>(),
        opts in prop::collection::vec((any::<prop::sample::Index>(), any::<prop::sample::Index>()), 0..6),
        positional in prop::option::of(any::<prop::sample::Index>()),
    ) {
        use clap::Parser;
        let words = vocabulary();
        let (name, longs) = &words[pick.index(words.len())];
        let mut argv = vec!["sphview".to_string(), name.clone()];
        if let Some(p) = positional {
            argv.push(NASTY[p.index(NASTY.len())].to_string());
        }
        for (o, v) in &opts {
            if !longs.is_empty() {
                argv.push(longs[o.index(longs.len())].clone());
            }
            argv.push(NASTY[v.index(NASTY.len())].to_string());
        }
        let started = Instant::now();
        if let Err(e) = sphview::cli::Cli::try_parse_from(&argv) {
            prop_assert!(!e.render().to_string().is_empty(), "{argv:?}");
        }
        prop_assert!(started.elapsed() < Duration::from_secs(2), "{argv:?} took {:?}", started.elapsed());
    }
}

/// The subcommands a random command line is run with, to a tiny scene or run: those
/// whose work the tiny input keeps to seconds (the viewer, studies, benchmarks and
/// validations run for minutes by design; `render` needs POV-Ray).
const RUNNABLE: &[&str] = &["check", "run", "snapshot", "surface", "pov", "export", "replay", "verify"];

proptest! {
    #![proptest_config(ProptestConfig { cases: 32, failure_persistence: None, ..ProptestConfig::default() })]

    /// Random command lines of the real options and hostile values, run on the tiny
    /// scene (or its stored run) in a scratch folder: each ends cleanly (exit 0, 1 or
    /// 2, no panic) in 60 s within the base address space and the tiny scene's sizes.
    #[test]
    fn random_command_lines_run_cleanly_within_their_address_space(
        pick in any::<prop::sample::Index>(),
        stored in any::<bool>(),
        opts in prop::collection::vec((any::<prop::sample::Index>(), any::<prop::sample::Index>()), 0..4),
    ) {
        let words: Vec<_> = vocabulary().into_iter().filter(|(n, _)| RUNNABLE.contains(&n.as_str())).collect();
        let (name, longs) = &words[pick.index(words.len())];
        let dir = tempfile::tempdir().unwrap();
        let scene = crate::support::cli::tiny_scene(dir.path());
        let input = if stored && name != "check" {
            let run = dir.path().join("run");
            let o = limited(BASE_KIB, &["run", scene.to_str().unwrap(), "--out", run.to_str().unwrap(), "--backend", "cpu", "--quiet"]);
            prop_assert!(o.status.success());
            run
        } else {
            scene
        };
        let mut argv = vec![name.clone(), input.to_str().unwrap().to_string()];
        for (o, v) in &opts {
            if !longs.is_empty() {
                argv.push(longs[o.index(longs.len())].clone());
            }
            argv.push(NASTY[v.index(NASTY.len())].to_string());
        }
        // Outputs a value names (a relative path, "-") land in the scratch folder.
        let args: Vec<&str> = argv.iter().map(String::as_str).collect();
        let o = limited_in(dir.path(), BASE_KIB + 384 * KIB_PER_PARTICLE, &args);
        clean(&o, &format!("{argv:?}"))?;
    }
}
