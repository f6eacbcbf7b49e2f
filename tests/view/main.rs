//! The viewer: UI state and keys, pictures checked by content, the surface and sensor
//! producers drawn live, the real window under Xvfb and the headless fallback.
//!
//! One binary (not one per file) so that it links once.

#[path = "../support/mod.rs"]
mod support;

mod browser;
mod producer;
mod snapshot;
mod twins;
mod ui;
mod water;
mod window;
