//! POV-Ray scenes, their rendering (with povray) and the video (with ffmpeg).

use crate::support::cli::*;
use sphview::io::pov::View;
use sphview::io::run_file;
use sphview::scene::Scene;
use sphview::sim::params::Params;
use std::path::Path;
use std::process::Command;
use std::time::SystemTime;

const W: u32 = 160;
const H: u32 = 120;

/// RGB pixels of a PNG.
fn read_png(path: &Path) -> (u32, u32, Vec<[u8; 3]>) {
    let decoder = png::Decoder::new(std::io::BufReader::new(std::fs::File::open(path).unwrap()));
    let mut reader = decoder.read_info().unwrap();
    let mut buf = vec![0; reader.output_buffer_size().unwrap()];
    let info = reader.next_frame(&mut buf).unwrap();
    let step = info.color_type.samples() * if info.bit_depth == png::BitDepth::Sixteen { 2 } else { 1 };
    let byte = if info.bit_depth == png::BitDepth::Sixteen { 2 } else { 1 };
    let px = buf[..info.buffer_size()].chunks_exact(step).map(|c| [c[0], c[byte], c[2 * byte]]).collect();
    (info.width, info.height, px)
}

/// The shipped fluid colour is a clear blue.
fn is_fluid([r, g, b]: [u8; 3]) -> bool {
    let (r, g, b) = (i32::from(r), i32::from(g), i32::from(b));
    b >= 100 && b >= r + 60 && b >= g + 40
}

/// Convex hull (counter-clockwise in image coordinates turned upright) of points.
fn hull(mut p: Vec<[f64; 2]>) -> Vec<[f64; 2]> {
    p.sort_by(|a, b| a.partial_cmp(b).unwrap());
    let cross = |o: [f64; 2], a: [f64; 2], b: [f64; 2]| (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0]);
    let mut h: Vec<[f64; 2]> = Vec::new();
    for pass in 0..2 {
        let start = h.len();
        let pts: Vec<[f64; 2]> = if pass == 0 { p.clone() } else { p.iter().rev().copied().collect() };
        for q in pts {
            while h.len() >= start + 2 && cross(h[h.len() - 2], h[h.len() - 1], q) <= 0.0 {
                h.pop();
            }
            h.push(q);
        }
        h.pop();
    }
    h
}

/// Distance outside a convex polygon (≤ 0 inside).
fn outside(poly: &[[f64; 2]], q: [f64; 2]) -> f64 {
    (0..poly.len())
        .map(|i| {
            let (a, b) = (poly[i], poly[(i + 1) % poly.len()]);
            let (ex, ey) = (b[0] - a[0], b[1] - a[1]);
            let len = (ex * ex + ey * ey).sqrt();
            -((ex * (q[1] - a[1]) - ey * (q[0] - a[0])) / len)
        })
        .fold(f64::NEG_INFINITY, f64::max)
}

/// The glass box's outline in the image of a frame at `angle_deg`.
fn silhouette(view: &View, angle_deg: f64) -> Vec<[f64; 2]> {
    let (c, o) = (view.centre, view.outer_half());
    let mut corners = Vec::new();
    for k in 0..8 {
        let s = |bit: usize| if k >> bit & 1 == 1 { 1.0 } else { -1.0 };
        let p = [c[0] + s(0) * o[0], c[1] + s(1) * o[1], c[2] + s(2) * o[2]];
        corners.push(view.camera.project(view.to_pov(p, angle_deg), W, H).unwrap());
    }
    hull(corners)
}

fn modified(p: &Path) -> SystemTime {
    std::fs::metadata(p).unwrap().modified().unwrap()
}

#[test]
fn frames_render_with_the_fluid_inside_the_box_and_make_a_video() {
    let tmp = tempfile::tempdir().unwrap();
    let scene_path = tiny_scene(tmp.path());
    let run = tmp.path().join("run");
    store_run(&scene_path, &run, &[]);
    let frames = tmp.path().join("frames");
    let video = tmp.path().join("out.mp4");
    let size = format!("{W}x{H}");
    let render = |extra: &[&str]| {
        let mut args = vec!["render", path(&run), "--out", path(&frames), "--size", &size];
        args.extend_from_slice(&["--jobs", "2", "--antialias", "0", "--quiet"]);
        args.extend_from_slice(extra);
        sphview_ok(&args)
    };
    let out = render(&["--video", path(&video)]);
    assert!(out.contains(&format!("images     {TINY_STATES} rendered, 0 already current")), "{out}");

    let scene = Scene::parse(TINY_SCENE, "tiny").unwrap();
    let params = Params::new(&scene);
    let view = View::new(&params);
    let states = run_file::read(&run.join(run_file::FILE_NAME)).unwrap().states;
    for (i, s) in states.iter().enumerate() {
        let (w, h, px) = read_png(&frames.join(format!("frame_{i:06}.png")));
        assert_eq!((w, h), (W, H));
        assert!(px.iter().any(|&p| p != px[0]), "frame {i} is uniform");
        let poly = silhouette(&view, params.timeline.at(s.time).angle_deg);
        let mut fluid = 0;
        for (k, &p) in px.iter().enumerate() {
            if is_fluid(p) {
                fluid += 1;
                let q = [(k as u32 % W) as f64 + 0.5, (k as u32 / W) as f64 + 0.5];
                assert!(outside(&poly, q) < 1.0, "frame {i}: fluid colour at pixel {q:?}, outside the box");
            }
        }
        assert!(fluid > 50, "frame {i}: only {fluid} fluid-coloured pixels");
    }

    let probe = Command::new("ffprobe")
        .args(["-v", "error", "-count_frames", "-select_streams", "v:0"])
        .args(["-show_entries", "stream=nb_read_frames", "-of", "csv=p=0"])
        .arg(&video)
        .output()
        .expect("run ffprobe");
    assert_eq!(String::from_utf8_lossy(&probe.stdout).trim(), TINY_STATES.to_string());

    // An interrupted render: two images missing, one half-written. Only those render.
    let image = |i: usize| frames.join(format!("frame_{i:06}.png"));
    let kept = [modified(&image(0)), modified(&image(2))];
    std::fs::remove_file(image(1)).unwrap();
    std::fs::remove_file(image(3)).unwrap();
    std::fs::write(frames.join(".frame_000001.partial.png"), b"half").unwrap();
    let out = render(&[]);
    assert!(out.contains("images     2 rendered, 2 already current"), "{out}");
    assert_eq!([modified(&image(0)), modified(&image(2))], kept);
    assert!(image(1).exists() && image(3).exists());
    assert!(!frames.join(".frame_000001.partial.png").exists());
    let out = render(&[]);
    assert!(out.contains("images     0 rendered, 4 already current"), "{out}");
}

#[test]
fn live_and_stored_runs_give_the_same_scenes() {
    let tmp = tempfile::tempdir().unwrap();
    let scene = tiny_scene(tmp.path());
    let run = tmp.path().join("run");
    // `pov SCENE` simulates on the CPU; the GPU's sums run in another order, so the
    // stored run must come from the CPU too for the scenes to match to the last digit.
    store_run(&scene, &run, &["--backend", "cpu"]);
    let (live, stored) = (tmp.path().join("live"), tmp.path().join("stored"));
    let out = sphview_ok(&["pov", path(&scene), "--out", path(&live), "--particles", "--every", "2", "--quiet"]);
    assert!(out.contains("frames     2 in"), "{out}");
    sphview_ok(&["pov", path(&run), "--out", path(&stored), "--particles", "--every", "2"]);
    for i in 0..2 {
        let name = format!("frame_{i:06}.pov");
        let text = std::fs::read_to_string(live.join(&name)).unwrap();
        assert_eq!(text, std::fs::read_to_string(stored.join(&name)).unwrap());
        for part in ["max_trace_level 15", "f_rounded_box", "difference {", "threshold 0.9", "scale 0.99"] {
            assert!(text.contains(part), "{name} has no {part}");
        }
        // One blob component and one green sphere per particle.
        assert_eq!(text.matches(", 0.1, 1 }").count(), 384);
        assert_eq!(text.matches(", 0.02 }").count(), 384);
    }
    assert!(!live.join("frame_000002.pov").exists());
    let materials = std::fs::read_to_string(live.join("sphview_materials.inc")).unwrap();
    assert!(materials.contains("ior 1.3"));

    // Users' edits to the materials are kept.
    std::fs::write(live.join("sphview_materials.inc"), "// mine\n").unwrap();
    sphview_ok(&["pov", path(&scene), "--out", path(&live), "--quiet"]);
    assert_eq!(std::fs::read_to_string(live.join("sphview_materials.inc")).unwrap(), "// mine\n");
}

#[test]
fn a_bad_size_is_one_clear_error() {
    let out = sphview(&["render", "run", "--size", "0x5"]);
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("expected WIDTHxHEIGHT"));
}

#[test]
fn a_missing_povray_names_the_package() {
    let tmp = tempfile::tempdir().unwrap();
    let scene = tiny_scene(tmp.path());
    let frames = tmp.path().join("frames");
    let out = command()
        .args(["render", path(&scene), "--out", path(&frames), "--until", "0", "--quiet"])
        .env("PATH", tmp.path())
        .output()
        .unwrap();
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.lines().any(|l| l.starts_with("error: povray is not installed") && l.contains("apt-get install povray")),
        "{err}"
    );
}
