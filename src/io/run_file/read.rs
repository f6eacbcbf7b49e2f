//! Reading a run: the header checked, then the records one by one, stopping at damage.

use super::{
    CHUNK, END_FIXED, END_TAG, Ending, FIXED_HEADER, MAGIC, MAX_REASON, MAX_TEXT, RECORD_HEADER, RECORD_TAG, Result,
    RunEnd, RunHeader, VERSION,
};
use crate::io::state_file;
use crate::io::{IoError, os};
use crate::scene::MAX_PARTICLES;
use crate::sim::state::State;
use std::fs::File;
use std::io::{BufReader, Read, Seek, SeekFrom};
use std::path::{Path, PathBuf};

/// The place of a state's record in a run file, from [`RunReader::mark`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Mark {
    offset: u64,
    index: usize,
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
        let got = read_some(&mut file, &mut fixed).map_err(os("read", &name))?;
        let magic = got.min(MAGIC.len());
        if fixed[..magic] != MAGIC[..magic] {
            return Err(IoError::Damaged(format!("{name}: not a sphview run file (no SPHVRUN header)")));
        }
        if got < FIXED_HEADER {
            return Err(IoError::Damaged(format!(
                "{name}: run file cut short inside its header ({got} of its first {FIXED_HEADER} bytes)"
            )));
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
    /// [`Self::end`]); else the warning that it was cut short (or a writer has not
    /// finished it: the file cannot tell), naming the time of the last state. Format 1
    /// files record no end and get no warning.
    pub fn cut_short(&self) -> Option<String> {
        if self.end.is_some() || self.header.format_version < 2 {
            return None;
        }
        Some(match self.last_time {
            Some(t) => format!(
                "the run was cut short at t = {t:.4} s, or is still being written (no end record after state {})",
                self.index - 1
            ),
            None => "the run was cut short before its first state, or is still being written (no end record)".into(),
        })
    }

    /// Where the next state's record starts: [`Self::seek`] reads it again later.
    pub fn mark(&self) -> Mark {
        Mark { offset: self.offset, index: self.index }
    }

    /// Goes to a mark this reader gave, so the next state read is the one after it
    /// (a viewer seeking in a run it does not hold in memory).
    pub fn seek(&mut self, m: Mark) -> Result<()> {
        let name = self.path.display().to_string();
        self.file.seek(SeekFrom::Start(m.offset)).map_err(os("read", &name))?;
        (self.offset, self.index, self.done) = (m.offset, m.index, false);
        Ok(())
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
