//! A stored run: the scene and the program version, then the states one after another,
//! each checked on its own, so that a run cut short or damaged keeps every state before
//! the damage readable.
//!
//! The file is written while the simulation runs: the header first, then each state
//! appended and flushed as it is produced, then an end record when the run ends as
//! planned or is stopped (by its health check or an interrupt). There is no index, so a
//! run that is killed leaves a valid file of the states it had written (and at most
//! one partial record at the end, which the reader reports and ignores); a file
//! without an end record was cut short, and the readers say so.
//!
//! A new run replaces an old one only once it has really started: the header is
//! written to a temporary file in the folder and renamed over `run.sphrun` (see
//! [`RunWriter::create`]); [`RunFolder`] holds an advisory lock on the folder so that a
//! second run cannot write into it at the same time.
//!
//! **Header** (little-endian throughout):
//!
//! | offset | size | field |
//! |---|---|---|
//! | 0 | 8 | magic `SPHVRUN\n` |
//! | 8 | 4 | format version, u32 = 2 (1: the same without end records) |
//! | 12 | 4 | dimension, u32 (2 or 3) |
//! | 16 | 8 | particle count n, u64 |
//! | 24 | 4 | length a of the program version, u32 |
//! | 28 | 4 | length b of the scene text, u32 |
//! | 32 | a | program version (`CARGO_PKG_VERSION` of the writer), UTF-8 |
//! | 32 + a | b | the scene file's TOML text as it was read, UTF-8 |
//! | 32 + a + b | 4 | CRC-32 (IEEE) of bytes 0 .. 32 + a + b |
//!
//! **State record**, repeated:
//!
//! | offset | size | field |
//! |---|---|---|
//! | 0 | 4 | tag `STAT` |
//! | 4 | 8 | payload length L, u64 (= 40 + 32 n) |
//! | 12 | 4 | CRC-32 (IEEE) of the payload |
//! | 16 | L | the state in the `bin` layout of [`crate::io::state_file`] |
//!
//! **End record**, last (format 2):
//!
//! | offset | size | field |
//! |---|---|---|
//! | 0 | 4 | tag `DONE` |
//! | 4 | 8 | payload length L, u64 (= 20 + length of the reason) |
//! | 12 | 4 | CRC-32 (IEEE) of the payload |
//! | 16 | 4 | how it ended, u32: 0 as planned, 1 stopped by the health check, 2 interrupted |
//! | 20 | 8 | simulated time at the end, f64 (s) |
//! | 28 | 8 | step at the end, u64 |
//! | 36 | L − 20 | the reason, UTF-8 (empty when it ended as planned) |
//!
//! A record whose tag, length, checksum or payload does not match is damage: reading
//! stops there with an error that names the state index and byte offset, and the states
//! before it are returned. Lengths are checked against the bytes left in the file and
//! the particle count against the largest scene before anything is allocated, and a
//! payload is read in bounded chunks, so a crafted header cannot ask for more memory
//! than the file holds.

mod read;
mod write;

pub use read::{Mark, Run, RunReader, read};
pub use write::{RunFolder, RunWriter};

use crate::io::IoError;
use std::path::{Path, PathBuf};

/// Results of this module.
type Result<T, E = IoError> = std::result::Result<T, E>;

pub const MAGIC: &[u8; 8] = b"SPHVRUN\n";
pub const VERSION: u32 = 2;
pub const RECORD_TAG: &[u8; 4] = b"STAT";
pub const END_TAG: &[u8; 4] = b"DONE";
/// The name of the run file inside a run folder.
pub const FILE_NAME: &str = "run.sphrun";
/// The advisory lock file of a run folder.
pub const LOCK_NAME: &str = ".sphview.lock";
const FIXED_HEADER: usize = 32;
const RECORD_HEADER: usize = 16;
/// Largest scene text or version string accepted in a header.
const MAX_TEXT: u32 = 64 << 20;
/// The fixed part of an end record's payload, and the longest reason kept.
const END_FIXED: usize = 20;
const MAX_REASON: usize = 4096;
/// A payload is read in pieces of at most this many bytes.
const CHUNK: usize = 1 << 20;

/// What a run file says about itself.
#[derive(Clone, Debug, PartialEq)]
pub struct RunHeader {
    pub format_version: u32,
    /// The version of sphview that wrote the file.
    pub program_version: String,
    /// The scene file's text.
    pub scene: String,
    pub dim: u32,
    pub particles: u64,
}

/// How a run ended.
#[derive(Clone, Debug, PartialEq)]
pub enum Ending {
    /// It simulated all it was asked to.
    Planned,
    /// Its health check stopped it; the reason names the step, particle and limit.
    Stopped(String),
    /// It was interrupted (Ctrl-C, SIGTERM) and stopped between states.
    Interrupted,
}

/// The end record of a run.
#[derive(Clone, Debug, PartialEq)]
pub struct RunEnd {
    pub ending: Ending,
    /// Simulated time and step at the end.
    pub time: f64,
    pub step: u64,
}

impl RunEnd {
    /// One line for `replay` and the exports: how the run ended.
    pub fn describe(&self) -> String {
        match &self.ending {
            Ending::Planned => format!("ended as planned at t = {:.4} s (step {})", self.time, self.step),
            Ending::Stopped(why) => format!("was stopped by its health check: {why}"),
            Ending::Interrupted => format!("was interrupted at t = {:.4} s (step {})", self.time, self.step),
        }
    }
}

/// `DIR/run.sphrun` for a folder, or the path itself when it names a file.
pub fn locate(path: &Path) -> PathBuf {
    if path.is_dir() { path.join(FILE_NAME) } else { path.to_path_buf() }
}
