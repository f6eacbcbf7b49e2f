//! `sphview snapshot [SCENE|RUN_DIR] --at T --out file.png`: the viewer's picture,
//! offscreen, with no window.

use super::bounds;
use super::progress::Progress;
use crate::drive::Source;
use crate::gpu::Context;
use crate::scene::MAX_PARTICLES;
use crate::surface::Preset;
use crate::surface::sensor::{Axis, Quantity};
use crate::view::render::{ColourBy, Show};
use crate::view::snapshot;
use clap::{Args, ValueEnum};
use std::path::PathBuf;
use std::sync::Arc;

#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, ValueEnum)]
pub enum ViewKind {
    #[default]
    Particles,
    Surfels,
    Both,
    /// The screen-space water look (docs/viewer.md, "Water").
    Water,
}

impl ViewKind {
    pub fn show(self) -> Show {
        match self {
            ViewKind::Particles => Show::Particles,
            ViewKind::Surfels => Show::Surfels,
            ViewKind::Both => Show::Both,
            ViewKind::Water => Show::Water,
        }
    }
}

/// Which surface the surfels show (docs/surface.md, "Which surface").
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum SurfaceArg {
    /// Where the fluid ends (Zhu–Bridson).
    Fluid,
    /// The thesis's colour level c ≈ 0, about one support outside.
    Thesis,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum Colour {
    None,
    Speed,
    Density,
    Pressure,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum SensorArg {
    Pressure,
    Density,
    Speed,
    Acceleration,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum AxisArg {
    X,
    Y,
    Z,
}

#[derive(Args, Debug)]
pub struct SnapshotArgs {
    /// A scene file (simulated on the GPU up to --at) or a stored run (its state at
    /// --at: the latest at or before it); the built-in default scene when left out.
    pub source: Option<PathBuf>,
    /// Simulated time of the picture, s.
    #[arg(long, allow_negative_numbers = true, default_value_t = 0.0, value_parser = bounds::time)]
    pub at: f64,
    /// The PNG to write.
    #[arg(long)]
    pub out: PathBuf,
    /// Picture size, WxH pixels.
    #[arg(long, default_value = "1280x720")]
    pub size: String,
    /// What to draw (surfels: marching spheres in 3D, the level curve in 2D).
    #[arg(long, value_enum, default_value_t = ViewKind::Particles)]
    pub view: ViewKind,
    /// The surface the surfels show.
    #[arg(long, value_enum, default_value_t = SurfaceArg::Fluid)]
    pub surface: SurfaceArg,
    /// The quantity particles are coloured by.
    #[arg(long, value_enum, default_value_t = Colour::Speed)]
    pub colour: Colour,
    /// Scale a scene to about this many particles.
    #[arg(long, allow_negative_numbers = true, value_parser = bounds::count::<usize>(1..=MAX_PARTICLES))]
    pub particles: Option<usize>,
    /// Leave the container out.
    #[arg(long)]
    pub no_container: bool,
    /// Draw the sensor slice of this quantity (a live scene only).
    #[arg(long, value_enum)]
    pub sensor: Option<SensorArg>,
    /// The axis the slice is perpendicular to (3D).
    #[arg(long, value_enum, default_value_t = AxisArg::Z)]
    pub sensor_axis: AxisArg,
    /// The slice's position along its axis, m (default: the container's centre).
    #[arg(long, allow_negative_numbers = true, value_parser = bounds::finite_f32)]
    pub sensor_offset: Option<f32>,
    /// Draw the slice's velocity arrows instead of its colours.
    #[arg(long)]
    pub arrows: bool,
    /// Go on, with a warning, past a broken physics rule of the health check
    /// (docs/health.md, "Physics rules"; the scene field `allow_unphysical`).
    #[arg(long)]
    pub allow_unphysical: bool,
}

pub fn snapshot(a: &SnapshotArgs) -> anyhow::Result<()> {
    let size = snapshot::parse_size(&a.size)?;
    let mut source = Source::open(a.source.as_deref())?.allowing_unphysical(a.allow_unphysical);
    if let Some(n) = a.particles {
        source = source.with_particles(n)?;
    }
    let ctx = Arc::new(Context::new()?);
    let show = a.view.show();
    let colour = match a.colour {
        Colour::None => ColourBy::None,
        Colour::Speed => ColourBy::Speed,
        Colour::Density => ColourBy::Density,
        Colour::Pressure => ColourBy::Pressure,
    };
    let params = source.params();
    let (img, time) = snapshot::of_source(&ctx, &source, a.at, size, &mut Progress::new(false), |ui| {
        ui.options.show = show;
        ui.options.surface = match a.surface {
            SurfaceArg::Fluid => Preset::Fluid,
            SurfaceArg::Thesis => Preset::Thesis,
        };
        ui.options.colour_by = colour;
        ui.options.range = colour.default_range(&params);
        ui.options.container = !a.no_container;
        if let Some(q) = a.sensor {
            ui.sensor.on = true;
            ui.sensor.quantity = match q {
                SensorArg::Pressure => Quantity::Pressure,
                SensorArg::Density => Quantity::Density,
                SensorArg::Speed => Quantity::Speed,
                SensorArg::Acceleration => Quantity::Acceleration,
            };
            ui.sensor.style.range = ui.sensor.quantity.default_range(&params);
            ui.sensor.style.axis = match a.sensor_axis {
                AxisArg::X => Axis::X,
                AxisArg::Y => Axis::Y,
                AxisArg::Z => Axis::Z,
            };
            let k = ui.sensor.style.axis.index();
            ui.sensor.style.offset = a.sensor_offset.unwrap_or(0.5 * (ui.lo[k] + ui.hi[k]));
            ui.sensor.style.arrows = a.arrows;
        }
    })?;
    snapshot::save(&img, &a.out)?;
    outln!("wrote {} ({}x{}, the state at t = {time:.6} s, {})", a.out.display(), size[0], size[1], ctx.describe())?;
    Ok(())
}
