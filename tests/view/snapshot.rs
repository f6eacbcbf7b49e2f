//! The viewer's pictures, checked by content on the environment's adapter (lavapipe in
//! CI): the ball at the centre, the fluid low after the drop, the container's outline,
//! a replayed state drawn like the live one, splats and the sensor from CPU-filled
//! buffers.

use crate::support;
use glam::Vec3;
use sphview::drive::{Quiet, Source};
use sphview::gpu::particles::{ParticleLayout, UploadedState};
use sphview::gpu::surface::{Options, SurfacePasses};
use sphview::gpu::{Context, GpuSolver};
use sphview::io::run_file::{self, RunWriter};
use sphview::scene::Scene;
use sphview::scene::init;
use sphview::sim::params::Params;
use sphview::sim::solver::Solver;
use sphview::sim::state::State;
use sphview::surface::field::Cloud;
use sphview::surface::{SurfaceParams, spheres};
use sphview::view::colour::{Ramp, to_srgb8};
use sphview::view::controller::Event;
use sphview::view::launch;
use sphview::view::render::sensor::{Axis, SensorSource, SensorStyle};
use sphview::view::render::splats::{Surfel, SurfelSource};
use sphview::view::render::{ColourBy, Frame, Renderer, Show};
use sphview::view::snapshot::{self, FORMAT};
use sphview::view::ui::UiState;
use std::sync::Arc;
use wgpu::util::DeviceExt;

const SIZE: [u32; 2] = [320, 180];

/// The default scene with few particles, so the story runs in seconds.
fn small_default() -> Scene {
    Scene::builtin_default().with_particles(600).expect("a valid scaled scene")
}

/// A pixel of the plain fluid colour (blue well above red), lit or in shade.
fn is_fluid(p: &image::Rgba<u8>) -> bool {
    let [r, g, b, _] = p.0;
    b as i32 > r as i32 + 50 && b as i32 > g as i32 && b > 60
}

/// Centroid and rms radius of the pixels `keep` selects, as fractions of the height.
fn spread(img: &image::RgbaImage, keep: impl Fn(&image::Rgba<u8>) -> bool) -> (f64, f64, f64, usize) {
    let pts: Vec<(f64, f64)> =
        img.enumerate_pixels().filter(|(_, _, p)| keep(p)).map(|(x, y, _)| (f64::from(x), f64::from(y))).collect();
    let n = pts.len().max(1) as f64;
    let (cx, cy) = pts.iter().fold((0.0, 0.0), |a, p| (a.0 + p.0 / n, a.1 + p.1 / n));
    let rms = (pts.iter().map(|p| (p.0 - cx).powi(2) + (p.1 - cy).powi(2)).sum::<f64>() / n).sqrt();
    let h = f64::from(img.height());
    (cx / h, cy / h, rms / h, pts.len())
}

fn draw(ctx: &Context, params: &Params, solver: &GpuSolver, container: bool) -> image::RgbaImage {
    let mut ui = UiState::new(params);
    ui.options.colour_by = ColourBy::None;
    ui.options.container = container;
    let mut r = Renderer::new(&ctx.device, FORMAT, params);
    let f = Frame {
        particles: solver.particles(),
        camera: &ui.camera,
        angle_deg: params.timeline.at(solver.time()).angle_deg,
        options: &ui.options,
        surfels: None,
        droplets: None,
        sensor: None,
    };
    snapshot::capture(ctx, &mut r, &f, SIZE).expect("a snapshot")
}

#[test]
fn ball_forms_at_the_centre_then_falls() {
    let Some(ctx) = support::gpu::context() else { return };
    let scene = small_default();
    let params = Params::new(&scene);
    let mut s = GpuSolver::new(ctx.clone(), params.clone(), &init::lattice_points(&scene)).expect("a solver");
    let start = spread(&draw(&ctx, &params, &s, false), is_fluid);
    s.advance(params.steps_for(8.0)).expect("steps");
    let ball = spread(&draw(&ctx, &params, &s, false), is_fluid);
    let drop = params.timeline.central_forces()[0].end;
    s.advance(params.steps_for(drop + 1.5) - s.steps()).expect("steps");
    let fallen = spread(&draw(&ctx, &params, &s, false), is_fluid);
    let (cx, cy) = (0.5 * f64::from(SIZE[0]) / f64::from(SIZE[1]), 0.5);
    println!("start {start:?}\nball {ball:?}\nfallen {fallen:?}");
    assert!(ball.3 > 200, "the ball is drawn: {} fluid pixels", ball.3);
    assert!((ball.0 - cx).abs() < 0.06 && (ball.1 - cy).abs() < 0.06, "ball centred: {ball:?}");
    assert!(start.1 > cy + 0.08, "the slab starts low on screen: {start:?}");
    assert!(ball.2 < 0.85 * start.2, "the ball is more compact than the slab: {ball:?} vs {start:?}");
    assert!(fallen.1 > cy + 0.08, "after the drop the fluid is low on screen: {fallen:?}");
}

#[test]
fn container_outline_is_visible() {
    let Some(ctx) = support::gpu::context() else { return };
    let scene = small_default();
    let params = Params::new(&scene);
    let s = GpuSolver::new(ctx.clone(), params.clone(), &init::lattice_points(&scene)).expect("a solver");
    let (with, without) = (draw(&ctx, &params, &s, true), draw(&ctx, &params, &s, false));
    // Outline pixels: bright where the view without the container is background.
    let bg = to_srgb8(sphview::view::colour::BACKGROUND);
    let outline: Vec<(u32, u32)> = with
        .enumerate_pixels()
        .filter(|(x, y, p)| {
            let q = without.get_pixel(*x, *y).0;
            let background = (0..3).all(|i| (i32::from(q[i]) - i32::from(bg[i])).abs() <= 4);
            let [r, g, b, _] = p.0;
            background && r > 100 && g > 110 && b > 120
        })
        .map(|(x, y, _)| (x, y))
        .collect();
    let (x0, x1) = outline.iter().fold((u32::MAX, 0), |a, p| (a.0.min(p.0), a.1.max(p.0)));
    let (y0, y1) = outline.iter().fold((u32::MAX, 0), |a, p| (a.0.min(p.1), a.1.max(p.1)));
    println!("{} outline pixels over x {x0}..{x1}, y {y0}..{y1}", outline.len());
    assert!(outline.len() > 300, "{} outline pixels", outline.len());
    assert!(x1 - x0 > SIZE[0] / 3 && y1 - y0 > SIZE[1] / 2, "the outline spans the box");
    // The glass changes pixels inside the outline too, but only slightly.
    let (cx, cy) = ((x0 + x1) / 2, (y0 + y1) / 4 + y0 / 2);
    let (a, b) = (with.get_pixel(cx, cy).0, without.get_pixel(cx, cy).0);
    assert!(a[2] >= b[2], "glass tints, it does not darken: {a:?} vs {b:?}");
}

/// A run of `scene` stored at `times` (simulated on the GPU), and its states.
fn stored_run(ctx: &Arc<Context>, scene: &Scene, times: &[f64]) -> (tempfile::TempDir, Vec<State>) {
    let params = Params::new(scene);
    let mut s = GpuSolver::new(ctx.clone(), params.clone(), &init::lattice_points(scene)).expect("a solver");
    let dir = tempfile::tempdir().expect("a temp dir");
    let path = dir.path().join(run_file::FILE_NAME);
    let n = init::lattice_points(scene).len();
    let mut w = RunWriter::create(&path, &scene.to_toml(), scene.dimension, n).expect("writer");
    let mut states = Vec::new();
    for &t in times {
        s.advance(params.steps_at(t) - s.steps()).expect("steps");
        let state = s.state().expect("state");
        w.append(&state).expect("append");
        states.push(state);
    }
    drop(w);
    (dir, states)
}

#[test]
fn a_replay_extracts_surfels_from_the_state_it_shows() {
    // The window's replay gives the surface passes a solver holding the state shown
    // (src/view/replay.rs): its surfels are the CPU twin's of that state, state after state.
    let Some(ctx) = support::gpu::context() else { return };
    let scene = small_default();
    let params = Params::new(&scene);
    let (dir, states) = stored_run(&ctx, &scene, &[0.2, 1.0]);
    let stored = Source::open(Some(dir.path())).expect("the run");
    let (mut c, _) = launch::controller(ctx.clone(), &stored, None, &mut Quiet).expect("a replay");
    assert!(c.extraction(false).expect("no holder asked for").is_none());
    let sp = SurfaceParams::default();
    let mut counts = Vec::new();
    for (i, state) in states.iter().enumerate() {
        if i > 0 {
            c.handle(Event::Step).expect("the next state");
            c.advance().expect("shown");
        }
        let (holder, _, _) = c.extraction(true).expect("a holder").expect("a solver");
        let passes = SurfacePasses::new(holder, &sp, &Options::default()).expect("passes");
        passes.run(holder).expect("extracted");
        let gpu = passes.read_surfels(&ctx).expect("surfels").len();
        let cpu = spheres::extract(&Cloud::<f32>::new(&params, &sp, &state.pos), &sp).expect("cpu").len();
        println!("state at t = {}: {gpu} surfels, the CPU twin {cpu}", state.time);
        assert!(cpu > 100 && gpu.abs_diff(cpu) <= cpu / 100, "GPU {gpu}, CPU {cpu}");
        counts.push(gpu);
    }
    assert_ne!(counts[0], counts[1], "the two states have different surfaces");
}

#[test]
fn replayed_state_looks_like_the_live_one() {
    // Also with surfels and the sensor slice: a stored state is extracted on a solver
    // that holds it (src/view/snapshot/of_source.rs).
    let Some(ctx) = support::gpu::context() else { return };
    let scene = small_default();
    let at = 0.5;
    let (dir, _) = stored_run(&ctx, &scene, &[at]);
    let stored = Source::open(Some(dir.path())).expect("the run");
    for extracted in [false, true] {
        let adjust = |ui: &mut UiState| {
            if extracted {
                ui.options.show = Show::Surfels;
                ui.sensor.on = true;
            }
        };
        let (live, live_t) = snapshot::of_source(&ctx, &Source::of_scene(scene.clone()), at, SIZE, &mut Quiet, adjust)
            .expect("live snapshot");
        let (replay, replay_t) = snapshot::of_source(&ctx, &stored, at, SIZE, &mut Quiet, adjust).expect("replay");
        assert_eq!(live_t, replay_t, "both draw the state at t = {at}");
        let differ = live
            .pixels()
            .zip(replay.pixels())
            .filter(|(a, b)| a.0.iter().zip(b.0).any(|(x, y)| (i32::from(*x) - i32::from(y)).abs() > 8))
            .count();
        let fluid = live.pixels().filter(|p| p.0[2] > 60).count();
        println!("surfels and sensor {extracted}: {differ} of {} pixels differ; {fluid} lit", live.len() / 4);
        assert!(fluid > 500, "the fluid is drawn");
        assert!((differ as f64) < 0.01 * fluid as f64, "{differ} pixels differ");
    }
    // Not the same picture: the surfels and the slice are drawn.
    let plain = snapshot::of_source(&ctx, &stored, at, SIZE, &mut Quiet, |_| {}).expect("replay").0;
    let extracted = snapshot::of_source(&ctx, &stored, at, SIZE, &mut Quiet, |ui| {
        ui.options.show = Show::Surfels;
        ui.sensor.on = true;
    })
    .expect("replay")
    .0;
    let changed = plain.pixels().zip(extracted.pixels()).filter(|(a, b)| a.0 != b.0).count();
    assert!(changed > plain.len() / 4 / 50, "surfels and slice change {changed} pixels");
}

#[test]
fn splats_and_sensor_from_cpu_buffers() {
    let Some(ctx) = support::gpu::context() else { return };
    let scene = small_default();
    let params = Params::new(&scene);
    let d = &ctx.device;
    // A ring of 64 surfels about the box centre in the z = 0.5 plane, facing the camera.
    let surfels: Vec<Surfel> = (0..64)
        .map(|i| {
            let a = i as f32 / 64.0 * std::f32::consts::TAU;
            let p = Vec3::splat(0.5) + 0.3 * Vec3::new(a.cos(), a.sin(), 0.0);
            Surfel { pos: p.to_array(), radius: 0.04, normal: Vec3::Z.to_array(), value: 0.0 }
        })
        .collect();
    let sbuf = d.create_buffer_init(&wgpu::util::BufferInitDescriptor {
        label: Some("test surfels"),
        contents: &sphview::gpu::shareable::storage_bytes(&surfels),
        usage: wgpu::BufferUsages::STORAGE,
    });
    let args = wgpu::util::DrawIndirectArgs { vertex_count: 4, instance_count: 64, first_vertex: 0, first_instance: 0 };
    let ibuf = d.create_buffer_init(&wgpu::util::BufferInitDescriptor {
        label: Some("test indirect"),
        contents: args.as_bytes(),
        usage: wgpu::BufferUsages::INDIRECT | wgpu::BufferUsages::STORAGE,
    });
    // A k = 10 slice whose scalar runs from 0 to 1 along u.
    let k = 10u32;
    let samples: Vec<[f32; 4]> =
        (0..(k + 1) * (k + 1)).map(|i| [(i % (k + 1)) as f32 / k as f32, 0.0, 0.0, 0.0]).collect();
    let qbuf = d.create_buffer_init(&wgpu::util::BufferInitDescriptor {
        label: Some("test sensor"),
        contents: bytemuck::cast_slice(&samples),
        usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_DST,
    });
    let empty = UploadedState::new(
        d,
        &ParticleLayout::new(d),
        &sphview::sim::state::State {
            dim: 3,
            time: 0.0,
            step: 0,
            pos: vec![],
            vel: vec![],
            density: vec![],
            pressure: vec![],
        },
    );
    let mut ui = UiState::new(&params);
    ui.options.show = Show::Surfels;
    ui.options.container = false;
    ui.camera.yaw = 0.0;
    ui.camera.pitch = 0.0;
    let mut r = Renderer::new(d, FORMAT, &params);
    let source = SurfelSource { surfels: &sbuf, indirect: &ibuf };
    let frame = Frame {
        particles: empty.binding(),
        camera: &ui.camera,
        angle_deg: 0.0,
        options: &ui.options,
        surfels: Some(&source),
        droplets: None,
        sensor: None,
    };
    let ring = snapshot::capture(&ctx, &mut r, &frame, SIZE).expect("snapshot");
    let (cx, cy, rms, n) = spread(&ring, is_fluid);
    println!("ring: centre ({cx:.3}, {cy:.3}) rms {rms:.3}, {n} pixels");
    assert!(n > 300, "splats drawn");
    let centre = ring.get_pixel(SIZE[0] / 2, SIZE[1] / 2);
    assert!(!is_fluid(centre), "a ring, hollow in the middle: {centre:?}");
    assert!((cx - 0.5 * f64::from(SIZE[0]) / f64::from(SIZE[1])).abs() < 0.05 && (cy - 0.5).abs() < 0.05);

    let style = SensorStyle {
        axis: Axis::Z,
        offset: 0.5,
        range: [0.0, 1.0],
        ramp: Ramp::Cyan,
        arrows: false,
        arrow_scale: 0.1,
    };
    let sensor = SensorSource { samples: &qbuf, k, lo: [0.0; 3], hi: [1.0; 3], style };
    let options = sphview::view::render::ViewOptions { show: Show::Particles, ..ui.options };
    let frame = Frame { options: &options, sensor: Some(&sensor), ..frame };
    let slice = snapshot::capture(&ctx, &mut r, &frame, SIZE).expect("snapshot");
    // Along the slice's u (screen x), the colour follows the ramp; the CPU twin predicts it.
    let near = |p: [u8; 4], c: [f32; 3]| {
        // The slice is blended at 0.9 over the background.
        let bg = sphview::view::colour::BACKGROUND;
        let mix = [0.9 * c[0] + 0.1 * bg[0], 0.9 * c[1] + 0.1 * bg[1], 0.9 * c[2] + 0.1 * bg[2]];
        let e = to_srgb8(mix);
        (0..3).all(|i| (i32::from(p[i]) - i32::from(e[i])).abs() <= 12)
    };
    let row = SIZE[1] / 2;
    let bg = to_srgb8(sphview::view::colour::BACKGROUND);
    let lit: Vec<u32> = (0..SIZE[0])
        .filter(|&x| (0..3).any(|i| (i32::from(slice.get_pixel(x, row).0[i]) - i32::from(bg[i])).abs() > 10))
        .collect();
    println!("slice over x {:?}..{:?} of row {row}", lit.first(), lit.last());
    let (x0, x1) = (*lit.first().expect("slice drawn"), *lit.last().expect("slice drawn"));
    for t in [0.2f32, 0.5, 0.8] {
        let x = x0 + ((x1 - x0) as f32 * t) as u32;
        let p = slice.get_pixel(x, row).0;
        assert!(near(p, Ramp::Cyan.at(t)), "at u = {t}: {p:?} vs {:?}", to_srgb8(Ramp::Cyan.at(t)));
    }

    // Vector mode: with every sample's velocity along +y, arrows point up on screen.
    let up: Vec<[f32; 4]> = samples.iter().map(|s| [s[0], 0.0, 1.0, 0.0]).collect();
    ctx.queue.write_buffer(&qbuf, 0, bytemuck::cast_slice(&up));
    let arrows = SensorSource { style: SensorStyle { arrows: true, arrow_scale: 0.08, ..style }, ..sensor };
    let frame = Frame { sensor: Some(&arrows), ..frame };
    let img = snapshot::capture(&ctx, &mut r, &frame, SIZE).expect("snapshot");
    let drawn: Vec<(u32, u32)> = img
        .enumerate_pixels()
        .filter(|(_, _, p)| (0..3).any(|i| (i32::from(p.0[i]) - i32::from(bg[i])).abs() > 10))
        .map(|(x, y, _)| (x, y))
        .collect();
    println!("{} arrow pixels", drawn.len());
    assert!(drawn.len() > 100 && drawn.len() < slice.len() / 4 / 4, "lines, not a filled slice: {}", drawn.len());
    // Each column of arrows is a run of pixels taller than wide.
    let (ys, xs): (Vec<u32>, Vec<u32>) = drawn.iter().map(|&(x, y)| (y, x)).unzip();
    let span = |v: &[u32]| v.iter().max().unwrap_or(&0) - v.iter().min().unwrap_or(&0);
    assert!(span(&ys) > SIZE[1] / 3 && span(&xs) > SIZE[0] / 4, "arrows over the slice");
}
