//! Scene text for the tests, written table by table instead of copied whole: a unit box
//! to start from, the presets most tests share, and the shipped scenes.

use sphview::scene::Scene;
use std::path::{Path, PathBuf};

/// A TOML value as a scene file writes it. Floats keep every digit (`{:?}` round-trips
/// and always writes a float: `0.0`, not `0`).
pub trait Value {
    fn toml(&self) -> String;
}

impl Value for f64 {
    fn toml(&self) -> String {
        format!("{self:?}")
    }
}

impl Value for u32 {
    fn toml(&self) -> String {
        self.to_string()
    }
}

/// Integer literals (`seed = 7`).
impl Value for i32 {
    fn toml(&self) -> String {
        self.to_string()
    }
}

impl Value for bool {
    fn toml(&self) -> String {
        self.to_string()
    }
}

/// A string value (quoted).
impl Value for &str {
    fn toml(&self) -> String {
        format!("{self:?}")
    }
}

impl Value for &[f64] {
    fn toml(&self) -> String {
        format!("[{}]", self.iter().map(Value::toml).collect::<Vec<_>>().join(", "))
    }
}

impl<const N: usize> Value for [f64; N] {
    fn toml(&self) -> String {
        self.as_slice().toml()
    }
}

/// Keyframes `[[t, x], …]` (gravity, box angle).
impl<const N: usize> Value for [[f64; 2]; N] {
    fn toml(&self) -> String {
        format!("[{}]", self.iter().map(Value::toml).collect::<Vec<_>>().join(", "))
    }
}

/// TOML written out as is: inline tables such as an equation of state.
pub struct Raw(pub String);

impl Value for Raw {
    fn toml(&self) -> String {
        self.0.clone()
    }
}

/// `{ kind = "linear", k }`.
pub fn linear(k: f64) -> Raw {
    Raw(format!("{{ kind = \"linear\", k = {} }}", k.toml()))
}

/// `{ kind = "laplacian", mu }`.
pub fn laplacian(mu: f64) -> Raw {
    Raw(format!("{{ kind = \"laplacian\", mu = {} }}", mu.toml()))
}

/// One table: `name` "" for the top level, `array` for `[[name]]`.
struct Table {
    name: String,
    array: bool,
    entries: Vec<(String, String)>,
}

impl Table {
    fn set(&mut self, key: &str, value: String) {
        match self.entries.iter_mut().find(|(k, _)| k == key) {
            Some(e) => e.1 = value,
            None => self.entries.push((key.to_string(), value)),
        }
    }
}

/// A scene file under construction; keys are set by their dotted path ("sph.h").
pub struct SceneToml {
    tables: Vec<Table>,
}

impl SceneToml {
    /// `dimension`, a 1 s duration and a unit box rounded by 0.05; nothing else.
    pub fn new(dim: u32) -> Self {
        let zeros = vec![0.0; dim as usize];
        let ones = vec![1.0; dim as usize];
        SceneToml { tables: Vec::new() }
            .set("dimension", dim)
            .set("duration", 1.0)
            .set("container.min", zeros.as_slice())
            .set("container.max", ones.as_slice())
            .set("container.corner_radius", 0.05)
    }

    /// Sets (or replaces) `path` = `value`; the last dot separates table and key.
    pub fn set(mut self, path: &str, value: impl Value) -> Self {
        let (table, key) = path.rsplit_once('.').unwrap_or(("", path));
        let at = match self.tables.iter().position(|t| t.name == table && !t.array) {
            Some(i) => i,
            None => {
                self.tables.push(Table { name: table.to_string(), array: false, entries: Vec::new() });
                self.tables.len() - 1
            }
        };
        self.tables[at].set(key, value.toml());
        self
    }

    /// Starts a new `[[array]]` table (a shape, a central force); `last` fills it.
    pub fn add(mut self, array: &str) -> Self {
        self.tables.push(Table { name: array.to_string(), array: true, entries: Vec::new() });
        self
    }

    /// Sets `key` in the table `add` started last.
    pub fn last(mut self, key: &str, value: impl Value) -> Self {
        match self.tables.iter_mut().rev().find(|t| t.array) {
            Some(t) => t.set(key, value.toml()),
            None => panic!("`last({key})` before any `add`"),
        }
        self
    }

    /// A block of fluid from `min` to `max`.
    pub fn block(self, min: &[f64], max: &[f64]) -> Self {
        self.add("fluid.block").last("min", min).last("max", max)
    }

    /// A ball of fluid.
    pub fn ball(self, centre: &[f64], radius: f64) -> Self {
        self.add("fluid.ball").last("centre", centre).last("radius", radius)
    }

    /// The file: top-level keys first, then the tables in the order they were started.
    pub fn text(&self) -> String {
        let mut out = String::new();
        let top = self.tables.iter().filter(|t| t.name.is_empty());
        for t in top.chain(self.tables.iter().filter(|t| !t.name.is_empty())) {
            match (t.name.as_str(), t.array) {
                ("", _) => {}
                (n, false) => out.push_str(&format!("[{n}]\n")),
                (n, true) => out.push_str(&format!("[[{n}]]\n")),
            }
            for (k, v) in &t.entries {
                out.push_str(&format!("{k} = {v}\n"));
            }
        }
        out
    }

    /// The parsed scene; a scene the test got wrong fails with its text.
    pub fn scene(&self, name: &str) -> Scene {
        let text = self.text();
        match Scene::parse(&text, name) {
            Ok(s) => s,
            Err(e) => panic!("test scene {name}: {e}\n{text}"),
        }
    }
}

/// A unit box in zero gravity with no speed cap: the fluid moves only by its own forces.
pub fn still(dim: u32) -> SceneToml {
    SceneToml::new(dim).set("v_max", "off").set("timeline.gravity", [[0.0, 0.0]])
}

/// A unit box under gravity with the stiff wall of the product scenes (K = 500 000,
/// ξ = 0.2) and water's rest density: fluid resting on the floor.
pub fn resting(dim: u32) -> SceneToml {
    SceneToml::new(dim)
        .set("fluid.rest_density", 1000.0)
        .set("wall.stiffness", 500000.0)
        .set("wall.damping_ratio", 0.2)
        .set("timeline.gravity", [[0.0, 9.81]])
}

/// scenes/ in the package.
pub fn shipped_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes")
}

/// A shipped scene by file name ("thesis-3d.toml").
pub fn shipped(name: &str) -> Scene {
    match Scene::load(&shipped_dir().join(name)) {
        Ok(s) => s,
        Err(e) => panic!("shipped scene {name}: {e}"),
    }
}

/// A 2D DFSPH blob clear of the walls, no gravity (the momentum tests, CPU and GPU).
pub fn dfsph_blob() -> Scene {
    SceneToml::new(2)
        .set("duration", 4.0)
        .set("dt", 0.001)
        .set("v_max", "off")
        .set("container.max", [1.0, 1.0])
        .set("fluid.spacing", 0.01)
        .set("fluid.rest_density", 1000.0)
        .block(&[0.4, 0.4], &[0.6, 0.6])
        .set("sph.h", 0.013)
        .set("sph.kernel", "bspline")
        .set("sph.solver", "dfsph")
        .set("sph.viscosity", laplacian(0.001))
        .set("timeline.gravity", [[0.0, 0.0]])
        .scene("dfsph blob")
}

/// The times at which [`dfsph_keyframes`]'s timeline turns corners: gravity
/// 9.81 → 5 → 9.81 m/s², the box from 0° to 3°, a central force from 0.041 s on.
pub const KEYFRAMES: [f64; 4] = [0.0137, 0.0229, 0.0311, 0.041];

/// A 2D DFSPH column (0.2 × 0.2 m, 1 cm, 400 particles, dt at most 4 ms) under a timeline
/// that turns corners between the steps' ends ([`KEYFRAMES`]), for 0.05 s.
pub fn dfsph_keyframes() -> Scene {
    let [g, a, b, c] = KEYFRAMES;
    SceneToml::new(2)
        .set("duration", 0.05)
        .set("dt", 0.004)
        .set("v_max", "off")
        .set("container.max", [0.4, 0.4])
        .set("container.corner_radius", 0.0)
        .set("fluid.spacing", 0.01)
        .set("fluid.rest_density", 1000.0)
        .block(&[0.0, 0.0], &[0.2, 0.2])
        .set("sph.h", 0.013)
        .set("sph.kernel", "bspline")
        .set("sph.solver", "dfsph")
        .set("sph.viscosity", laplacian(0.001))
        .set("timeline.gravity", [[0.0, 9.81], [g, 5.0], [b, 9.81]])
        .set("timeline.box_angle", [[0.0, 0.0], [a, 3.0]])
        .add("timeline.central_force")
        .last("start", c)
        .last("end", 1.0)
        .last("force", 1e-3)
        .last("radius", 0.1)
        .last("centre", [0.1, 0.1].as_slice())
        .scene("dfsph keyframes")
}

/// The central force's friction μ_f of [`dfsph_sliding_blob`], per step of its dt.
pub const FRICTION: f64 = 0.01;

/// [`dfsph_blob`] sliding at 2 m/s without gravity inside a central force of no pull
/// whose friction [`FRICTION`] covers the box: the blob's mean velocity after t is
/// 2 (1 − μ_f)^(t / dt) m/s, the scene's dt being 10 ms, whatever the steps' lengths
/// (CFL-bound, 2 ms at first).
pub fn dfsph_sliding_blob() -> Scene {
    SceneToml::new(2)
        .set("duration", 0.1)
        .set("dt", 0.01)
        .set("v_max", "off")
        .set("container.max", [1.0, 1.0])
        .set("fluid.spacing", 0.01)
        .set("fluid.rest_density", 1000.0)
        .block(&[0.2, 0.4], &[0.4, 0.6])
        .last("velocity", [2.0, 0.0].as_slice())
        .set("sph.h", 0.013)
        .set("sph.kernel", "bspline")
        .set("sph.solver", "dfsph")
        .set("sph.viscosity", laplacian(0.001))
        .set("timeline.gravity", [[0.0, 0.0]])
        .add("timeline.central_force")
        .last("start", 0.0)
        .last("end", 1.0)
        .last("force", 0.0)
        .last("radius", 2.0)
        .last("centre", [0.5, 0.5].as_slice())
        .last("friction", FRICTION)
        .scene("dfsph sliding blob")
}

/// `n` pseudo-random 2D velocities of about 1 cm/s with zero mean.
pub fn zero_mean_kicks(n: usize) -> Vec<[f64; 2]> {
    let kick = |i: usize, a: f64| 0.02 * ((i as f64 * a).sin() * 43_758.545).fract();
    let mut v: Vec<[f64; 2]> = (0..n).map(|i| [kick(i, 12.9898), kick(i, 78.233)]).collect();
    for a in 0..2 {
        let mean = v.iter().map(|u| u[a]).sum::<f64>() / n as f64;
        v.iter_mut().for_each(|u| u[a] -= mean);
    }
    v
}
