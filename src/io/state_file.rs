//! One particle state per file, in one of three formats.
//!
//! **bin** (little-endian throughout):
//!
//! | offset | size | field |
//! |---|---|---|
//! | 0 | 8 | magic `SPHSTATE` |
//! | 8 | 4 | format version, u32 = 1 |
//! | 12 | 4 | dimension, u32 (2 or 3) |
//! | 16 | 8 | particle count n, u64 |
//! | 24 | 8 | simulated time, f64 (s) |
//! | 32 | 8 | step, u64 |
//! | 40 | 12 n | positions, f32 x, y, z per particle (z = 0 in 2D) |
//! | 40 + 12 n | 12 n | velocities, f32 × 3 |
//! | 40 + 24 n | 4 n | density, f32 |
//! | 40 + 28 n | 4 n | pressure, f32 |
//!
//! **vtk**: legacy VTK polydata (binary, big-endian as the format requires) with the
//! points as vertices and `velocity`, `density`, `pressure` point data, for ParaView.
//!
//! **csv**: header `x,y,z,vx,vy,vz,density,pressure`, one particle per line.

use crate::io::IoError;
use crate::io::output::write_atomic;
use crate::sim::state::State;
use std::io::Write;
use std::path::{Path, PathBuf};

/// Results of this module.
type Result<T, E = IoError> = std::result::Result<T, E>;

pub const MAGIC: &[u8; 8] = b"SPHSTATE";
pub const VERSION: u32 = 1;
const HEADER: usize = 40;

#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Format {
    #[default]
    Bin,
    Vtk,
    Csv,
}

impl Format {
    pub const ALL: [Format; 3] = [Format::Bin, Format::Vtk, Format::Csv];

    pub fn extension(self) -> &'static str {
        match self {
            Format::Bin => "bin",
            Format::Vtk => "vtk",
            Format::Csv => "csv",
        }
    }
}

/// `DIR/state_000042.EXT`: numbered in time order.
pub fn numbered_path(dir: &Path, index: usize, format: Format) -> PathBuf {
    dir.join(format!("state_{index:06}.{}", format.extension()))
}

pub fn write(path: &Path, s: &State, format: Format) -> Result<()> {
    write_atomic(path, |w| match format {
        Format::Bin => write_bin(w, s),
        Format::Vtk => write_vtk(w, s),
        Format::Csv => write_csv(w, s),
    })
}

pub fn write_bin(w: &mut dyn Write, s: &State) -> std::io::Result<()> {
    w.write_all(MAGIC)?;
    w.write_all(&VERSION.to_le_bytes())?;
    w.write_all(&s.dim.to_le_bytes())?;
    w.write_all(&(s.len() as u64).to_le_bytes())?;
    w.write_all(&s.time.to_le_bytes())?;
    w.write_all(&s.step.to_le_bytes())?;
    for v in s.pos.iter().chain(&s.vel).flatten().chain(&s.density).chain(&s.pressure) {
        w.write_all(&v.to_le_bytes())?;
    }
    Ok(())
}

/// Reads a state written by `write_bin`; a short or damaged file is an error.
pub fn read_bin(bytes: &[u8]) -> Result<State> {
    if bytes.len() < HEADER || &bytes[..8] != MAGIC {
        return Err(IoError::Damaged("not a sphview state file (no SPHSTATE header)".into()));
    }
    let u32_at = |o: usize| u32::from_le_bytes(bytes[o..o + 4].try_into().expect("4 bytes"));
    let u64_at = |o: usize| u64::from_le_bytes(bytes[o..o + 8].try_into().expect("8 bytes"));
    let version = u32_at(8);
    if version != VERSION {
        return Err(IoError::Damaged(format!("state file version {version}, this program reads version {VERSION}")));
    }
    let dim = u32_at(12);
    let n = usize::try_from(u64_at(16)).ok().ok_or_else(|| IoError::Damaged("particle count too large".into()))?;
    let need = n
        .checked_mul(32)
        .and_then(|b| b.checked_add(HEADER))
        .ok_or_else(|| IoError::Damaged("particle count too large".into()))?;
    if bytes.len() != need {
        return Err(IoError::Damaged(format!("state file holds {} bytes, {n} particles need {need}", bytes.len())));
    }
    let time = f64::from_le_bytes(bytes[24..32].try_into().expect("8 bytes"));
    if !(time.is_finite() && time >= 0.0) {
        return Err(IoError::Damaged(format!("the state's time is {time} (not a time ≥ 0)")));
    }
    let floats: Vec<f32> =
        bytes[HEADER..].chunks_exact(4).map(|c| f32::from_le_bytes(c.try_into().expect("4 bytes"))).collect();
    let vec3 = |o: usize| (0..n).map(|i| [floats[o + 3 * i], floats[o + 3 * i + 1], floats[o + 3 * i + 2]]).collect();
    Ok(State {
        dim,
        time,
        step: u64_at(32),
        pos: vec3(0),
        vel: vec3(3 * n),
        density: floats[6 * n..7 * n].to_vec(),
        pressure: floats[7 * n..8 * n].to_vec(),
    })
}

pub fn write_csv(w: &mut dyn Write, s: &State) -> std::io::Result<()> {
    writeln!(w, "x,y,z,vx,vy,vz,density,pressure")?;
    for i in 0..s.len() {
        let (p, v) = (s.pos[i], s.vel[i]);
        writeln!(w, "{},{},{},{},{},{},{},{}", p[0], p[1], p[2], v[0], v[1], v[2], s.density[i], s.pressure[i])?;
    }
    Ok(())
}

pub fn write_vtk(w: &mut dyn Write, s: &State) -> std::io::Result<()> {
    let n = s.len();
    writeln!(w, "# vtk DataFile Version 3.0")?;
    writeln!(w, "sphview state t={} step={}", s.time, s.step)?;
    writeln!(w, "BINARY\nDATASET POLYDATA\nPOINTS {n} float")?;
    let be = |w: &mut dyn Write, v: f32| w.write_all(&v.to_be_bytes());
    for p in &s.pos {
        p.iter().try_for_each(|&c| be(w, c))?;
    }
    writeln!(w, "\nVERTICES {n} {}", 2 * n)?;
    for i in 0..n as u32 {
        w.write_all(&1u32.to_be_bytes())?;
        w.write_all(&i.to_be_bytes())?;
    }
    writeln!(w, "\nPOINT_DATA {n}\nVECTORS velocity float")?;
    for v in &s.vel {
        v.iter().try_for_each(|&c| be(w, c))?;
    }
    for (name, data) in [("density", &s.density), ("pressure", &s.pressure)] {
        writeln!(w, "\nSCALARS {name} float 1\nLOOKUP_TABLE default")?;
        data.iter().try_for_each(|&c| be(w, c))?;
    }
    writeln!(w)
}
