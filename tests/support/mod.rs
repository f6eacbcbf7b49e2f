//! Shared by every test binary (each includes it with `#[path]`): the scenes the tests
//! build, the GPU adapter, the program under test, and the surface tests' fluids.
//! A binary uses only part of it, hence `dead_code` is allowed here.

#![allow(dead_code)]

pub mod cli;
pub mod gpu;
pub mod scenes;
pub mod surface;
