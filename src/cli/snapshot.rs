//! `sphview snapshot [SCENE|RUN_DIR] --at T --out file.png`: the viewer's picture,
//! offscreen, with no window.

use crate::gpu::Context;
use crate::view::launch::Input;
use crate::view::render::{ColourBy, Show};
use crate::view::snapshot;
use clap::{Args, ValueEnum};
use std::path::PathBuf;
use std::sync::Arc;

#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum ViewKind {
    Particles,
    Surfels,
    Both,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum Colour {
    None,
    Speed,
    Density,
    Pressure,
}

#[derive(Args, Debug)]
pub struct SnapshotArgs {
    /// A scene file (simulated on the GPU up to --at) or a stored run (its state at
    /// --at); the built-in default scene when left out.
    pub source: Option<PathBuf>,
    /// Simulated time of the picture, s.
    #[arg(long, default_value_t = 0.0)]
    pub at: f64,
    /// The PNG to write.
    #[arg(long)]
    pub out: PathBuf,
    /// Picture size, WxH pixels.
    #[arg(long, default_value = "1280x720")]
    pub size: String,
    /// What to draw (surfels need the surface passes; without them only particles are drawn).
    #[arg(long, value_enum, default_value_t = ViewKind::Particles)]
    pub view: ViewKind,
    /// The quantity particles are coloured by.
    #[arg(long, value_enum, default_value_t = Colour::Speed)]
    pub colour: Colour,
    /// Scale a scene to about this many particles.
    #[arg(long)]
    pub particles: Option<usize>,
    /// Leave the container out.
    #[arg(long)]
    pub no_container: bool,
}

pub fn snapshot(a: &SnapshotArgs) -> anyhow::Result<()> {
    let size = snapshot::parse_size(&a.size)?;
    let mut input = Input::load(a.source.as_deref())?;
    if let (Some(n), Input::Scene(s)) = (a.particles, &input) {
        input = Input::Scene(crate::view::launch::choose_count(s, n)?);
    }
    let ctx = Arc::new(Context::new()?);
    let show = match a.view {
        ViewKind::Particles => Show::Particles,
        ViewKind::Surfels => Show::Surfels,
        ViewKind::Both => Show::Both,
    };
    let colour = match a.colour {
        Colour::None => ColourBy::None,
        Colour::Speed => ColourBy::Speed,
        Colour::Density => ColourBy::Density,
        Colour::Pressure => ColourBy::Pressure,
    };
    if show != Show::Particles {
        note!("note: no surfel producer is joined to the viewer yet: surfels are not drawn");
    }
    let params = crate::sim::params::Params::new(input.scene());
    let img = snapshot::of_input(&ctx, input, a.at, size, |ui| {
        ui.options.show = show;
        ui.options.colour_by = colour;
        ui.options.range = colour.default_range(&params);
        ui.options.container = !a.no_container;
    })?;
    snapshot::save(&img, &a.out)?;
    outln!("wrote {} ({}x{}, t = {} s, {})", a.out.display(), size[0], size[1], a.at, ctx.describe())?;
    Ok(())
}
