//! Files: particle states (binary, VTK, CSV), stored runs, exports, POV-Ray scenes and
//! their rendering, written atomically.

pub mod export;
pub mod pov;
pub mod render;
pub mod run_file;
pub mod state_file;

use std::io::Write;
use std::path::Path;
use thiserror::Error;

/// What can go wrong with files here; each message is one line that names the file.
#[derive(Debug, Error)]
pub enum IoError {
    /// The operating system refused: "cannot VERB PATH: why".
    #[error("cannot {what} {path}: {err}")]
    Os { what: &'static str, path: String, err: std::io::Error },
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

/// Writes a file so that it is either absent or complete: into a temporary file in the
/// same folder, then renamed over the target.
pub fn write_atomic(path: &Path, write: impl FnOnce(&mut dyn Write) -> std::io::Result<()>) -> Result<(), IoError> {
    let dir = path.parent().filter(|d| !d.as_os_str().is_empty()).unwrap_or(Path::new("."));
    let mut tmp = temp_file(dir)?;
    {
        let mut w = std::io::BufWriter::new(tmp.as_file_mut());
        write(&mut w).and_then(|_| w.flush()).map_err(os("write", path.display()))?;
    }
    tmp.persist(path).map_err(|e| e.error).map_err(os("write", path.display()))?;
    Ok(())
}

/// A temporary file in `dir`, removed unless persisted. Created with the mode a plain
/// `File::create` would have (0666 less the umask, usually 0644), not tempfile's 0600, so
/// the file renamed into place has the user's usual permissions; named `.sphview-*` so
/// a leftover of a killed process is recognisable.
pub fn temp_file(dir: &Path) -> Result<tempfile::NamedTempFile, IoError> {
    let mut b = tempfile::Builder::new();
    b.prefix(".sphview-").suffix(".partial");
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        b.permissions(std::fs::Permissions::from_mode(0o666));
    }
    b.tempfile_in(dir).map_err(os("create a file in", dir.display()))
}
