//! The pass plan: the stages a step of a scene runs, with the features each needs,
//! derived once from the scene. The GPU solver encodes exactly these passes and builds
//! its pipelines with these features (override constants: code a scene does not use is
//! not compiled in), the CPU solver runs the same stages in the same order, `check`
//! prints the plan and `bench` times its GPU passes.

use crate::scene::KernelSet;
use crate::scene::{Eos, PressureForce, SolverKind, Viscosity};
use crate::sim::params::Params;

/// A stage of the step, in the order the step runs them.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Stage {
    /// Particles into the cell grid's order: cell index and count, prefix sum,
    /// scatter (src/sim/cpu/grid.rs; on the GPU grid.rs, prefix_sum.rs, scatter.rs).
    Grid,
    Density,
    /// DFSPH: the gradients the solves reuse and each particle's factor α.
    Factor,
    /// DFSPH: the divergence solve, dρ/dt → 0 (on the velocities the step starts with).
    Divergence,
    /// The accelerations (for DFSPH those other than pressure).
    Forces,
    /// Leapfrog, v_max, friction, collision and wall response.
    Integrate,
    /// DFSPH: the CFL time step.
    TimeStep,
    /// DFSPH: v* = v + dt a.
    Predict,
    /// DFSPH: the density solve, ρ* → ρ0.
    Pressure,
    /// DFSPH: v_max, friction, x += dt v, collision and wall response.
    Advect,
}

impl Stage {
    /// The GPU passes of the stage.
    pub fn gpu_passes(self) -> &'static [GpuPass] {
        match self {
            Stage::Grid => &[GpuPass::Grid, GpuPass::PrefixSum, GpuPass::Scatter],
            Stage::Density => &[GpuPass::Density],
            Stage::Forces => &[GpuPass::Forces],
            Stage::Integrate => &[GpuPass::Integrate],
            Stage::Factor => &[GpuPass::Factor],
            Stage::Divergence => &[GpuPass::Divergence],
            Stage::TimeStep => &[GpuPass::TimeStep],
            Stage::Predict => &[GpuPass::Predict],
            Stage::Pressure => &[GpuPass::Pressure],
            Stage::Advect => &[GpuPass::Advect],
        }
    }
}

/// A GPU pass of the step: one `.rs`/`.wgsl` pair in src/gpu and shaders/ (DFSPH's
/// share two: `factor`, `divergence` and `pressure` dfsph.rs/.wgsl, the others advect).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum GpuPass {
    /// Each particle's cell and its rank there, counting (grid.wgsl).
    Grid,
    /// The counts scanned into the cell starts (prefix_sum.wgsl).
    PrefixSum,
    /// The particles reordered into cell order (scatter.wgsl).
    Scatter,
    Density,
    Forces,
    Integrate,
    /// DFSPH: α and the walls' images (dfsph.wgsl).
    Factor,
    /// DFSPH: the divergence solve (dfsph.wgsl).
    Divergence,
    /// DFSPH: the CFL time step on the GPU's clock (advect.wgsl).
    TimeStep,
    Predict,
    /// DFSPH: the density solve (dfsph.wgsl).
    Pressure,
    /// DFSPH: the move, and the clock's tick (advect.wgsl).
    Advect,
}

impl GpuPass {
    /// The pass's name: its files' stem, the label of its compute pass and the name
    /// `bench` reports.
    pub const fn name(self) -> &'static str {
        match self {
            GpuPass::Grid => "grid",
            GpuPass::PrefixSum => "prefix_sum",
            GpuPass::Scatter => "scatter",
            GpuPass::Density => "density",
            GpuPass::Forces => "forces",
            GpuPass::Integrate => "integrate",
            GpuPass::Factor => "factor",
            GpuPass::Divergence => "divergence",
            GpuPass::TimeStep => "time_step",
            GpuPass::Predict => "predict",
            GpuPass::Pressure => "pressure",
            GpuPass::Advect => "advect",
        }
    }
}

/// The viscosity term a scene needs; the discriminant is the shaders' `VISCOSITY`
/// (shaders/common.wgsl).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ViscosityTerm {
    None = 0,
    Laplacian = 1,
    Monaghan = 2,
}

/// What the step's shaders and stages must contain for a scene. The GPU passes are
/// specialised on these (`gpu::Specialisation`), each by an override constant of the same
/// name in upper case (shaders/common.wgsl), `v_max` apart (a uniform's sign).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Features {
    pub dim: u32,
    pub kernel: KernelSet,
    pub viscosity: ViscosityTerm,
    pub tait: bool,
    /// A central-force phase exists somewhere on the timeline.
    pub central_force: bool,
    /// Some central-force phase has friction.
    pub friction: bool,
    pub v_max: bool,
    /// Monaghan's symmetric pressure force (else Müller's, the thesis's).
    pub symmetric_pressure: bool,
    /// The walls count in the density, with their pressure force (for DFSPH: as the
    /// fluid's mirror images).
    pub wall_density: bool,
    /// The incompressible solver.
    pub dfsph: bool,
}

/// One stage with the terms it includes.
#[derive(Clone, Debug, PartialEq)]
pub struct Pass {
    pub stage: Stage,
    pub terms: Vec<&'static str>,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Plan {
    /// WCSPH or DFSPH (the stages differ).
    pub solver: SolverKind,
    pub features: Features,
    pub passes: Vec<Pass>,
}

impl Plan {
    pub fn of(p: &Params) -> Self {
        let central = p.timeline.central_forces();
        let f = Features {
            dim: p.dim,
            kernel: p.kernel,
            viscosity: match p.viscosity {
                Viscosity::Laplacian { mu: 0.0 } => ViscosityTerm::None,
                Viscosity::Laplacian { .. } => ViscosityTerm::Laplacian,
                Viscosity::Monaghan { .. } => ViscosityTerm::Monaghan,
            },
            tait: matches!(p.eos, Some(Eos::Tait { .. })),
            central_force: !central.is_empty(),
            friction: central.iter().any(|c| c.friction > 0.0),
            v_max: p.v_max.is_some(),
            symmetric_pressure: p.pressure_force == PressureForce::Symmetric,
            wall_density: p.wall_density,
            dfsph: p.dfsph.is_some(),
        };
        let dfsph = f.dfsph;
        let mut forces = Vec::new();
        if !dfsph {
            forces.push(if f.symmetric_pressure { "symmetric pressure" } else { "müller pressure" });
            if f.wall_density {
                forces.push("wall pressure");
            }
        }
        match f.viscosity {
            ViscosityTerm::None => {}
            ViscosityTerm::Laplacian => forces.push("laplacian viscosity"),
            ViscosityTerm::Monaghan => forces.push("monaghan viscosity"),
        }
        forces.push("gravity");
        if f.central_force {
            forces.push("central force");
        }
        let mut integrate = vec!["leapfrog"];
        if f.v_max {
            integrate.push("v_max");
        }
        if f.friction {
            integrate.push("friction");
        }
        integrate.push("collide");
        let mut density = match (dfsph, f.tait) {
            (true, _) => vec!["kernel sum"],
            (false, true) => vec!["tait eos"],
            (false, false) => vec!["linear eos"],
        };
        if f.wall_density && !dfsph {
            density.insert(0, "wall density");
        }
        let grid = Pass { stage: Stage::Grid, terms: vec!["cell index", "count", "prefix sum", "scatter"] };
        let passes = if dfsph {
            let walls = |t: &'static str| if f.wall_density { vec![t, "walls"] } else { vec![t] };
            integrate[0] = "x += dt v";
            vec![
                grid,
                Pass { stage: Stage::Density, terms: density },
                Pass { stage: Stage::Factor, terms: walls("α") },
                Pass { stage: Stage::Divergence, terms: walls("jacobi, warm start") },
                Pass { stage: Stage::Forces, terms: forces },
                Pass { stage: Stage::TimeStep, terms: vec!["cfl"] },
                Pass { stage: Stage::Predict, terms: vec!["v += dt a"] },
                Pass { stage: Stage::Pressure, terms: walls("jacobi, warm start") },
                Pass { stage: Stage::Advect, terms: integrate },
            ]
        } else {
            vec![
                grid,
                Pass { stage: Stage::Density, terms: density },
                Pass { stage: Stage::Forces, terms: forces },
                Pass { stage: Stage::Integrate, terms: integrate },
            ]
        };
        let solver = if dfsph { SolverKind::Dfsph } else { SolverKind::Wcsph };
        Self { solver, features: f, passes }
    }

    /// The GPU passes of a step, in order.
    pub fn gpu_pass_sequence(&self) -> Vec<GpuPass> {
        self.passes.iter().flat_map(|p| p.stage.gpu_passes().iter().copied()).collect()
    }

    /// The names of the GPU passes of a step, in order (for display).
    pub fn gpu_passes(&self) -> Vec<&'static str> {
        self.gpu_pass_sequence().into_iter().map(GpuPass::name).collect()
    }

    /// One line per stage: its name, GPU passes and terms.
    pub fn describe(&self) -> Vec<String> {
        let f = &self.features;
        let mut out = vec![format!(
            "{}D, {:?}, {:?} kernels{}",
            f.dim,
            self.solver,
            f.kernel,
            if f.central_force { ", central-force phase" } else { "" }
        )];
        for p in &self.passes {
            out.push(
                format!(
                    "{:?} [{}]: {}",
                    p.stage,
                    p.stage.gpu_passes().iter().map(|g| g.name()).collect::<Vec<_>>().join(", "),
                    p.terms.join(" + ")
                )
                .to_lowercase(),
            );
        }
        out
    }
}
