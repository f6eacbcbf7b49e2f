//! Files: particle states (binary, VTK, CSV), stored runs, exports, POV-Ray scenes and
//! their rendering, all written by one rule (`output`).

#[cfg(feature = "desktop")]
pub mod export;
#[cfg(feature = "desktop")]
pub mod manifest;
pub mod output;
#[cfg(feature = "desktop")]
pub mod pov;
#[cfg(feature = "desktop")]
pub mod render;
#[cfg(feature = "desktop")]
pub mod run_file;
#[cfg(feature = "desktop")]
pub mod state_file;

use thiserror::Error;

/// What can go wrong with files here; each message is one line that names the file.
#[derive(Debug, Error)]
pub enum IoError {
    /// The operating system refused: "cannot VERB PATH: why".
    #[error("cannot {what} {path}: {err}")]
    Os { what: &'static str, path: String, err: std::io::Error },
    /// An output path that is not a file, a FIFO or a character device (docs/health.md).
    #[error("cannot write {path}: it is {kind}, not a file; name a file to write")]
    NotAFile { path: String, kind: &'static str },
    /// A file that is not what it should be (the message names the file and the place).
    #[error("{0}")]
    Damaged(String),
    /// A request refused before anything was written (bad values, an ended run).
    #[error("{0}")]
    Invalid(String),
    /// An external program (POV-Ray, ffmpeg) is missing or failed.
    #[error("{0}")]
    Tool(String),
}

/// `map_err` for an OS error on `path` while doing `what`.
pub(crate) fn os(what: &'static str, path: impl std::fmt::Display) -> impl FnOnce(std::io::Error) -> IoError {
    move |err| IoError::Os { what, path: path.to_string(), err }
}
