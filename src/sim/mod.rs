//! The simulation: kernels, parameters, the container, the timeline, and the CPU
//! reference stages.

pub mod container;
pub mod cpu;
pub mod diagnostics;
pub mod health;
pub mod kernels;
pub mod limits;
pub mod params;
pub mod plan;
pub mod real;
pub mod solver;
pub mod state;
pub mod timeline;
pub mod wall;
