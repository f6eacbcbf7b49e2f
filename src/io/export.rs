//! Exports of stored states to formats other tools read, one file per state:
//!
//! - **vtk**: legacy VTK polydata (see [`crate::io::state_file`]) as `state_NNNNNN.vtk`,
//!   plus `states.vtk.series`, the JSON file-series index ParaView (5.5 and later) opens
//!   with the states' simulated times;
//! - **vtu**: VTK XML unstructured grids (one vertex cell per particle, raw appended
//!   little-endian data, `velocity`, `density`, `pressure` point data) as
//!   `state_NNNNNN.vtu`, plus `states.pvd`, the ParaView collection with the times;
//! - **ply**: binary little-endian PLY with one vertex per particle and the properties
//!   `x y z vx vy vz density pressure` (float), for Blender and MeshLab;
//! - **csv**: a header `x,y,z,vx,vy,vz,density,pressure`, one particle per line.

use crate::io::output::write_atomic;
use crate::io::state_file;
use crate::sim::state::State;
use std::io::Write;
use std::path::{Path, PathBuf};

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ExportFormat {
    Vtk,
    Vtu,
    Ply,
    Csv,
}

impl ExportFormat {
    pub const ALL: [ExportFormat; 4] = [ExportFormat::Vtk, ExportFormat::Vtu, ExportFormat::Ply, ExportFormat::Csv];

    pub fn extension(self) -> &'static str {
        match self {
            ExportFormat::Vtk => "vtk",
            ExportFormat::Vtu => "vtu",
            ExportFormat::Ply => "ply",
            ExportFormat::Csv => "csv",
        }
    }
}

/// `DIR/state_000042.EXT`.
pub fn state_path(dir: &Path, index: usize, format: ExportFormat) -> PathBuf {
    dir.join(format!("state_{index:06}.{}", format.extension()))
}

/// Writes one state in `format`.
pub fn write_state(path: &Path, s: &State, format: ExportFormat) -> Result<(), crate::io::IoError> {
    write_atomic(path, |w| match format {
        ExportFormat::Vtk => state_file::write_vtk(w, s),
        ExportFormat::Vtu => write_vtu(w, s),
        ExportFormat::Ply => write_ply(w, s),
        ExportFormat::Csv => state_file::write_csv(w, s),
    })
}

/// Writes the index of a series (`states.vtk.series` or `states.pvd`) for the formats
/// that have one; `entries` are (file name, simulated time). Returns its path.
pub fn write_index(
    dir: &Path,
    format: ExportFormat,
    entries: &[(String, f64)],
) -> Result<Option<PathBuf>, crate::io::IoError> {
    let path = match format {
        ExportFormat::Vtk => dir.join("states.vtk.series"),
        ExportFormat::Vtu => dir.join("states.pvd"),
        ExportFormat::Ply | ExportFormat::Csv => return Ok(None),
    };
    write_atomic(&path, |w| match format {
        ExportFormat::Vtk => {
            writeln!(w, "{{\n  \"file-series-version\": \"1.0\",\n  \"files\": [")?;
            for (i, (name, t)) in entries.iter().enumerate() {
                let comma = if i + 1 < entries.len() { "," } else { "" };
                writeln!(w, "    {{ \"name\": \"{name}\", \"time\": {t:e} }}{comma}")?;
            }
            writeln!(w, "  ]\n}}")
        }
        _ => {
            writeln!(w, "<?xml version=\"1.0\"?>")?;
            writeln!(w, "<VTKFile type=\"Collection\" version=\"1.0\" byte_order=\"LittleEndian\">\n  <Collection>")?;
            for (name, t) in entries {
                writeln!(w, "    <DataSet timestep=\"{t:e}\" group=\"\" part=\"0\" file=\"{name}\"/>")?;
            }
            writeln!(w, "  </Collection>\n</VTKFile>")
        }
    })?;
    Ok(Some(path))
}

pub fn write_ply(w: &mut dyn Write, s: &State) -> std::io::Result<()> {
    writeln!(w, "ply\nformat binary_little_endian 1.0")?;
    writeln!(w, "comment sphview {} state", env!("CARGO_PKG_VERSION"))?;
    writeln!(w, "comment time {} step {}", s.time, s.step)?;
    writeln!(w, "element vertex {}", s.len())?;
    for p in ["x", "y", "z", "vx", "vy", "vz", "density", "pressure"] {
        writeln!(w, "property float {p}")?;
    }
    writeln!(w, "end_header")?;
    for i in 0..s.len() {
        let (p, v) = (s.pos[i], s.vel[i]);
        for x in p.iter().chain(&v).chain([&s.density[i], &s.pressure[i]]) {
            w.write_all(&x.to_le_bytes())?;
        }
    }
    Ok(())
}

pub fn write_vtu(w: &mut dyn Write, s: &State) -> std::io::Result<()> {
    let n = s.len();
    // Each appended array is a u64 byte count followed by the data.
    let floats = |k: usize| 8 + 4 * k * n;
    let ints = 8 + 8 * n;
    let sizes = [
        ("Points", floats(3)),
        ("velocity", floats(3)),
        ("density", floats(1)),
        ("pressure", floats(1)),
        ("connectivity", ints),
        ("offsets", ints),
        ("types", 8 + n),
    ];
    let mut offsets = [0usize; 7];
    for k in 1..offsets.len() {
        offsets[k] = offsets[k - 1] + sizes[k - 1].1;
    }
    writeln!(w, "<?xml version=\"1.0\"?>")?;
    writeln!(
        w,
        "<VTKFile type=\"UnstructuredGrid\" version=\"1.0\" byte_order=\"LittleEndian\" header_type=\"UInt64\">"
    )?;
    writeln!(w, "  <UnstructuredGrid>")?;
    writeln!(w, "    <FieldData>")?;
    writeln!(
        w,
        "      <DataArray type=\"Float64\" Name=\"TimeValue\" NumberOfTuples=\"1\" format=\"ascii\">{:e}</DataArray>",
        s.time
    )?;
    writeln!(w, "    </FieldData>")?;
    writeln!(w, "    <Piece NumberOfPoints=\"{n}\" NumberOfCells=\"{n}\">")?;
    let array = |w: &mut dyn Write, ty: &str, name: &str, comps: usize, offset: usize| {
        writeln!(
            w,
            "        <DataArray type=\"{ty}\" Name=\"{name}\" NumberOfComponents=\"{comps}\" format=\"appended\" offset=\"{offset}\"/>"
        )
    };
    writeln!(w, "      <PointData Vectors=\"velocity\" Scalars=\"density\">")?;
    array(w, "Float32", "velocity", 3, offsets[1])?;
    array(w, "Float32", "density", 1, offsets[2])?;
    array(w, "Float32", "pressure", 1, offsets[3])?;
    writeln!(w, "      </PointData>")?;
    writeln!(w, "      <Points>")?;
    array(w, "Float32", "Points", 3, offsets[0])?;
    writeln!(w, "      </Points>")?;
    writeln!(w, "      <Cells>")?;
    array(w, "Int64", "connectivity", 1, offsets[4])?;
    array(w, "Int64", "offsets", 1, offsets[5])?;
    array(w, "UInt8", "types", 1, offsets[6])?;
    writeln!(w, "      </Cells>")?;
    writeln!(w, "    </Piece>")?;
    writeln!(w, "  </UnstructuredGrid>")?;
    write!(w, "  <AppendedData encoding=\"raw\">\n   _")?;
    let len = |w: &mut dyn Write, k: usize| w.write_all(&((k - 8) as u64).to_le_bytes());
    let f32s = |w: &mut dyn Write, v: &mut dyn Iterator<Item = &f32>| -> std::io::Result<()> {
        for x in v {
            w.write_all(&x.to_le_bytes())?;
        }
        Ok(())
    };
    len(w, sizes[0].1)?;
    f32s(w, &mut s.pos.iter().flatten())?;
    len(w, sizes[1].1)?;
    f32s(w, &mut s.vel.iter().flatten())?;
    len(w, sizes[2].1)?;
    f32s(w, &mut s.density.iter())?;
    len(w, sizes[3].1)?;
    f32s(w, &mut s.pressure.iter())?;
    len(w, sizes[4].1)?;
    (0..n as i64).try_for_each(|i| w.write_all(&i.to_le_bytes()))?;
    len(w, sizes[5].1)?;
    (1..=n as i64).try_for_each(|i| w.write_all(&i.to_le_bytes()))?;
    len(w, sizes[6].1)?;
    // VTK_VERTEX = 1.
    w.write_all(&vec![1u8; n])?;
    writeln!(w, "\n  </AppendedData>\n</VTKFile>")
}

/// Surfels as binary little-endian PLY: position, normal, splat radius and the field
/// value per vertex (MeshLab and CloudCompare read the normals).
pub fn write_surfels_ply(w: &mut dyn Write, surfels: &[crate::surface::Surfel]) -> std::io::Result<()> {
    writeln!(w, "ply\nformat binary_little_endian 1.0")?;
    writeln!(w, "comment sphview {} surfels", env!("CARGO_PKG_VERSION"))?;
    writeln!(w, "element vertex {}", surfels.len())?;
    for p in ["x", "y", "z", "nx", "ny", "nz", "radius", "value"] {
        writeln!(w, "property float {p}")?;
    }
    writeln!(w, "end_header")?;
    for s in surfels {
        for x in s.pos.iter().chain(&s.normal).chain([&s.radius, &s.value]) {
            w.write_all(&x.to_le_bytes())?;
        }
    }
    Ok(())
}
