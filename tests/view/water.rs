//! The water view by picture content (docs/viewer.md, "Water"), on particles placed on
//! the CPU: a lattice ball in the default box and the hydrostatic tank's initial block
//! in 2D. The water covers where the particles are, its interior is smooth where the
//! impostors of the same particles show per-particle bumps, and the scene (the
//! container) shows unchanged where there is no fluid.

use crate::support;
use sphview::drive::{Quiet, Source};
use sphview::gpu::Context;
use sphview::gpu::particles::{ParticleLayout, UploadedState};
use sphview::scene::{Scene, init};
use sphview::sim::params::Params;
use sphview::sim::state::State;
use sphview::view::render::{ColourBy, Frame, Renderer, Show};
use sphview::view::snapshot::{self, FORMAT};
use sphview::view::ui::UiState;

pub(crate) const SIZE: [u32; 2] = [320, 180];

fn state(dim: u32, pos: Vec<[f32; 3]>) -> State {
    let n = pos.len();
    State { dim, time: 0.0, step: 0, pos, vel: vec![[0.0; 3]; n], density: vec![0.0; n], pressure: vec![0.0; n] }
}

/// A ball of lattice points at the scene's spacing, of radius 0.3 about the box centre.
pub(crate) fn ball(params: &Params) -> State {
    let s = params.spacing as f32;
    let c = params.container.centre.to_f64().map(|v| v as f32);
    let k = (0.3 / s).ceil() as i32;
    let mut pos = Vec::new();
    for i in -k..=k {
        for j in -k..=k {
            for l in -k..=k {
                let d = [i as f32 * s, j as f32 * s, l as f32 * s];
                if d.iter().map(|x| x * x).sum::<f32>() <= 0.09 {
                    pos.push([c[0] + d[0], c[1] + d[1], c[2] + d[2]]);
                }
            }
        }
    }
    state(3, pos)
}

fn draw(ctx: &Context, params: &Params, s: &State, show: Show, container: bool, zoom: f32) -> image::RgbaImage {
    drawn(ctx, params, s, show, container, zoom, |_, _| ())
}

/// Draws as [`draw`], then hands the renderer and the frame to `after`.
pub(crate) fn drawn(
    ctx: &Context,
    params: &Params,
    s: &State,
    show: Show,
    container: bool,
    zoom: f32,
    after: impl FnOnce(&Renderer, &Frame),
) -> image::RgbaImage {
    let d = &ctx.device;
    let up = UploadedState::new(d, &ParticleLayout::new(d), s);
    let mut ui = UiState::new(params);
    ui.options.show = show;
    ui.options.colour_by = ColourBy::None;
    ui.options.container = container;
    ui.camera.zoom(zoom);
    let mut r = Renderer::new(d, FORMAT, params);
    let f = Frame {
        particles: up.binding(),
        camera: &ui.camera,
        angle_deg: 0.0,
        options: &ui.options,
        surfels: None,
        droplets: None,
        sensor: None,
    };
    let img = snapshot::capture(ctx, &mut r, &f, SIZE).expect("a snapshot");
    after(&r, &f);
    img
}

fn luminance(p: &image::Rgba<u8>) -> f32 {
    0.2126 * f32::from(p.0[0]) + 0.7152 * f32::from(p.0[1]) + 0.0722 * f32::from(p.0[2])
}

/// Pixels of `img` that differ from `bare` (the same view with no particles).
fn differs(img: &image::RgbaImage, bare: &image::RgbaImage) -> Vec<bool> {
    img.pixels().zip(bare.pixels()).map(|(a, b)| a.0.iter().zip(b.0).any(|(x, y)| x.abs_diff(y) > 6)).collect()
}

/// `mask` shrunk (`grow` false) or grown by `k` pixels (a square neighbourhood).
fn morph(mask: &[bool], k: i32, grow: bool) -> Vec<bool> {
    let (w, h) = (SIZE[0] as i32, SIZE[1] as i32);
    (0..w * h)
        .map(|i| {
            let (x, y) = (i % w, i / w);
            let mut any = false;
            let mut all = true;
            for dy in -k..=k {
                for dx in -k..=k {
                    let (u, v) = (x + dx, y + dy);
                    let m = (0..w).contains(&u) && (0..h).contains(&v) && mask[(v * w + u) as usize];
                    any |= m;
                    all &= m;
                }
            }
            if grow { any } else { all }
        })
        .collect()
}

/// The 99th percentile of the luminance's gradient (levels per pixel, the larger of the
/// forward differences in x and y) over the pixels of `inside`.
fn gradient_p99(img: &image::RgbaImage, inside: &[bool]) -> f32 {
    let w = SIZE[0];
    let mut g: Vec<f32> = (0..inside.len() as u32)
        .filter(|&i| inside[i as usize] && i % w + 1 < w && i / w + 1 < SIZE[1])
        .map(|i| {
            let (x, y) = (i % w, i / w);
            let l = luminance(img.get_pixel(x, y));
            (luminance(img.get_pixel(x + 1, y)) - l).abs().max((luminance(img.get_pixel(x, y + 1)) - l).abs())
        })
        .collect();
    assert!(g.len() > 500, "an interior of {} pixels", g.len());
    g.sort_by(f32::total_cmp);
    g[(g.len() - 1) * 99 / 100]
}

/// The water against the impostors of the same particles: coverage, smoothness and the
/// background through; returns the gradients (water, impostors).
fn check(ctx: &Context, params: &Params, s: &State, zoom: f32, name: &str) -> (f32, f32) {
    let empty = state(s.dim, vec![]);
    let bare = draw(ctx, params, &empty, Show::Water, false, zoom);
    let water = draw(ctx, params, s, Show::Water, false, zoom);
    let dots = draw(ctx, params, s, Show::Particles, false, zoom);
    let (wm, pm) = (differs(&water, &bare), differs(&dots, &bare));
    let count = |m: &[bool]| m.iter().filter(|&&b| b).count();
    let both = wm.iter().zip(&pm).filter(|(a, b)| **a && **b).count();
    let stray = wm.iter().zip(morph(&pm, 3, true)).filter(|(a, b)| **a && !*b).count();
    println!(
        "{name}: water {} px, particles {} px, both {both}, water beyond the particles {stray}",
        count(&wm),
        count(&pm)
    );
    assert!(count(&pm) > 2000, "{name}: the particles are drawn");
    assert!(both as f64 >= 0.97 * count(&pm) as f64, "{name}: the water covers the particles");
    assert!((stray as f64) < 0.02 * count(&wm) as f64, "{name}: the water stays where the particles are");

    // The interior: the particles' region shrunk by four pixels, in both pictures.
    let closed = morph(&morph(&pm, 3, true), 7, false);
    let inside: Vec<bool> = closed.iter().zip(morph(&wm, 4, false)).map(|(a, b)| *a && b).collect();
    let (gw, gp) = (gradient_p99(&water, &inside), gradient_p99(&dots, &inside));
    println!("{name}: 99th percentile luminance gradient inside: water {gw:.1}, impostors {gp:.1} levels/px");

    // With the container: where there is no fluid, the water view is the scene.
    let glass_bare = draw(ctx, params, &empty, Show::Water, true, zoom);
    let glass = draw(ctx, params, s, Show::Water, true, zoom);
    let glass_dots = draw(ctx, params, &empty, Show::Particles, true, zoom);
    let far = morph(&pm, 3, true);
    let outside = far.iter().filter(|&&b| !b).count();
    let changed = (0..far.len()).filter(|&i| !far[i] && differs(&glass, &glass_bare)[i]).count();
    let scene_same = differs(&glass_bare, &glass_dots).iter().filter(|&&b| b).count();
    println!(
        "{name}: {changed} of {outside} pixels away from the fluid changed; scene vs the particle view's: {scene_same}"
    );
    assert!(changed < outside / 200, "{name}: the background shows through");
    assert!(scene_same < 50, "{name}: the scene behind the water is the one the other views draw");
    (gw, gp)
}

/// The stated gradient: a smooth water interior stays below it, and each test checks
/// that the impostors of the same particles exceed it (so the measure sees bumps).
const SMOOTH: f32 = 25.0;

#[test]
fn a_ball_of_water_is_smooth_where_its_particles_are_bumpy() {
    let Some(ctx) = support::gpu::context() else { return };
    let params = Params::new(&Scene::builtin_default().with_particles(4000).expect("a valid scaled scene"));
    let (gw, gp) = check(&ctx, &params, &ball(&params), 0.5, "ball");
    assert!(gp > 2.0 * SMOOTH, "the impostors show bumps: {gp}");
    assert!(gw < SMOOTH, "the water is smooth: {gw}");
}

fn tank() -> Scene {
    support::scenes::shipped("validation-tank-2d.toml").with_particles(400).expect("a valid scaled scene")
}

fn lattice(scene: &Scene) -> State {
    state(2, init::lattice_points(scene).iter().map(|p| p.map(|v| v as f32)).collect())
}

#[test]
fn the_tank_in_2d_is_smooth_water() {
    let Some(ctx) = support::gpu::context() else { return };
    let scene = tank();
    let params = Params::new(&scene);
    let (gw, gp) = check(&ctx, &params, &lattice(&scene), 1.0, "tank");
    assert!(gp > 2.0 * SMOOTH, "the discs show bumps: {gp}");
    assert!(gw < SMOOTH, "the water is smooth: {gw}");
}

/// `sphview snapshot --view water`'s path (the scene started on the GPU at t = 0) draws
/// the picture the renderer draws of the same particles.
#[test]
fn the_snapshot_path_draws_the_water() {
    let Some(ctx) = support::gpu::context() else { return };
    let scene = tank();
    let params = Params::new(&scene);
    let (shot, _) = snapshot::of_source(&ctx, &Source::of_scene(scene.clone()), 0.0, SIZE, &mut Quiet, |ui| {
        ui.options.show = Show::Water;
        ui.options.colour_by = ColourBy::None;
    })
    .expect("a snapshot");
    let direct = draw(&ctx, &params, &lattice(&scene), Show::Water, true, 1.0);
    let bare = draw(&ctx, &params, &state(2, vec![]), Show::Water, true, 1.0);
    let count = |m: Vec<bool>| m.iter().filter(|&&b| b).count();
    let (water, differ) = (count(differs(&shot, &bare)), count(differs(&shot, &direct)));
    println!("snapshot: {water} water pixels, {differ} differ from the renderer's");
    assert!(water > 2000, "the snapshot shows water: {water} pixels");
    assert!(differ < water / 50, "the snapshot is the renderer's picture: {differ} pixels differ");
}
