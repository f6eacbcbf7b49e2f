//! A stored run: the scene and the program version, then the states one after another,
//! each checked on its own, so that a run cut short or damaged keeps every state before
//! the damage readable.
//!
//! The file is written while the simulation runs: the header first, then each state
//! appended and flushed as it is produced. There is no index or trailer, so a run that
//! is killed leaves a valid file of the states it had written (and at most one partial
//! record at the end, which the reader reports and ignores).
//!
//! **Header** (little-endian throughout):
//!
//! | offset | size | field |
//! |---|---|---|
//! | 0 | 8 | magic `SPHVRUN\n` |
//! | 8 | 4 | format version, u32 = 1 |
//! | 12 | 4 | dimension, u32 (2 or 3) |
//! | 16 | 8 | particle count n, u64 |
//! | 24 | 4 | length a of the program version, u32 |
//! | 28 | 4 | length b of the scene text, u32 |
//! | 32 | a | program version (`CARGO_PKG_VERSION` of the writer), UTF-8 |
//! | 32 + a | b | the scene file's TOML text as it was read, UTF-8 |
//! | 32 + a + b | 4 | CRC-32 (IEEE) of bytes 0 .. 32 + a + b |
//!
//! **State record**, repeated until the end of the file:
//!
//! | offset | size | field |
//! |---|---|---|
//! | 0 | 4 | tag `STAT` |
//! | 4 | 8 | payload length L, u64 (= 40 + 32 n) |
//! | 12 | 4 | CRC-32 (IEEE) of the payload |
//! | 16 | L | the state in the `bin` layout of [`crate::io::state_file`] |
//!
//! A record whose tag, length, checksum or payload does not match is damage: reading
//! stops there with an error that names the state index and byte offset, and the states
//! before it are returned.

use crate::io::state_file;
use crate::sim::state::State;
use anyhow::{Context, bail};
use std::fs::File;
use std::io::{BufReader, BufWriter, Read, Write};
use std::path::{Path, PathBuf};

pub const MAGIC: &[u8; 8] = b"SPHVRUN\n";
pub const VERSION: u32 = 1;
pub const RECORD_TAG: &[u8; 4] = b"STAT";
/// The name of the run file inside a run folder.
pub const FILE_NAME: &str = "run.sphrun";
const FIXED_HEADER: usize = 32;
const RECORD_HEADER: usize = 16;
/// Largest scene text or version string accepted in a header.
const MAX_TEXT: u32 = 64 << 20;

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

/// `DIR/run.sphrun` for a folder, or the path itself when it names a file.
pub fn locate(path: &Path) -> PathBuf {
    if path.is_dir() { path.join(FILE_NAME) } else { path.to_path_buf() }
}

/// Appends states to a new run file.
pub struct RunWriter {
    file: BufWriter<File>,
    path: PathBuf,
    particles: usize,
    dim: u32,
    written: usize,
}

impl RunWriter {
    /// Creates (or replaces) the file and writes its header.
    pub fn create(path: &Path, scene: &str, dim: u32, particles: usize) -> anyhow::Result<Self> {
        let file = File::create(path).with_context(|| format!("cannot create {}", path.display()))?;
        let mut w = Self { file: BufWriter::new(file), path: path.to_path_buf(), particles, dim, written: 0 };
        let header = encode_header(scene, dim, particles as u64)?;
        w.put(&header)?;
        Ok(w)
    }

    /// Appends one state and flushes it to the file.
    pub fn append(&mut self, s: &State) -> anyhow::Result<()> {
        if s.len() != self.particles || s.dim != self.dim {
            bail!(
                "{}: state of {} particles in {}D does not match the run's {} in {}D",
                self.path.display(),
                s.len(),
                s.dim,
                self.particles,
                self.dim
            );
        }
        let mut payload = Vec::with_capacity(40 + 32 * s.len());
        state_file::write_bin(&mut payload, s).expect("writing to memory cannot fail");
        let mut record = Vec::with_capacity(RECORD_HEADER + payload.len());
        record.extend_from_slice(RECORD_TAG);
        record.extend_from_slice(&(payload.len() as u64).to_le_bytes());
        record.extend_from_slice(&crc32fast::hash(&payload).to_le_bytes());
        record.extend_from_slice(&payload);
        self.put(&record)?;
        self.written += 1;
        Ok(())
    }

    /// States appended so far.
    pub fn written(&self) -> usize {
        self.written
    }

    pub fn path(&self) -> &Path {
        &self.path
    }

    fn put(&mut self, bytes: &[u8]) -> anyhow::Result<()> {
        self.file
            .write_all(bytes)
            .and_then(|_| self.file.flush())
            .with_context(|| format!("cannot write {}", self.path.display()))
    }
}

fn encode_header(scene: &str, dim: u32, particles: u64) -> anyhow::Result<Vec<u8>> {
    let version = env!("CARGO_PKG_VERSION");
    let len = |s: &str| u32::try_from(s.len()).ok().filter(|&l| l <= MAX_TEXT);
    let (Some(a), Some(b)) = (len(version), len(scene)) else {
        bail!("the scene text is too long for a run file ({} bytes)", scene.len());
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
    /// Byte offset of the next record.
    offset: u64,
    /// Index of the next state.
    index: usize,
    /// Set once damage or the end has been met.
    done: bool,
}

impl RunReader {
    /// Opens a run file and checks its header.
    pub fn open(path: &Path) -> anyhow::Result<Self> {
        let name = path.display();
        let file = File::open(path).with_context(|| format!("cannot open {name}"))?;
        let mut file = BufReader::new(file);
        let mut fixed = [0u8; FIXED_HEADER];
        let full = read_full(&mut file, &mut fixed).with_context(|| format!("cannot read {name}"))?;
        if !full || &fixed[..8] != MAGIC {
            bail!("{name}: not a sphview run file (no SPHVRUN header)");
        }
        let u32_at = |o: usize| u32::from_le_bytes(fixed[o..o + 4].try_into().expect("4 bytes"));
        let format_version = u32_at(8);
        if format_version != VERSION {
            bail!("{name}: run file format version {format_version}, this program reads {VERSION}");
        }
        let dim = u32_at(12);
        let particles = u64::from_le_bytes(fixed[16..24].try_into().expect("8 bytes"));
        let (a, b) = (u32_at(24), u32_at(28));
        if a > MAX_TEXT || b > MAX_TEXT {
            bail!("{name}: damaged run file header (text lengths {a}, {b})");
        }
        let mut texts = vec![0u8; a as usize + b as usize + 4];
        if !read_full(&mut file, &mut texts).with_context(|| format!("cannot read {name}"))? {
            bail!("{name}: run file header is truncated");
        }
        let (body, crc) = texts.split_at(texts.len() - 4);
        let mut hasher = crc32fast::Hasher::new();
        hasher.update(&fixed);
        hasher.update(body);
        if hasher.finalize().to_le_bytes() != crc {
            bail!("{name}: run file header is damaged (checksum mismatch)");
        }
        let text = |bytes: &[u8], what: &str| {
            String::from_utf8(bytes.to_vec()).with_context(|| format!("{name}: the {what} in the header is not UTF-8"))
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
            offset: (FIXED_HEADER + texts.len()) as u64,
            index: 0,
            done: false,
        })
    }

    pub fn header(&self) -> &RunHeader {
        &self.header
    }

    /// The next state; `None` at a clean end of file; an error at damage (then `None`
    /// for ever after).
    pub fn next_state(&mut self) -> anyhow::Result<Option<State>> {
        if self.done {
            return Ok(None);
        }
        let result = self.read_record();
        if !matches!(result, Ok(Some(_))) {
            self.done = true;
        }
        result
    }

    fn read_record(&mut self) -> anyhow::Result<Option<State>> {
        let (name, i, at) = (self.path.display(), self.index, self.offset);
        let damaged = |why: String| anyhow::anyhow!("{name}: state {i} at byte {at}: {why}");
        let mut head = [0u8; RECORD_HEADER];
        let got = read_some(&mut self.file, &mut head).with_context(|| format!("cannot read {name}"))?;
        if got == 0 {
            return Ok(None);
        }
        if got < RECORD_HEADER {
            return Err(damaged("truncated (the run was cut short)".into()));
        }
        if &head[..4] != RECORD_TAG {
            return Err(damaged("damaged (no STAT record tag)".into()));
        }
        let len = u64::from_le_bytes(head[4..12].try_into().expect("8 bytes"));
        // The particle count comes from the file: checked, so a damaged header cannot
        // overflow the arithmetic or ask for more memory than the file holds.
        let Some(expected) = self.header.particles.checked_mul(32).and_then(|b| b.checked_add(40)) else {
            return Err(damaged(format!("damaged (a particle count of {})", self.header.particles)));
        };
        let left = self.file.get_ref().metadata().map_or(u64::MAX, |m| m.len()).saturating_sub(self.offset);
        if len == expected && len + RECORD_HEADER as u64 > left {
            return Err(damaged("truncated (the run was cut short)".into()));
        }
        if len != expected {
            return Err(damaged(format!(
                "damaged (record length {len}, {} particles need {expected})",
                self.header.particles
            )));
        }
        let crc = u32::from_le_bytes(head[12..16].try_into().expect("4 bytes"));
        let len = usize::try_from(len).map_err(|_| damaged("too large for this machine".into()))?;
        let mut payload = vec![0u8; len];
        if !read_full(&mut self.file, &mut payload).with_context(|| format!("cannot read {name}"))? {
            return Err(damaged("truncated (the run was cut short)".into()));
        }
        if crc32fast::hash(&payload) != crc {
            return Err(damaged("damaged (checksum mismatch)".into()));
        }
        let state = state_file::read_bin(&payload).map_err(|e| damaged(format!("{e:#}")))?;
        if state.dim != self.header.dim {
            return Err(damaged(format!("a {}D state in a {}D run", state.dim, self.header.dim)));
        }
        self.offset += (RECORD_HEADER + len) as u64;
        self.index += 1;
        Ok(Some(state))
    }
}

/// A whole run read into memory: the intact states and, if the file is damaged or
/// truncated, what is wrong with it.
#[derive(Clone, Debug)]
pub struct Run {
    pub header: RunHeader,
    pub states: Vec<State>,
    pub damage: Option<String>,
}

/// Reads every intact state. Only an unreadable header is an error; damage later in the
/// file is reported in [`Run::damage`].
pub fn read(path: &Path) -> anyhow::Result<Run> {
    let mut r = RunReader::open(path)?;
    let mut states = Vec::new();
    let damage = loop {
        match r.next_state() {
            Ok(Some(s)) => states.push(s),
            Ok(None) => break None,
            Err(e) => break Some(format!("{e:#}")),
        }
    };
    Ok(Run { header: r.header.clone(), states, damage })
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
