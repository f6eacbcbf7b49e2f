//! What sphview wrote into a folder (docs/health.md, Outputs): `sphview.manifest`, one
//! name a line, relative to the folder. A new run, export or set of frames into the
//! folder removes what the earlier ones listed and it does not write again, and nothing
//! else: a file the user put there is never touched. A name ending in `/` is a folder
//! sphview filled (an export in a run's folder): it is emptied by its own manifest and
//! removed when nothing else is left in it. Only names directly in the folder are kept,
//! and only regular files and real folders (never links) are removed.

use super::output::write_atomic;
use super::{IoError, os};
use std::collections::BTreeSet;
use std::path::{Component, Path, PathBuf};

/// The manifest's file name.
pub const FILE_NAME: &str = "sphview.manifest";

/// The names sphview wrote into one folder.
pub struct Manifest {
    dir: PathBuf,
    names: BTreeSet<String>,
}

/// A name of a file or folder directly in the folder: one plain component, so that no
/// name reaches outside it, through `..` or through a link to a folder elsewhere (a
/// deeper folder has its own manifest).
fn inside(name: &str) -> bool {
    let mut parts = Path::new(name.trim_end_matches('/')).components();
    matches!((parts.next(), parts.next()), (Some(Component::Normal(_)), None))
}

impl Manifest {
    /// The manifest of `dir` (empty when there is none). Lines that name something
    /// outside the folder are ignored: a manifest never removes what is not below it.
    pub fn load(dir: &Path) -> Result<Self, IoError> {
        let path = dir.join(FILE_NAME);
        let names = match std::fs::read_to_string(&path) {
            Ok(text) => text.lines().filter(|l| inside(l)).map(String::from).collect(),
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => BTreeSet::new(),
            Err(e) => return Err(os("read", path.display())(e)),
        };
        Ok(Self { dir: dir.to_path_buf(), names })
    }

    /// Records `path` (a file below the folder; a folder when `folder`).
    pub fn add(&mut self, path: &Path, folder: bool) {
        if let Ok(rel) = path.strip_prefix(&self.dir) {
            let name = rel.to_string_lossy().into_owned() + if folder { "/" } else { "" };
            if inside(&name) {
                self.names.insert(name);
            }
        }
    }

    /// Removes every listed file and folder whose name `ours` claims (a writer removes
    /// only its own kind: frames, an export's states) and that is not in `keep` (paths
    /// below the folder), and forgets them; returns how many files went. Only regular
    /// files are removed: a listed name that is now a link, a FIFO or a folder of the
    /// user's stays.
    pub fn remove_except(&mut self, keep: &[PathBuf], ours: &dyn Fn(&str) -> bool) -> Result<usize, IoError> {
        let keep: BTreeSet<PathBuf> =
            keep.iter().filter_map(|p| p.strip_prefix(&self.dir).ok()).map(Path::to_path_buf).collect();
        let mut removed = 0;
        let mut kept = BTreeSet::new();
        for name in std::mem::take(&mut self.names) {
            let rel = PathBuf::from(name.trim_end_matches('/'));
            if keep.contains(&rel) || !ours(&name) {
                kept.insert(name);
                continue;
            }
            let path = self.dir.join(&rel);
            let Ok(meta) = std::fs::symlink_metadata(&path) else { continue };
            if name.ends_with('/') && meta.is_dir() {
                let mut inner = Manifest::load(&path)?;
                removed += inner.remove_except(&[], &|_| true)?;
                let _ = std::fs::remove_file(path.join(FILE_NAME));
                // Left in place when the user keeps something of theirs in it.
                let _ = std::fs::remove_dir(&path);
            } else if meta.is_file() {
                std::fs::remove_file(&path).map_err(os("remove", path.display()))?;
                removed += 1;
            }
        }
        self.names = kept;
        Ok(removed)
    }

    /// Writes the manifest into its folder.
    pub fn save(&self) -> Result<(), IoError> {
        write_atomic(&self.dir.join(FILE_NAME), |w| self.names.iter().try_for_each(|n| writeln!(w, "{n}")))
    }
}
