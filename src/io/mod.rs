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
    let mut tmp =
        tempfile::NamedTempFile::new_in(dir).with_context(|| format!("cannot create a file in {}", dir.display()))?;
    {
        let mut w = std::io::BufWriter::new(tmp.as_file_mut());
        write(&mut w).and_then(|_| w.flush()).with_context(|| format!("cannot write {}", path.display()))?;
    }
    tmp.persist(path).with_context(|| format!("cannot write {}", path.display()))?;
    Ok(())
}
