//! The CPU reference and what runs on it alone: kernels, the container, the grid, the
//! pressure and wall terms, the physics stories, SIMD builds, the CPU surface, the
//! validation against theory and experiment, the reduced studies, and the layering of
//! the sources (imports).
//!
//! One binary (not one per file) so that it links once; the two long physics stories
//! run beside the rest of it on the test threads.

#[path = "../support/mod.rs"]
mod support;

mod container;
mod dfsph;
mod grid;
mod imports;
mod kernels;
mod physics;
mod plots;
mod pressure_wall;
mod simd;
mod studies;
mod surface;
mod validation;
mod wave;
