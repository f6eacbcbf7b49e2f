//! Writing a run: the folder lock, the header, then records appended one by one.

use super::{
    END_FIXED, END_TAG, Ending, FILE_NAME, FIXED_HEADER, LOCK_NAME, MAGIC, MAX_REASON, MAX_TEXT, RECORD_HEADER,
    RECORD_TAG, Result, RunEnd, VERSION,
};
use crate::io::{IoError, os, output, state_file};
use crate::sim::state::State;
use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

/// A run folder, created if need be, with its advisory lock held until this is dropped
/// (the operating system releases it when the process dies, however it dies).
pub struct RunFolder {
    dir: PathBuf,
    _lock: File,
}

impl RunFolder {
    /// Fails, saying so, when another process holds the folder's lock.
    pub fn lock(dir: &Path) -> Result<Self> {
        output::create_folder(dir)?;
        let path = dir.join(LOCK_NAME);
        let lock = std::fs::OpenOptions::new()
            .create(true)
            .truncate(false)
            .write(true)
            .open(&path)
            .map_err(os("create", path.display()))?;
        match lock.try_lock() {
            Ok(()) => Ok(Self { dir: dir.to_path_buf(), _lock: lock }),
            Err(std::fs::TryLockError::WouldBlock) => Err(IoError::Invalid(format!(
                "{}: another sphview run is writing into this folder (it holds {LOCK_NAME})",
                dir.display()
            ))),
            Err(std::fs::TryLockError::Error(e)) => Err(os("lock", path.display())(e)),
        }
    }

    pub fn dir(&self) -> &Path {
        &self.dir
    }

    /// The run file in the folder.
    pub fn run_path(&self) -> PathBuf {
        self.dir.join(FILE_NAME)
    }

    /// Removes the `state_NNNNNN.{bin,vtk,csv}` files an earlier run left (a new run
    /// replaces them all); returns how many there were.
    pub fn remove_old_states(&self) -> Result<usize> {
        let name = self.dir.display();
        let mut removed = 0;
        for entry in std::fs::read_dir(&self.dir).map_err(os("list", &name))? {
            let path = entry.map_err(os("list", &name))?.path();
            if is_numbered_state(&path) {
                std::fs::remove_file(&path).map_err(os("remove", path.display()))?;
                removed += 1;
            }
        }
        Ok(removed)
    }
}

/// `state_` + six or more digits + a state format's extension.
fn is_numbered_state(path: &Path) -> bool {
    let (Some(stem), Some(ext)) = (path.file_stem().and_then(|s| s.to_str()), path.extension()) else {
        return false;
    };
    let digits = stem.strip_prefix("state_").unwrap_or("");
    digits.len() >= 6
        && digits.bytes().all(|b| b.is_ascii_digit())
        && state_file::Format::ALL.iter().any(|f| ext == f.extension())
}

/// Appends states to a new run file.
pub struct RunWriter {
    file: BufWriter<File>,
    path: PathBuf,
    particles: usize,
    dim: u32,
    written: usize,
    finished: bool,
}

impl RunWriter {
    /// Writes the header into a new file and renames it over `path` (by the rule of
    /// [`output`]): an earlier run there stays whole until then, and a header that cannot
    /// be encoded (a scene text too long) leaves it untouched.
    pub fn create(path: &Path, scene: &str, dim: u32, particles: usize) -> Result<Self> {
        let header = encode_header(scene, dim, particles as u64)?;
        let file = output::write_and_keep(path, |w| w.write_all(&header))?;
        Ok(Self { file: BufWriter::new(file), path: path.to_path_buf(), particles, dim, written: 0, finished: false })
    }

    /// Appends one state and flushes it to the file.
    pub fn append(&mut self, s: &State) -> Result<()> {
        if self.finished {
            return Err(IoError::Invalid(format!(
                "{}: the run has ended; no state can follow its end record",
                self.path.display()
            )));
        }
        if s.len() != self.particles || s.dim != self.dim {
            return Err(IoError::Invalid(format!(
                "{}: state of {} particles in {}D does not match the run's {} in {}D",
                self.path.display(),
                s.len(),
                s.dim,
                self.particles,
                self.dim
            )));
        }
        let mut payload = Vec::with_capacity(40 + 32 * s.len());
        state_file::write_bin(&mut payload, s).expect("writing to memory cannot fail");
        self.put_record(RECORD_TAG, &payload)?;
        self.written += 1;
        Ok(())
    }

    /// Writes the end record; nothing may be appended after it.
    pub fn finish(&mut self, end: &RunEnd) -> Result<()> {
        if std::mem::replace(&mut self.finished, true) {
            return Err(IoError::Invalid(format!("{}: the run has already ended", self.path.display())));
        }
        let (code, reason) = match &end.ending {
            Ending::Planned => (0u32, ""),
            Ending::Stopped(why) => (1, why.as_str()),
            Ending::Interrupted => (2, ""),
        };
        let reason = &reason[..prefix_len(reason, MAX_REASON)];
        let mut payload = Vec::with_capacity(END_FIXED + reason.len());
        payload.extend_from_slice(&code.to_le_bytes());
        payload.extend_from_slice(&end.time.to_le_bytes());
        payload.extend_from_slice(&end.step.to_le_bytes());
        payload.extend_from_slice(reason.as_bytes());
        self.put_record(END_TAG, &payload)?;
        // The run is reported written once it is on the disk.
        output::sync(self.file.get_ref()).map_err(os("write", self.path.display()))
    }

    /// States appended so far.
    pub fn written(&self) -> usize {
        self.written
    }

    pub fn path(&self) -> &Path {
        &self.path
    }

    fn put_record(&mut self, tag: &[u8; 4], payload: &[u8]) -> Result<()> {
        let mut record = Vec::with_capacity(RECORD_HEADER + payload.len());
        record.extend_from_slice(tag);
        record.extend_from_slice(&(payload.len() as u64).to_le_bytes());
        record.extend_from_slice(&crc32fast::hash(payload).to_le_bytes());
        record.extend_from_slice(payload);
        self.file.write_all(&record).and_then(|_| self.file.flush()).map_err(os("write", self.path.display()))
    }
}

/// The length of the longest prefix of `s` of at most `max` bytes that ends on a
/// character boundary.
fn prefix_len(s: &str, max: usize) -> usize {
    (0..=max.min(s.len())).rev().find(|&i| s.is_char_boundary(i)).unwrap_or(0)
}

fn encode_header(scene: &str, dim: u32, particles: u64) -> Result<Vec<u8>> {
    let version = env!("CARGO_PKG_VERSION");
    let len = |s: &str| u32::try_from(s.len()).ok().filter(|&l| l <= MAX_TEXT);
    let (Some(a), Some(b)) = (len(version), len(scene)) else {
        return Err(IoError::Invalid(format!(
            "the scene text is too long for a run file ({} bytes, at most {MAX_TEXT})",
            scene.len()
        )));
    };
    let mut h = Vec::with_capacity(FIXED_HEADER + version.len() + scene.len() + 4);
    h.extend_from_slice(MAGIC);
    h.extend_from_slice(&VERSION.to_le_bytes());
    h.extend_from_slice(&dim.to_le_bytes());
    h.extend_from_slice(&particles.to_le_bytes());
    h.extend_from_slice(&a.to_le_bytes());
    h.extend_from_slice(&b.to_le_bytes());
    h.extend_from_slice(version.as_bytes());
    h.extend_from_slice(scene.as_bytes());
    let crc = crc32fast::hash(&h);
    h.extend_from_slice(&crc.to_le_bytes());
    Ok(h)
}
