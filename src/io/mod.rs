//! Files: particle states (binary, VTK, CSV), stored runs, exports, POV-Ray scenes and
//! their rendering, written atomically.

pub mod export;
pub mod pov;
pub mod render;
pub mod run_file;
pub mod state_file;

use anyhow::Context;
use std::io::Write;
use std::path::Path;

/// Writes a file so that it is either absent or complete: into a temporary file in the
/// same folder, then renamed over the target.
pub fn write_atomic(path: &Path, write: impl FnOnce(&mut dyn Write) -> std::io::Result<()>) -> anyhow::Result<()> {
    let dir = path.parent().filter(|d| !d.as_os_str().is_empty()).unwrap_or(Path::new("."));
    let mut tmp = temp_file(dir)?;
    {
        let mut w = std::io::BufWriter::new(tmp.as_file_mut());
        write(&mut w).and_then(|_| w.flush()).with_context(|| format!("cannot write {}", path.display()))?;
    }
    tmp.persist(path).with_context(|| format!("cannot write {}", path.display()))?;
    Ok(())
}

/// A temporary file in `dir`, removed unless persisted. Created with the mode a plain
/// `File::create` would have (0666 less the umask, usually 0644), not tempfile's 0600, so
/// the file renamed into place has the user's usual permissions; named `.sphview-*` so
/// a leftover of a killed process is recognisable.
pub fn temp_file(dir: &Path) -> anyhow::Result<tempfile::NamedTempFile> {
    let mut b = tempfile::Builder::new();
    b.prefix(".sphview-").suffix(".partial");
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        b.permissions(std::fs::Permissions::from_mode(0o666));
    }
    b.tempfile_in(dir).with_context(|| format!("cannot create a file in {}", dir.display()))
}
