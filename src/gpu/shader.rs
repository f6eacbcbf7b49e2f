//! WGSL modules assembled from shared files: each shared file is an [`Include`] that
//! names the includes it uses itself, a stage's [`ShaderSource`] names only those its
//! own file uses, and the text is every include once, in dependency order, then the
//! stage's file. The compute stages' overrides come from the scene's [`Specialisation`].
//! The viewer's shaders (src/view/render/) are assembled the same way, and all are
//! validated by naga in tests/gpu/shaders.rs.

use crate::scene::KernelSet;
use crate::sim::params::Params;
use crate::sim::plan::{Features, Plan, ViscosityTerm};

/// A shared WGSL file and the shared files it uses.
#[derive(Debug)]
pub struct Include {
    pub name: &'static str,
    pub text: &'static str,
    pub needs: &'static [&'static Include],
}

/// The specialisation constants, the uniform structs and the split-dispatch index.
pub const COMMON: Include =
    Include { name: "common.wgsl", text: include_str!("../../shaders/common.wgsl"), needs: &[] };
pub const KERNELS: Include =
    Include { name: "kernels.wgsl", text: include_str!("../../shaders/kernels.wgsl"), needs: &[&COMMON] };
pub const CONTAINER: Include =
    Include { name: "container.wgsl", text: include_str!("../../shaders/container.wgsl"), needs: &[&COMMON] };
pub const NEIGHBOURS: Include =
    Include { name: "neighbours.wgsl", text: include_str!("../../shaders/neighbours.wgsl"), needs: &[&COMMON] };
/// A workgroup's tree reduction of f32 values.
pub const REDUCE: Include =
    Include { name: "reduce.wgsl", text: include_str!("../../shaders/reduce.wgsl"), needs: &[&COMMON] };
/// The walk over a neighbour list (its stage declares the lists).
pub const WALK: Include =
    Include { name: "walk.wgsl", text: include_str!("../../shaders/walk.wgsl"), needs: &[&COMMON, &NEIGHBOURS] };
/// The incompressible solver's walls as mirror images.
pub const GHOSTS: Include =
    Include { name: "ghosts.wgsl", text: include_str!("../../shaders/ghosts.wgsl"), needs: &[&COMMON] };
pub const WALL: Include =
    Include { name: "wall.wgsl", text: include_str!("../../shaders/wall.wgsl"), needs: &[&COMMON, &CONTAINER] };
pub const FIELD: Include =
    Include { name: "field.wgsl", text: include_str!("../../shaders/field.wgsl"), needs: &[&COMMON, &NEIGHBOURS] };
/// `struct Surfel`, which the surface passes write and the viewer's splats read.
pub const SURFEL: Include =
    Include { name: "surfel.wgsl", text: include_str!("../../shaders/surfel.wgsl"), needs: &[] };
pub const SURFELS: Include =
    Include { name: "surfels.wgsl", text: include_str!("../../shaders/surfels.wgsl"), needs: &[&SURFEL] };
/// The density stage's file, whose functions its subgroup variant shares.
pub const DENSITY: Include = Include {
    name: "density.wgsl",
    text: include_str!("../../shaders/density.wgsl"),
    needs: &[&COMMON, &KERNELS, &NEIGHBOURS, &WALL],
};
/// Density's packed outputs for forces, bound by density itself (bindings 10–13).
pub const DENSITY_OUT: Include =
    Include { name: "density_out.wgsl", text: include_str!("../../shaders/density_out.wgsl"), needs: &[] };
/// Density's outputs where a stage binds fewer storage buffers: `pack` writes the rest.
pub const DENSITY_OUT_SPLIT: Include =
    Include { name: "density_out_split.wgsl", text: include_str!("../../shaders/density_out_split.wgsl"), needs: &[] };
/// The prefix sum's file, whose bindings its subgroup variant shares.
pub const PREFIX_SUM: Include =
    Include { name: "prefix_sum.wgsl", text: include_str!("../../shaders/prefix_sum.wgsl"), needs: &[&COMMON] };

/// A shader: the file it is written in and the includes that file uses directly.
#[derive(Clone, Copy, Debug)]
pub struct ShaderSource {
    pub name: &'static str,
    pub includes: &'static [&'static Include],
    pub body: &'static str,
}

impl ShaderSource {
    /// Every include the shader needs, each once, after the includes it needs.
    pub fn includes_in_order(&self) -> Vec<&'static Include> {
        fn visit(inc: &'static Include, out: &mut Vec<&'static Include>) {
            if out.iter().any(|o| o.name == inc.name) {
                return;
            }
            for &need in inc.needs {
                visit(need, out);
            }
            out.push(inc);
        }
        let mut out = Vec::new();
        for &inc in self.includes {
            visit(inc, &mut out);
        }
        out
    }

    /// The module text: the includes in order, then the shader's own file.
    pub fn text(&self) -> String {
        let mut s = String::new();
        for inc in self.includes_in_order() {
            s.push_str(inc.text);
            s.push('\n');
        }
        s.push_str(self.body);
        s
    }
}

/// The specialisation of a scene: the plan's features and the neighbour-list slots as
/// override constants shared by every pipeline, so code a scene does not use is not
/// compiled in.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Specialisation {
    pub features: Features,
    /// Neighbour-list slots per particle (`NEIGHBOUR_SLOTS`); 0: `forces` scans the
    /// cells (src/gpu/neighbours.rs picks it for the solver's buffers).
    pub neighbour_slots: u32,
}

impl Specialisation {
    pub fn of(p: &Params) -> Self {
        Self { features: Plan::of(p).features, neighbour_slots: 0 }
    }

    /// No optional feature (for passes that use none, and test hooks).
    pub fn plain(dim: u32) -> Self {
        let features = Features {
            dim,
            kernel: KernelSet::Muller,
            viscosity: ViscosityTerm::None,
            tait: false,
            central_force: false,
            friction: false,
            v_max: false,
            symmetric_pressure: false,
            wall_density: false,
            dfsph: false,
        };
        Self { features, neighbour_slots: 0 }
    }

    /// The overrides the module `src` declares (naga rejects unknown names): each
    /// feature under its own name in upper case.
    pub fn constants(&self, src: &str) -> Vec<(&'static str, f64)> {
        let f = &self.features;
        let flag = |b: bool| f64::from(u8::from(b));
        let all = [
            ("DIM", f64::from(f.dim)),
            ("KERNEL", f64::from(f.kernel as u32)),
            ("VISCOSITY", f64::from(f.viscosity as u32)),
            ("TAIT", flag(f.tait)),
            ("CENTRAL_FORCE", flag(f.central_force)),
            ("FRICTION", flag(f.friction)),
            ("SYMMETRIC_PRESSURE", flag(f.symmetric_pressure)),
            ("WALL_DENSITY", flag(f.wall_density)),
            ("DFSPH", flag(f.dfsph)),
            ("NEIGHBOUR_SLOTS", f64::from(self.neighbour_slots)),
        ];
        all.into_iter().filter(|(name, _)| src.contains(&format!("override {name}:"))).collect()
    }
}
