//! The GPU path against the CPU reference, on the environment's adapter (lavapipe in
//! CI): shaders and layouts, kernels, the neighbour lists, per-pass parity, long and
//! large runs, the surface passes, the health reduction, initial velocities, the pass
//! plan, the bench's figures and `sphview verify` on the shipped scenes.
//!
//! One binary (not one per file) so that it links once.

#[path = "../support/mod.rs"]
mod support;

mod bench;
mod dfsph;
mod health;
mod initial_velocity;
mod kernels;
mod neighbours;
mod parity;
mod plan;
mod run;
mod shaders;
mod surface;
mod verify;
mod web_limits;
