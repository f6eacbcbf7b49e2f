//! Stored runs: the round trip, damage, replay and the exports.

use crate::support::cli::*;
use sphview::io::run_file;
use sphview::io::state_file;
use sphview::scene::Scene;
use sphview::scene::init;
use sphview::sim::cpu::CpuSolver;
use sphview::sim::params::Params;
use sphview::sim::state::State;
use std::path::Path;

/// The states of the tiny scene, simulated in this process at the output rate.
fn simulated() -> Vec<State> {
    let scene = Scene::parse(TINY_SCENE, "tiny").expect("a valid scene");
    let params = Params::new(&scene);
    let interval = params.steps_for(1.0 / params.output_rate);
    let steps = params.steps_for(params.duration);
    let mut solver = CpuSolver::<f32>::new(params, &init::lattice_points(&scene));
    let mut states = vec![solver.state()];
    while solver.step + interval <= steps {
        for _ in 0..interval {
            solver.step();
        }
        states.push(solver.state());
    }
    states
}

/// Every float of both states has the same bits.
fn assert_bitwise(a: &State, b: &State) {
    let bits = |s: &State| -> Vec<u32> {
        s.pos.iter().chain(&s.vel).flatten().chain(&s.density).chain(&s.pressure).map(|x| x.to_bits()).collect()
    };
    assert_eq!((a.dim, a.time.to_bits(), a.step), (b.dim, b.time.to_bits(), b.step));
    assert!(bits(a) == bits(b), "states at step {} differ", a.step);
}

fn stored(dir: &Path) -> run_file::Run {
    run_file::read(&dir.join(run_file::FILE_NAME)).expect("a readable run")
}

#[test]
fn states_written_to_a_run_file_read_back_bit_for_bit() {
    let tmp = tempfile::tempdir().unwrap();
    let file = tmp.path().join("run.sphrun");
    let originals = simulated();
    assert_eq!(originals.len(), TINY_STATES);
    let mut w = run_file::RunWriter::create(&file, TINY_SCENE, 3, originals[0].len()).unwrap();
    for s in &originals {
        w.append(s).unwrap();
    }
    assert_eq!(w.written(), TINY_STATES);
    drop(w);
    let mut reader = run_file::RunReader::open(&file).unwrap();
    assert_eq!(reader.header().scene, TINY_SCENE);
    for o in &originals {
        assert_bitwise(&reader.next_state().unwrap().expect("a state"), o);
    }
    assert!(reader.next_state().unwrap().is_none());
    let wrong = State { dim: 2, ..originals[0].clone() };
    let mut w = run_file::RunWriter::create(&file, TINY_SCENE, 3, originals[0].len()).unwrap();
    assert!(format!("{:#}", w.append(&wrong).unwrap_err()).contains("does not match"));
}

#[test]
fn run_out_stores_the_states_it_simulates() {
    let tmp = tempfile::tempdir().unwrap();
    let scene = tiny_scene(tmp.path());
    let dir = tmp.path().join("run");
    store_run(&scene, &dir, &["--format", "bin"]);
    let run = stored(&dir);
    assert_eq!(run.damage, None);
    assert_eq!(run.header.scene, TINY_SCENE);
    assert_eq!(run.header.program_version, env!("CARGO_PKG_VERSION"));
    assert_eq!((run.header.dim, run.header.particles), (3, 384));
    assert_eq!(run.states.len(), TINY_STATES);
    let originals = simulated();
    for (i, (s, o)) in run.states.iter().zip(&originals).enumerate() {
        let bytes = std::fs::read(state_file::numbered_path(&dir, i, state_file::Format::Bin)).unwrap();
        assert_bitwise(s, &state_file::read_bin(&bytes).unwrap());
        // The same simulation in this process: equal up to rounding (the solver's
        // generic code is compiled separately here).
        assert_eq!((s.time, s.step), (o.time, o.step));
        for (p, q) in s.pos.iter().zip(&o.pos) {
            assert!((0..3).all(|k| (p[k] - q[k]).abs() < 1e-5), "{p:?} vs {q:?}");
        }
    }
    let out = sphview_ok(&["replay", path(&dir)]);
    assert!(out.contains("states     4, up to t = 0.1260 s"), "{out}");
}

#[test]
fn a_truncated_run_is_reported_and_its_intact_states_load() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tiny_run(tmp.path(), &[]);
    let file = dir.join(run_file::FILE_NAME);
    let bytes = std::fs::read(&file).unwrap();
    let whole = stored(&dir).states;
    std::fs::write(&file, &bytes[..bytes.len() - 100]).unwrap();

    let run = stored(&dir);
    assert_eq!(run.states.len(), TINY_STATES - 1);
    for (a, b) in run.states.iter().zip(&whole) {
        assert_bitwise(a, b);
    }
    let damage = run.damage.expect("the truncation is reported");
    assert!(damage.contains("state 3") && damage.contains("truncated"), "{damage}");

    let out = sphview(&["replay", path(&dir)]);
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("truncated") && err.contains("3 intact states"), "{err}");
    assert!(String::from_utf8_lossy(&out.stdout).contains("states     3"));

    // The other commands use the intact states and say what is missing.
    let csv = tmp.path().join("csv");
    let out = sphview(&["export", path(&dir), "--format", "csv", "--out", path(&csv)]);
    assert!(out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("using the 3 states before it"));
    assert!(csv.join("state_000002.csv").exists() && !csv.join("state_000003.csv").exists());
}

#[test]
fn a_corrupted_state_or_header_is_reported() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tiny_run(tmp.path(), &[]);
    let file = dir.join(run_file::FILE_NAME);
    let bytes = std::fs::read(&file).unwrap();
    let record = 16 + 40 + 32 * 384;
    let end_record = 16 + 20;
    let header = bytes.len() - TINY_STATES * record - end_record;

    let mut damaged = bytes.clone();
    damaged[header + 2 * record + 100] ^= 0x40;
    std::fs::write(&file, &damaged).unwrap();
    let run = stored(&dir);
    assert_eq!(run.states.len(), 2);
    let damage = run.damage.unwrap();
    assert!(damage.contains("state 2") && damage.contains("checksum"), "{damage}");

    let mut damaged = bytes.clone();
    damaged[40] ^= 0x01;
    std::fs::write(&file, &damaged).unwrap();
    let err = format!("{:#}", run_file::read(&file).unwrap_err());
    assert!(err.contains("header is damaged"), "{err}");

    std::fs::write(&file, b"not a run").unwrap();
    let out = sphview(&["replay", path(&dir)]);
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("not a sphview run file"));
}

/// The floats after `marker` in `bytes`, `n` of them, in the given byte order.
fn floats_after(bytes: &[u8], marker: &[u8], n: usize, big_endian: bool) -> Vec<f32> {
    let at = bytes
        .windows(marker.len())
        .position(|w| w == marker)
        .unwrap_or_else(|| panic!("no {:?}", String::from_utf8_lossy(marker)))
        + marker.len();
    bytes[at..at + 4 * n]
        .chunks_exact(4)
        .map(|c| {
            let c = c.try_into().unwrap();
            if big_endian { f32::from_be_bytes(c) } else { f32::from_le_bytes(c) }
        })
        .collect()
}

#[test]
fn exports_read_back_to_the_same_positions() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tiny_run(tmp.path(), &[]);
    let states = stored(&dir).states;
    let n = states[0].len();
    for format in ["vtk", "vtu", "ply", "csv"] {
        let out = sphview_ok(&["export", path(&dir), "--format", format]);
        assert!(out.contains(&format!("exported   4 states as {format}")), "{out}");
    }
    for (i, s) in states.iter().enumerate() {
        let want: Vec<f32> = s.pos.iter().flatten().copied().collect();
        let read = |f: &str| std::fs::read(dir.join(f).join(format!("state_{i:06}.{f}"))).unwrap();

        let vtk = read("vtk");
        assert_eq!(floats_after(&vtk, format!("POINTS {n} float\n").as_bytes(), 3 * n, true), want);

        let vtu = read("vtu");
        let mut marker = b"<AppendedData encoding=\"raw\">\n   _".to_vec();
        marker.extend_from_slice(&(12 * n as u64).to_le_bytes());
        assert_eq!(floats_after(&vtu, &marker, 3 * n, false), want);

        let ply = read("ply");
        let all = floats_after(&ply, b"end_header\n", 8 * n, false);
        let xyz: Vec<f32> = all.chunks_exact(8).flat_map(|v| v[..3].to_vec()).collect();
        assert_eq!(xyz, want);
        assert!(String::from_utf8_lossy(&ply).starts_with("ply\nformat binary_little_endian 1.0\n"));
        assert!(String::from_utf8_lossy(&ply).contains(&format!("element vertex {n}\n")));

        let csv = String::from_utf8(read("csv")).unwrap();
        let mut lines = csv.lines();
        assert_eq!(lines.next(), Some("x,y,z,vx,vy,vz,density,pressure"));
        let xyz: Vec<f32> =
            lines.flat_map(|l| l.split(',').take(3).map(|v| v.parse::<f32>().unwrap()).collect::<Vec<_>>()).collect();
        assert_eq!(xyz, want);
    }
    let series = std::fs::read_to_string(dir.join("vtk/states.vtk.series")).unwrap();
    assert!(series.contains("\"name\": \"state_000003.vtk\""), "{series}");
    let pvd = std::fs::read_to_string(dir.join("vtu/states.pvd")).unwrap();
    assert_eq!(pvd.matches("<DataSet ").count(), TINY_STATES, "{pvd}");
    assert!(pvd.contains("file=\"state_000001.vtu\""));
}
