//! The surface and sensor producers joined to the viewer: a live scene's surfels and
//! sensor slice reach the picture (GPU passes drawn in place, no readback).

use crate::support;
use sphview::drive::{Quiet, Source};
use sphview::surface::sensor::Quantity;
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
        // Density on a ramp up to 2 ρ0: the fluid's slice sits mid-ramp.
        ui.sensor.style.range = [0.0, 2.0 * rho0];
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
