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

use crate::io::state_file;
use crate::io::{IoError, os};
use crate::scene::MAX_PARTICLES;
use crate::sim::state::State;
use std::fs::File;
use std::io::{BufReader, BufWriter, Read, Write};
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

/// A run folder, created if need be, with its advisory lock held until this is dropped
/// (the operating system releases it when the process dies, however it dies).
pub struct RunFolder {
    dir: PathBuf,
    _lock: File,
}

impl RunFolder {
    /// Fails, saying so, when another process holds the folder's lock.
    pub fn lock(dir: &Path) -> Result<Self> {
        std::fs::create_dir_all(dir).map_err(os("create", dir.display()))?;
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
        && [state_file::Format::Bin, state_file::Format::Vtk, state_file::Format::Csv]
            .iter()
            .any(|f| ext == f.extension())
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
    /// Writes the header into a new file and renames it over `path`: an earlier run
    /// there stays whole until then, and a header that cannot be encoded (a scene text
    /// too long) leaves it untouched.
    pub fn create(path: &Path, scene: &str, dim: u32, particles: usize) -> Result<Self> {
        let header = encode_header(scene, dim, particles as u64)?;
        let dir = path.parent().filter(|d| !d.as_os_str().is_empty()).unwrap_or(Path::new("."));
        let mut tmp = crate::io::temp_file(dir)?;
        tmp.write_all(&header).and_then(|_| tmp.flush()).map_err(os("write", path.display()))?;
        let file = tmp.persist(path).map_err(|e| e.error).map_err(os("create", path.display()))?;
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
        self.put_record(END_TAG, &payload)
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

/// Reads a run file state by state.
pub struct RunReader {
    file: BufReader<File>,
    path: PathBuf,
    header: RunHeader,
    /// The file's length when last looked at (a run being written grows).
    len: u64,
    /// Byte offset of the next record.
    offset: u64,
    /// Index of the next state.
    index: usize,
    /// Time of the last state read.
    last_time: Option<f64>,
    end: Option<RunEnd>,
    /// Set once damage or the end has been met.
    done: bool,
}

impl RunReader {
    /// Opens a run file and checks its header.
    pub fn open(path: &Path) -> Result<Self> {
        let name = path.display();
        let file = File::open(path).map_err(os("open", &name))?;
        let len = file.metadata().map_err(os("read", &name))?.len();
        let mut file = BufReader::new(file);
        let mut fixed = [0u8; FIXED_HEADER];
        let full = read_full(&mut file, &mut fixed).map_err(os("read", &name))?;
        if !full || &fixed[..8] != MAGIC {
            return Err(IoError::Damaged(format!("{name}: not a sphview run file (no SPHVRUN header)")));
        }
        let u32_at = |o: usize| u32::from_le_bytes(fixed[o..o + 4].try_into().expect("4 bytes"));
        let format_version = u32_at(8);
        if !(1..=VERSION).contains(&format_version) {
            return Err(IoError::Damaged(format!(
                "{name}: run file format version {format_version}, this program reads 1 to {VERSION}"
            )));
        }
        let dim = u32_at(12);
        let particles = u64::from_le_bytes(fixed[16..24].try_into().expect("8 bytes"));
        let (a, b) = (u32_at(24), u32_at(28));
        let texts_len = u64::from(a) + u64::from(b) + 4;
        if a > MAX_TEXT || b > MAX_TEXT || texts_len > len.saturating_sub(FIXED_HEADER as u64) {
            return Err(IoError::Damaged(format!(
                "{name}: run file header is truncated or damaged (text lengths {a}, {b} in a file of {len} bytes)"
            )));
        }
        let mut texts = vec![0u8; texts_len as usize];
        if !read_full(&mut file, &mut texts).map_err(os("read", &name))? {
            return Err(IoError::Damaged(format!("{name}: run file header is truncated")));
        }
        let (body, crc) = texts.split_at(texts.len() - 4);
        let mut hasher = crc32fast::Hasher::new();
        hasher.update(&fixed);
        hasher.update(body);
        if hasher.finalize().to_le_bytes() != crc {
            return Err(IoError::Damaged(format!("{name}: run file header is damaged (checksum mismatch)")));
        }
        if !(dim == 2 || dim == 3) {
            return Err(IoError::Damaged(format!("{name}: run file header says {dim} dimensions (2 or 3)")));
        }
        if particles > MAX_PARTICLES {
            return Err(IoError::Damaged(format!(
                "{name}: run file header claims {particles} particles, beyond any scene's {MAX_PARTICLES}"
            )));
        }
        let text = |bytes: &[u8], what: &str| {
            String::from_utf8(bytes.to_vec())
                .map_err(|_| IoError::Damaged(format!("{name}: the {what} in the header is not UTF-8")))
        };
        let header = RunHeader {
            format_version,
            program_version: text(&body[..a as usize], "program version")?,
            scene: text(&body[a as usize..], "scene")?,
            dim,
            particles,
        };
        Ok(Self {
            file,
            path: path.to_path_buf(),
            header,
            len,
            offset: (FIXED_HEADER + texts.len()) as u64,
            index: 0,
            last_time: None,
            end: None,
            done: false,
        })
    }

    pub fn header(&self) -> &RunHeader {
        &self.header
    }

    /// The end record, once reading has reached it.
    pub fn end(&self) -> Option<&RunEnd> {
        self.end.as_ref()
    }

    /// After the last state: `None` when the run ended (its end record says how, see
    /// [`Self::end`]); else the warning that it was cut short, naming the time of the
    /// last state. Format 1 files record no end and get no warning.
    pub fn cut_short(&self) -> Option<String> {
        if self.end.is_some() || self.header.format_version < 2 {
            return None;
        }
        Some(match self.last_time {
            Some(t) => format!("the run was cut short at t = {t:.4} s (no end record after state {})", self.index - 1),
            None => "the run was cut short before its first state (no end record)".into(),
        })
    }

    /// The next state; `None` at the end record or a clean end of file; an error at
    /// damage (then `None` for ever after).
    pub fn next_state(&mut self) -> Result<Option<State>> {
        if self.done {
            return Ok(None);
        }
        let result = self.read_record();
        if !matches!(result, Ok(Some(_))) {
            self.done = true;
        }
        result
    }

    fn read_record(&mut self) -> Result<Option<State>> {
        let (name, i, at) = (self.path.display().to_string(), self.index, self.offset);
        let damaged = |why: String| IoError::Damaged(format!("{name}: state {i} at byte {at}: {why}"));
        let mut head = [0u8; RECORD_HEADER];
        let got = read_some(&mut self.file, &mut head).map_err(os("read", &name))?;
        if got == 0 {
            return Ok(None);
        }
        if got < RECORD_HEADER {
            return Err(damaged("truncated (the run was cut short)".into()));
        }
        let len = u64::from_le_bytes(head[4..12].try_into().expect("8 bytes"));
        let crc = u32::from_le_bytes(head[12..16].try_into().expect("4 bytes"));
        self.len = self.file.get_ref().metadata().map_or(self.len, |m| m.len());
        let left = self.len.saturating_sub(self.offset + RECORD_HEADER as u64);
        if &head[..4] == END_TAG && self.header.format_version >= 2 {
            return self.read_end(len, crc, left).map_err(|why| damaged(format!("damaged end record ({why})")));
        }
        if &head[..4] != RECORD_TAG {
            return Err(damaged("damaged (no STAT record tag)".into()));
        }
        // The particle count comes from the file: checked, so a damaged header cannot
        // overflow the arithmetic; the length is checked against the bytes left.
        let expected = self.header.particles * 32 + 40;
        if len != expected {
            return Err(damaged(format!(
                "damaged (record length {len}, {} particles need {expected})",
                self.header.particles
            )));
        }
        if len > left {
            return Err(damaged("truncated (the run was cut short)".into()));
        }
        let payload =
            read_checked(&mut self.file, len, crc).map_err(os("read", &name))?.map_err(|why| damaged(why.into()))?;
        let state = state_file::read_bin(&payload).map_err(|e| damaged(e.to_string()))?;
        if state.dim != self.header.dim {
            return Err(damaged(format!("a {}D state in a {}D run", state.dim, self.header.dim)));
        }
        self.offset += RECORD_HEADER as u64 + len;
        self.index += 1;
        self.last_time = Some(state.time);
        Ok(Some(state))
    }

    /// Reads the end record (then nothing may follow it).
    fn read_end(&mut self, len: u64, crc: u32, left: u64) -> Result<Option<State>, String> {
        if !(END_FIXED as u64..=(END_FIXED + MAX_REASON) as u64).contains(&len) || len > left {
            return Err(format!("length {len}"));
        }
        if len != left {
            return Err(format!("{} bytes after it", left - len));
        }
        let p = read_checked(&mut self.file, len, crc).map_err(|e| e.to_string())??;
        let time = f64::from_le_bytes(p[4..12].try_into().expect("8 bytes"));
        let step = u64::from_le_bytes(p[12..20].try_into().expect("8 bytes"));
        let reason = String::from_utf8_lossy(&p[END_FIXED..]).into_owned();
        let ending = match u32::from_le_bytes(p[..4].try_into().expect("4 bytes")) {
            0 => Ending::Planned,
            1 => Ending::Stopped(reason),
            2 => Ending::Interrupted,
            other => return Err(format!("unknown ending {other}")),
        };
        self.end = Some(RunEnd { ending, time, step });
        Ok(None)
    }
}

/// Reads `len` bytes (already checked against the bytes left in the file) in bounded
/// pieces, so memory grows only with what was read, and checks their CRC; the inner
/// error says what is wrong with them.
fn read_checked(r: &mut impl Read, len: u64, crc: u32) -> std::io::Result<Result<Vec<u8>, &'static str>> {
    let mut out = Vec::new();
    let mut hasher = crc32fast::Hasher::new();
    let mut left = len;
    while left > 0 {
        let k = left.min(CHUNK as u64) as usize;
        let start = out.len();
        out.reserve_exact(k);
        out.resize(start + k, 0);
        if !read_full(r, &mut out[start..])? {
            return Ok(Err("truncated (the run was cut short)"));
        }
        hasher.update(&out[start..]);
        left -= k as u64;
    }
    if hasher.finalize() != crc {
        return Ok(Err("damaged (checksum mismatch)"));
    }
    Ok(Ok(out))
}

/// A whole run read into memory: the intact states and, if the file is damaged or
/// truncated, what is wrong with it.
#[derive(Clone, Debug)]
pub struct Run {
    pub header: RunHeader,
    pub states: Vec<State>,
    pub damage: Option<String>,
    /// The end record; `None` for a run cut short (or a format 1 file).
    pub end: Option<RunEnd>,
}

/// Reads every intact state. Only an unreadable header is an error; damage later in the
/// file is reported in [`Run::damage`].
pub fn read(path: &Path) -> Result<Run> {
    let mut r = RunReader::open(path)?;
    let mut states = Vec::new();
    let damage = loop {
        match r.next_state() {
            Ok(Some(s)) => states.push(s),
            Ok(None) => break None,
            Err(e) => break Some(e.to_string()),
        }
    };
    Ok(Run { header: r.header.clone(), states, damage, end: r.end.clone() })
}

/// Fills `buf`; `false` at an end of file before it is full.
fn read_full(r: &mut impl Read, buf: &mut [u8]) -> std::io::Result<bool> {
    Ok(read_some(r, buf)? == buf.len())
}

/// Reads until `buf` is full or the file ends; the number of bytes read.
fn read_some(r: &mut impl Read, buf: &mut [u8]) -> std::io::Result<usize> {
    let mut got = 0;
    while got < buf.len() {
        match r.read(&mut buf[got..]) {
            Ok(0) => break,
            Ok(k) => got += k,
            Err(e) if e.kind() == std::io::ErrorKind::Interrupted => {}
            Err(e) => return Err(e),
        }
    }
    Ok(got)
}
