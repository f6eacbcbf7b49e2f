//! The viewer: an offscreen renderer shared by the window and `sphview snapshot`, the
//! camera, the controller that owns the simulation (or a replayed run) and its pacing,
//! the sensor's view state and its fits, the window with its panel, and the headless
//! fallback (docs/viewer.md).

pub mod calibrate;
pub mod camera;
pub mod colour;
pub mod controller;
// What runs from the command line on stored runs and files: `sphview view` and its
// headless fallback, the replay of a stored run.
#[cfg(feature = "desktop")]
pub mod headless;
#[cfg(feature = "desktop")]
pub mod launch;
pub mod render;
#[cfg(feature = "desktop")]
pub mod replay;
pub mod sensor;
pub mod snapshot;
pub mod surface;
pub mod ui;
#[cfg(feature = "web")]
pub mod web;
pub mod window;

use thiserror::Error;

#[derive(Debug, Error)]
pub enum ViewError {
    #[error(transparent)]
    Gpu(#[from] crate::gpu::context::GpuError),
    #[error(transparent)]
    Scene(#[from] crate::scene::SceneError),
    #[error(transparent)]
    Drive(#[from] crate::drive::DriveError),
    #[error("simulation: {0}")]
    Sim(String),
    #[error(transparent)]
    Io(#[from] crate::io::IoError),
    #[error("window: {0}")]
    Window(String),
    #[error("{0}")]
    Input(String),
}

impl ViewError {
    /// A solver's error, as one line.
    pub fn sim(e: impl std::fmt::Display) -> Self {
        ViewError::Sim(e.to_string())
    }
}
