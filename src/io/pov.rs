//! POV-Ray scenes, one per stored state (README.md, offline rendering).
//!
//! Each `frame_NNNNNN.pov` holds a camera and two lights, a checkered plane behind the
//! box (without it the glass is invisible), the container as the difference of two
//! `f_rounded_box` isosurfaces in glass, the fluid as the intersection of the inner
//! rounded box with a blob of one `sphere { p, h, 1 }` per particle (threshold 0.9,
//! scaled by 0.99 so that its surface does not coincide with the glass), optionally each
//! particle as a green sphere of radius 0.2 h, and `max_trace_level 15`. The
//! isosurfaces are `contained_by` a box just larger than the glass rather than a sphere:
//! the same surfaces, found faster (much faster for the thin box of a 2D scene).
//!
//! Coordinates: the scene is centred on the box's centre, and z is negated (sphview's
//! frame is right-handed, POV-Ray's left-handed), so the camera on POV-Ray's −z side
//! sees what a viewer on sphview's +z side sees. Everything inside the box turns with the
//! box's angle from the timeline about the z axis, so that gravity points down on screen
//! and the box appears to turn. In 2D the box is given a depth of 3 h (at least twice
//! its corner radius).
//!
//! The materials live in `sphview_materials.inc` beside the .pov files, which users can
//! edit; [`write_materials`] writes it only where there is none.

use crate::io::output::write_atomic;
use crate::sim::params::Params;
use crate::sim::state::State;
use std::io::Write;
use std::path::{Path, PathBuf};

/// The include file the frames read their materials from.
pub const MATERIALS_FILE: &str = "sphview_materials.inc";
/// Its shipped content.
pub const MATERIALS: &str = include_str!("../../assets/sphview_materials.inc");

/// Tangent of half the vertical field of view (for images at least as wide as tall;
/// narrower ones keep this horizontal field of view instead).
const TAN_HALF_FOV: f64 = 0.3;
/// Elevation of the camera above the box's centre in 3D, degrees.
const ELEVATION_3D: f64 = 15.0;

/// `DIR/frame_000042.pov`: numbered in time order.
pub fn frame_path(dir: &Path, index: usize) -> PathBuf {
    dir.join(format!("frame_{index:06}.pov"))
}

/// A POV-Ray perspective camera, `look_at` the origin with `sky` y.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PovCamera {
    pub location: [f64; 3],
}

impl PovCamera {
    /// Where a point (in POV-Ray coordinates) lands in a `width` × `height` image, in
    /// pixels from the top-left corner, as POV-Ray traces it; `None` behind the camera.
    pub fn project(&self, p: [f64; 3], width: u32, height: u32) -> Option<[f64; 2]> {
        let aspect = f64::from(width) / f64::from(height);
        let l = self.location;
        let d = normalise([-l[0], -l[1], -l[2]]);
        let r = normalise(cross([0.0, 1.0, 0.0], d));
        let u = cross(d, r);
        let v = [p[0] - l[0], p[1] - l[1], p[2] - l[2]];
        let depth = dot(v, d);
        if depth <= 0.0 {
            return None;
        }
        let tan_h = TAN_HALF_FOV * aspect.max(1.0);
        let a = dot(v, r) / depth * 0.5 / tan_h;
        let b = dot(v, u) / depth * 0.5 * aspect / tan_h;
        Some([(a + 0.5) * f64::from(width), (0.5 - b) * f64::from(height)])
    }
}

/// What every frame of one run shares: the box, the kernel size and the camera.
#[derive(Clone, Debug)]
pub struct View {
    pub dim: u32,
    /// The box's centre in sphview's frame.
    pub centre: [f64; 3],
    /// Half extents of the box the fluid is in (the glass's inner surface).
    pub half: [f64; 3],
    pub radius: f64,
    /// Glass thickness.
    pub wall: f64,
    pub h: f64,
    pub camera: PovCamera,
}

impl View {
    pub fn new(p: &Params) -> Self {
        let c = &p.container;
        let centre = c.centre.to_f64();
        let mut half = c.half.to_f64();
        let radius = c.radius;
        if p.dim == 2 {
            half[2] = (1.5 * p.h).max(radius);
        }
        let wall = 0.02 * half.iter().copied().fold(f64::INFINITY, f64::min).max(1e-9);
        let outer = half.map(|v| v + wall);
        let reach = 1.06 * (outer[0] * outer[0] + outer[1] * outer[1]).sqrt();
        let distance = reach / TAN_HALF_FOV + outer[2];
        let e = if p.dim == 3 { ELEVATION_3D.to_radians() } else { 0.0 };
        Self {
            dim: p.dim,
            centre,
            half,
            radius,
            wall,
            h: p.h,
            camera: PovCamera { location: [0.0, distance * e.sin(), -distance * e.cos()] },
        }
    }

    /// Half extents of the glass's outer surface.
    pub fn outer_half(&self) -> [f64; 3] {
        self.half.map(|v| v + self.wall)
    }

    /// A point of sphview's box frame in POV-Ray's coordinates, with the box turned by
    /// `angle_deg` about z.
    pub fn to_pov(&self, p: [f64; 3], angle_deg: f64) -> [f64; 3] {
        let q = self.local(p);
        let (s, c) = angle_deg.to_radians().sin_cos();
        [q[0] * c - q[1] * s, q[0] * s + q[1] * c, q[2]]
    }

    /// Centred on the box, z negated, not turned.
    fn local(&self, p: [f64; 3]) -> [f64; 3] {
        let c = self.centre;
        [p[0] - c[0], p[1] - c[1], -(p[2] - c[2])]
    }
}

/// Writes the scene of one state. `caption` goes into the first comment line.
pub fn write_frame(
    w: &mut dyn Write,
    view: &View,
    s: &State,
    angle_deg: f64,
    particles: bool,
    caption: &str,
) -> std::io::Result<()> {
    let outer = view.outer_half();
    let bound = vec(outer.map(|v| 1.01 * v));
    let cam = view.camera.location;
    let distance = norm(cam);
    writeln!(w, "// {caption}")?;
    writeln!(w, "// t = {} s, step {}, {} particles, box angle {angle_deg} deg", s.time, s.step, s.len())?;
    writeln!(w, "#version 3.7;")?;
    writeln!(w, "#include \"functions.inc\"")?;
    writeln!(w, "#include \"{MATERIALS_FILE}\"")?;
    writeln!(w, "global_settings {{ max_trace_level 15 assumed_gamma 1.0 }}")?;
    writeln!(w, "#declare SphAspect = image_width / image_height;")?;
    writeln!(
        w,
        "camera {{ perspective location {} right x * SphAspect up y angle 2 * degrees(atan({TAN_HALF_FOV} * max(SphAspect, 1))) look_at <0, 0, 0> }}",
        vec(cam)
    )?;
    writeln!(w, "light_source {{ {} color rgb 0.8 }}", vec(cam))?;
    writeln!(
        w,
        "light_source {{ {} color rgb 0.5 shadowless }}",
        vec([-0.5 * distance, 0.8 * distance, -0.6 * distance])
    )?;
    writeln!(
        w,
        "plane {{ z, {} texture {{ SphBackgroundTexture scale {} }} }}",
        num(outer[2] + 0.5 * norm([outer[0], outer[1], 0.0])),
        num(0.25 * outer[0].max(outer[1]))
    )?;
    let iso = |w: &mut dyn Write, name: &str, r: f64, half: [f64; 3]| {
        writeln!(
            w,
            "#declare {name} = isosurface {{ function {{ f_rounded_box(x, y, z, {}, {}, {}, {}) }} max_gradient 1 contained_by {{ box {{ -{bound}, {bound} }} }} }}",
            num(r),
            num(half[0]),
            num(half[1]),
            num(half[2]),
        )
    };
    iso(w, "SphInnerBox", view.radius, view.half)?;
    iso(w, "SphOuterBox", view.radius + view.wall, outer)?;
    writeln!(w, "union {{")?;
    writeln!(
        w,
        "  difference {{ object {{ SphOuterBox }} object {{ SphInnerBox }} texture {{ SphGlassTexture }} interior {{ SphGlassInterior }} }}"
    )?;
    if !s.is_empty() {
        writeln!(w, "  intersection {{")?;
        writeln!(w, "    object {{ SphInnerBox }}")?;
        writeln!(w, "    blob {{ threshold 0.9")?;
        let h = num(view.h);
        for &p in &s.pos {
            let q = view.local(p.map(f64::from));
            writeln!(w, "      sphere {{ {}, {h}, 1 }}", vec(q))?;
        }
        writeln!(w, "    }}")?;
        writeln!(w, "    scale 0.99 texture {{ SphFluidTexture }} interior {{ SphFluidInterior }}")?;
        writeln!(w, "  }}")?;
        if particles {
            writeln!(w, "  union {{")?;
            let r = num(0.2 * view.h);
            for &p in &s.pos {
                let q = view.local(p.map(f64::from));
                writeln!(w, "    sphere {{ {}, {r} }}", vec(q))?;
            }
            writeln!(w, "    texture {{ SphParticleTexture }}")?;
            writeln!(w, "  }}")?;
        }
    }
    writeln!(w, "  rotate <0, 0, {}>", num(angle_deg))?;
    writeln!(w, "}}")
}

/// Writes the frame to `path` unless the file already holds exactly this scene, so that
/// unchanged frames keep their time stamp (and `render` knows their images are current).
/// Returns whether the file was written.
pub fn write_frame_file(
    path: &Path,
    view: &View,
    s: &State,
    angle_deg: f64,
    particles: bool,
    caption: &str,
) -> Result<bool, crate::io::IoError> {
    let mut text = Vec::new();
    write_frame(&mut text, view, s, angle_deg, particles, caption).expect("writing to memory cannot fail");
    if std::fs::read(path).is_ok_and(|old| old == text) {
        return Ok(false);
    }
    write_atomic(path, |w| w.write_all(&text))?;
    Ok(true)
}

/// Writes the materials include into `dir` unless one is there (users may have edited
/// it). Returns whether it was written.
pub fn write_materials(dir: &Path) -> Result<bool, crate::io::IoError> {
    let path = dir.join(MATERIALS_FILE);
    if path.exists() {
        return Ok(false);
    }
    write_atomic(&path, |w| w.write_all(MATERIALS.as_bytes()))?;
    Ok(true)
}

fn num(v: f64) -> String {
    let s = format!("{v:.7}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s == "-0" { "0".into() } else { s.into() }
}

fn vec(v: [f64; 3]) -> String {
    format!("<{}, {}, {}>", num(v[0]), num(v[1]), num(v[2]))
}

fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
}

fn norm(a: [f64; 3]) -> f64 {
    dot(a, a).sqrt()
}

fn normalise(a: [f64; 3]) -> [f64; 3] {
    let n = norm(a);
    a.map(|v| v / n)
}
