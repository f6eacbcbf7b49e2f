//! Studies: what accuracy each numerical choice buys and what it costs (`error`), with
//! the scene variations they sweep (`vary`) and their plots (`plot`); the stability
//! matrix (`stability`); validation against experiment and theory (`validate`); the
//! GPU checked against the CPU reference (`verify`); one surface extraction measured
//! (`surface`).

// The browser runs `verify` alone (its `?verify` page, docs/web.md).
#[cfg(feature = "desktop")]
pub mod bench;
#[cfg(feature = "desktop")]
pub mod error;
#[cfg(feature = "desktop")]
pub mod plot;
#[cfg(feature = "desktop")]
pub mod stability;
#[cfg(feature = "desktop")]
pub mod surface;
#[cfg(feature = "desktop")]
pub mod validate;
#[cfg(feature = "desktop")]
pub mod vary;
pub mod verify;

/// Why a study could not run or write its results.
#[derive(Debug, thiserror::Error)]
pub enum StudyError {
    #[error(transparent)]
    Scene(#[from] crate::scene::SceneError),
    #[error(transparent)]
    Drive(#[from] crate::drive::DriveError),
    #[error(transparent)]
    Gpu(#[from] crate::gpu::context::GpuError),
    #[error(transparent)]
    Surface(#[from] crate::surface::SurfaceError),
    #[error("{case}: {message}")]
    Run { case: String, message: String },
    #[error("cannot draw {what}: {message}")]
    Plot { what: String, message: String },
    #[error(transparent)]
    Io(#[from] crate::io::IoError),
    #[error("{0}")]
    Invalid(String),
}
