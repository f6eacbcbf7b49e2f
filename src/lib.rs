//! sphview: SPH fluid simulation with a CPU reference solver and GPU compute passes,
//! surface extraction and offline rendering. See README.md and docs/ (model.md: the
//! simulation; surface.md, viewer.md, health.md).

#[cfg(feature = "desktop")]
pub mod cli;
pub mod drive;
pub mod gpu;
pub mod io;
pub mod number;
pub mod scene;
pub mod sim;
pub mod study;
pub mod surface;
pub mod view;
