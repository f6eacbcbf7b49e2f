//! Files in and out, mostly through the program as a user runs it: scene errors and
//! scaling, damaged input (fuzzed), stored runs and exports, POV-Ray rendering, the
//! reliability failures, what an output may touch, the input limits, what a new run
//! removes from a folder, the messages of issue 20 and the health check's physics rules.
//!
//! One binary (not one per file) so that it links once. `fuzz` installs a counting
//! global allocator: it records per thread, so the other tests here only pay for it.

#[path = "../support/mod.rs"]
mod support;

mod drive;
mod folders;
mod fuzz;
mod inputs;
mod messages;
#[cfg(unix)]
mod outputs;
mod reliability;
mod render;
mod rules;
mod runs;
mod scene_errors;
mod scene_scale;
