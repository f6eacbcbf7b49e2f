//! The surface and sensor producers joined to the viewer: a live scene's surfels and
//! sensor slice reach the picture (GPU passes drawn in place, no readback but the
//! sensor's fit), the slice's colours fitted to it.

use crate::support;
use sphview::drive::{Quiet, Source};
use sphview::surface::sensor::Quantity;
use sphview::view::colour::{BACKGROUND, Ramp, to_srgb8};
use sphview::view::render::{ColourBy, Show};
use sphview::view::snapshot;

const SIZE: [u32; 2] = [320, 180];

fn picture(ctx: &std::sync::Arc<sphview::gpu::Context>, show: Show, sensor: bool) -> image::RgbaImage {
    let scene = support::scenes::shipped("thesis-3d.toml");
    let rho0 = sphview::sim::params::Params::new(&scene).rest_density as f32;
    snapshot::of_source(ctx, &Source::of_scene(scene), 0.5, SIZE, &mut Quiet, |ui| {
        ui.options.show = show;
        ui.options.colour_by = ColourBy::None;
        ui.options.container = false;
        ui.sensor.on = sensor;
        ui.sensor.quantity = Quantity::Density;
        // Density on a ramp up to 2 ρ0, held (not fitted): the fluid's slice sits mid-ramp.
        ui.sensor.style.range = [0.0, 2.0 * rho0];
        ui.sensor.fitted = Some(Quantity::Density);
    })
    .unwrap()
    .0
}

fn differing(a: &image::RgbaImage, b: &image::RgbaImage) -> usize {
    a.pixels().zip(b.pixels()).filter(|(p, q)| p.0.iter().zip(q.0).any(|(x, y)| x.abs_diff(y) > 24)).count()
}

#[test]
fn live_surfels_and_the_sensor_slice_are_drawn() {
    let Some(ctx) = support::gpu::context() else { return };
    let particles = picture(&ctx, Show::Particles, false);
    let surfels = picture(&ctx, Show::Surfels, false);
    let background = surfels.get_pixel(0, 0).0;
    let covered = |img: &image::RgbaImage| {
        img.pixels().filter(|p| p.0.iter().zip(background).any(|(x, y)| x.abs_diff(y) > 24)).count()
    };
    let total = (SIZE[0] * SIZE[1]) as usize;
    // The splats cover about the area the particles do (the same ball, its surface).
    let (cs, cp) = (covered(&surfels), covered(&particles));
    assert!(cs > total / 100 && cp > total / 100, "surfels cover {cs}, particles {cp} of {total}");
    assert!(cs as f64 > 0.5 * cp as f64 && (cs as f64) < 2.0 * cp as f64, "surfels {cs} vs particles {cp}");
    assert!(differing(&surfels, &particles) > total / 200, "surfels are drawn differently from impostors");
    // The sensor slice adds its colours over the box's cross-section.
    let slice = picture(&ctx, Show::Particles, true);
    let changed = differing(&slice, &particles);
    assert!(changed > total / 50, "the slice changes {changed} of {total} pixels");
}

/// Where each pixel the slice covers (not the background) sits on the cyan ramp, read
/// from its green channel: the ramp's green rises monotonically, and the slice is drawn
/// at 90 % opacity, so what lies behind it shifts the reading little.
fn ramp_positions(img: &image::RgbaImage) -> Vec<f32> {
    let background = img.get_pixel(0, 0).0;
    let green: Vec<(f32, u8)> = (0..=100)
        .map(|i| i as f32 / 100.0)
        .map(|t| (t, to_srgb8(std::array::from_fn(|c| 0.9 * Ramp::Cyan.at(t)[c] + 0.1 * BACKGROUND[c]))[1]))
        .collect();
    img.pixels()
        .filter(|p| p.0.iter().zip(background).any(|(x, y)| x.abs_diff(y) > 24))
        .filter_map(|p| green.iter().min_by_key(|(_, g)| g.abs_diff(p.0[1])).map(|(t, _)| *t))
        .collect()
}

#[test]
fn the_sensor_slice_is_fitted_to_its_values_when_first_shown() {
    let Some(ctx) = support::gpu::context() else { return };
    // The case: the settled hydrostatic tank's pressure, the scene's default range
    // (2 % compression) far above ρ0 g H, so that unfitted the slice was all dark blue.
    let scene = support::scenes::shipped("validation-tank-2d.toml");
    let (img, _) = snapshot::of_source(&ctx, &Source::of_scene(scene), 0.5, SIZE, &mut Quiet, |ui| {
        ui.options.show = Show::Surfels;
        ui.sensor.on = true;
        ui.sensor.quantity = Quantity::Pressure;
        assert_eq!(ui.sensor.style.ramp, Ramp::Cyan, "the ramp read back below");
    })
    .unwrap();
    let mut t = ramp_positions(&img);
    let total = (SIZE[0] * SIZE[1]) as usize;
    assert!(t.len() > total / 10, "the slice covers {} of {total} pixels", t.len());
    t.sort_by(f32::total_cmp);
    let at = |q: f64| t[((t.len() - 1) as f64 * q) as usize];
    // Hydrostatic pressure rises linearly with depth: a fitted slice spans the ramp.
    let (lo, hi) = (at(0.05), at(0.95));
    assert!(hi - lo > 0.5, "the slice uses the ramp's {lo:.2}…{hi:.2} only");
}

#[test]
fn spray_is_drawn_as_droplets_of_the_particles_size() {
    use sphview::gpu::GpuSolver;
    use sphview::surface::Preset;
    use sphview::view::render::{Frame, Renderer};
    use sphview::view::surface::SurfaceView;
    use sphview::view::ui::UiState;
    let Some(ctx) = support::gpu::context() else { return };
    // Five particles, each alone (docs/surface.md, "Spray"): the surfels view draws each as
    // a droplet of its own size, the picture of the particles themselves (fluid colour),
    // not as a ball of surfels one support and more across.
    let p = sphview::sim::params::Params::new(&support::surface::ball(0.2));
    let pts = [[0.3, 0.5, 0.5], [0.5, 0.5, 0.5], [0.7, 0.5, 0.5], [0.4, 0.7, 0.5], [0.6, 0.3, 0.5]];
    let solver = GpuSolver::new(ctx.clone(), p.clone(), &pts).unwrap();
    let size = [640, 360];
    let draw = |show: Show, preset: Preset| {
        let mut ui = UiState::new(&p);
        ui.options.show = show;
        ui.options.colour_by = ColourBy::None;
        ui.options.container = false;
        ui.options.surface = preset;
        let mut producer = SurfaceView::new(&p);
        producer.update(Some((&solver, 0, 0)), show.surfels(), preset, None).unwrap();
        let (surfels, droplets) = (producer.surfels(), producer.droplets());
        let frame = Frame {
            particles: solver.particles(),
            camera: &ui.camera,
            angle_deg: 0.0,
            options: &ui.options,
            surfels: surfels.as_ref(),
            droplets: droplets.as_ref(),
            sensor: None,
        };
        let mut r = Renderer::new(&ctx.device, snapshot::FORMAT, &p);
        snapshot::capture(&ctx, &mut r, &frame, size).unwrap()
    };
    let particles = draw(Show::Particles, Preset::Fluid);
    let background = particles.get_pixel(0, 0).0;
    let covered = |img: &image::RgbaImage| {
        img.pixels().filter(|p| p.0.iter().zip(background).any(|(x, y)| x.abs_diff(y) > 24)).count()
    };
    let cp = covered(&particles);
    assert!(cp > 5 * 20, "the particles cover {cp} pixels");
    for preset in [Preset::Fluid, Preset::Thesis] {
        let drops = draw(Show::Surfels, preset);
        let (cd, diff) = (covered(&drops), differing(&drops, &particles));
        println!("{preset:?}: droplets cover {cd} pixels, the particles {cp}; {diff} differ");
        assert!(cd.abs_diff(cp) * 20 <= cp && diff * 20 <= cp, "{preset:?}: {cd} vs {cp} pixels, {diff} differ");
    }
}

/// A ball of particles on a GPU solver and a producer extracting from it: the two
/// extraction tests move the ball in the solver's buffers and read the surfels back.
struct Moving {
    ctx: std::sync::Arc<sphview::gpu::Context>,
    pts: Vec<[f32; 3]>,
    solver: sphview::gpu::GpuSolver,
    producer: sphview::view::surface::SurfaceView,
}

impl Moving {
    /// With the producer's largest `share` of the wall time.
    fn new(share: f64) -> Option<Self> {
        let ctx = support::gpu::context()?;
        let (p, pts) = support::surface::shell_ball(0.3, 0.05);
        let points: Vec<[f64; 3]> = pts.iter().map(|q| q.map(f64::from)).collect();
        let solver = sphview::gpu::GpuSolver::new(ctx.clone(), p.clone(), &points).unwrap();
        let mut producer = sphview::view::surface::SurfaceView::new(&p);
        producer.set_share(share);
        Some(Self { ctx, pts, solver, producer })
    }

    /// The solver's buffers hold the ball moved `dx` along x (its version is the caller's).
    fn move_by(&mut self, dx: f32) {
        let state = sphview::sim::state::State {
            dim: 3,
            time: 0.0,
            step: 0,
            pos: self.pts.iter().map(|q| [q[0] + dx, q[1], q[2]]).collect(),
            vel: vec![[0.0; 3]; self.pts.len()],
            density: vec![],
            pressure: vec![],
        };
        self.solver.hold(&state).unwrap();
    }

    /// One frame's update of the state `version`, the slice `sensor` shown or not.
    fn update(&mut self, version: u64, sensor: Option<sphview::surface::sensor::SensorParams>) {
        let preset = sphview::surface::Preset::Fluid;
        self.producer.update(Some((&self.solver, 0, version)), true, preset, sensor).unwrap();
    }

    /// The surfels' mean x, read back.
    fn mean_x(&self) -> f64 {
        let src = self.producer.surfels().expect("surfels");
        let n: [u32; 4] = bytemuck::pod_read_unaligned(&self.ctx.read(src.indirect, 0, 16).unwrap());
        let words: Vec<f32> =
            bytemuck::cast_slice(&self.ctx.read(src.surfels, 0, 32 * u64::from(n[1])).unwrap()).to_vec();
        assert!(n[1] > 100, "{} surfels", n[1]);
        words.chunks(8).map(|s| f64::from(s[0])).sum::<f64>() / f64::from(n[1])
    }
}

#[test]
fn a_state_is_extracted_once_and_again_when_it_changes() {
    // docs/viewer.md: a frame of the state last extracted (paused, a replay between
    // states) runs no surface pass; a new version of the state does (every new state,
    // whatever it costs: the rate is the next test's).
    let Some(mut m) = Moving::new(1.0) else { return };
    m.update(0, None);
    let before = m.mean_x();
    m.move_by(0.1);
    m.update(0, None);
    let same = m.mean_x();
    m.update(1, None);
    let after = m.mean_x();
    println!("mean x of the surfels: {before:.4} m, {same:.4} m at the same version, {after:.4} m at the next");
    assert_eq!(before, same, "the same version is not extracted again");
    assert!((after - before - 0.1).abs() < 1e-3, "the next version is: {before} → {after}");
}

#[test]
fn a_new_state_waits_while_extraction_would_take_more_than_its_share() {
    // docs/viewer.md: after an extraction of cost c the next new state is extracted
    // only (1/share − 1) c later; a change of view extracts at once. A share so small
    // that no new state is due within the test.
    use sphview::surface::sensor::SensorParams;
    use sphview::view::surface::SENSOR_K;
    let Some(mut m) = Moving::new(1e-6) else { return };
    m.update(0, None);
    let first = m.mean_x();
    m.move_by(0.1);
    m.update(1, None);
    let held = m.mean_x();
    // Showing the sensor is a change of view: extracted at once, the new state with it.
    m.update(1, Some(SensorParams { k: SENSOR_K, offset: Some(0.5), ..Default::default() }));
    let shown = m.mean_x();
    println!(
        "mean x of the surfels: {first:.4} m, {held:.4} m for a new state too soon, {shown:.4} m with the sensor shown"
    );
    assert_eq!(first, held, "a new state within the wait is not extracted");
    assert!((shown - first - 0.1).abs() < 1e-3, "a change of view is: {first} → {shown}");
}
