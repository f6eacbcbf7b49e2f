//! Files in and out, mostly through the program as a user runs it: scene errors and
//! scaling, damaged input (fuzzed), stored runs and exports, POV-Ray rendering, the
//! reliability failures, and what an output may touch.
//!
//! One binary (not one per file) so that it links once. `fuzz` installs a counting
//! global allocator: it records per thread, so the other tests here only pay for it.

#[path = "../support/mod.rs"]
mod support;

mod drive;
mod fuzz;
mod inputs;
#[cfg(unix)]
mod outputs;
mod reliability;
mod render;
mod runs;
mod scene_errors;
mod scene_scale;
