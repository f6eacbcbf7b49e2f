//! Stages `factor`, `divergence` and `pressure` of the incompressible solver
//! (shaders/dfsph.wgsl + ghosts.wgsl; CPU twin src/sim/cpu/dfsph.rs): α and the walls'
//! images, and the two solves as rounds of indirect dispatches that a converged solve
//! empties on the GPU, so a step never waits for a readback.

use super::buffers::SolverBuffers;
use super::context::Context;
use super::pipeline::{Bind, bind, dispatch, pipeline, pipeline_groups};
use super::shader::{COMMON, GHOSTS, KERNELS, NEIGHBOURS, REDUCE, ShaderSource, Specialisation, WALK};

/// Storage buffers the most a DFSPH pass binds: the shared layout and the rounds' arguments
/// (checked in tests/gpu/web_limits.rs).
pub const STORAGE: u32 = 19;

pub const SHADER: ShaderSource = ShaderSource {
    name: "dfsph.wgsl",
    includes: &[&COMMON, &KERNELS, &NEIGHBOURS, &WALK, &GHOSTS, &REDUCE],
    body: include_str!("../../shaders/dfsph.wgsl"),
};

/// The entry points of one solve.
struct SolvePipes {
    source: wgpu::ComputePipeline,
    warm: wgpu::ComputePipeline,
    decide: wgpu::ComputePipeline,
    kick: wgpu::ComputePipeline,
    finish: wgpu::ComputePipeline,
}

pub struct DfsphPass {
    factor: wgpu::ComputePipeline,
    wall_viscosity: Option<wgpu::ComputePipeline>,
    begin: wgpu::ComputePipeline,
    unfinished: wgpu::ComputePipeline,
    divergence: SolvePipes,
    density: SolvePipes,
    bg: wgpu::BindGroup,
    /// Group 1 of `begin` and `decide`: the rounds' dispatch arguments.
    rounds_bg: wgpu::BindGroup,
    rounds: wgpu::Buffer,
    n: u32,
    /// The rounds of a solve: the iteration cap, and one more that only decides.
    max_rounds: u32,
}

/// Which solve.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kind {
    Divergence,
    Density,
}

impl DfsphPass {
    /// `wall_viscosity`: the images' Laplacian viscosity is added after `forces`.
    pub fn new(
        ctx: &Context,
        spec: Specialisation,
        b: &SolverBuffers,
        max_iterations: u32,
        wall_viscosity: bool,
    ) -> Self {
        use Bind::*;
        let (bgl, bg) = bind(
            ctx,
            "dfsph",
            &[
                Uniform(&b.sim),
                Read(&b.count),
                Read(&b.cell_s),
                Read(&b.xq_s),
                ReadWrite(&b.vr_s),
                ReadWrite(&b.density),
                ReadWrite(&b.alpha),
                ReadWrite(&b.source),
                ReadWrite(&b.kappa),
                ReadWrite(&b.total),
                Read(&b.warm_s),
                ReadWrite(&b.warm),
                ReadWrite(&b.partial),
                ReadWrite(&b.control),
                ReadWrite(&b.pressure),
                ReadWrite(&b.accel),
                Read(&b.nbr),
                Read(&b.nbr_hi),
                Read(&b.nbr_count),
            ],
        );
        let (rounds_bgl, rounds_bg) = bind(ctx, "dfsph rounds", &[ReadWrite(&b.rounds)]);
        let pipe = |entry: &str| pipeline(ctx, &SHADER, entry, spec, &bgl);
        let control = |entry: &str| pipeline_groups(ctx, &SHADER, entry, spec, &[&bgl, &rounds_bgl]);
        let solve = |kind: &str| SolvePipes {
            source: pipe(&format!("source_{kind}")),
            warm: pipe(&format!("warm_{kind}")),
            decide: control(&format!("decide_{kind}")),
            kick: pipe(&format!("kick_{kind}")),
            finish: pipe(&format!("finish_{kind}")),
        };
        Self {
            factor: pipe("factor"),
            wall_viscosity: wall_viscosity.then(|| pipe("wall_viscosity")),
            begin: control("begin"),
            unfinished: pipe("unfinished"),
            divergence: solve("divergence"),
            density: solve("density"),
            bg,
            rounds_bg,
            rounds: b.rounds.clone(),
            n: b.n,
            max_rounds: max_iterations + 1,
        }
    }

    pub fn encode_factor(&self, pass: &mut wgpu::ComputePass<'_>) {
        dispatch(pass, &self.factor, &self.bg, &[], self.n);
    }

    /// The images' share of the viscosity, added to the accelerations `forces` left.
    pub fn encode_wall_viscosity(&self, pass: &mut wgpu::ComputePass<'_>) {
        if let Some(p) = &self.wall_viscosity {
            dispatch(pass, p, &self.bg, &[], self.n);
        }
    }

    /// One solve: the warm start, then `rounds` rounds (empty once it has converged;
    /// at most the cap's), then the stiffness kept for the next step; a solve that is
    /// not done after them marks its step unfinished (solver/speculate.rs).
    pub fn encode_solve(&self, pass: &mut wgpu::ComputePass<'_>, kind: Kind, rounds: u32) {
        let s = match kind {
            Kind::Divergence => &self.divergence,
            Kind::Density => &self.density,
        };
        dispatch(pass, &s.source, &self.bg, &[], self.n);
        dispatch(pass, &s.warm, &self.bg, &[], self.n);
        dispatch(pass, &s.kick, &self.bg, &[], self.n);
        pass.set_bind_group(1, &self.rounds_bg, &[]);
        pass.set_pipeline(&self.begin);
        pass.dispatch_workgroups(1, 1, 1);
        for _ in 0..rounds.min(self.max_rounds) {
            pass.set_pipeline(&s.source);
            pass.dispatch_workgroups_indirect(&self.rounds, 0);
            pass.set_pipeline(&s.decide);
            pass.dispatch_workgroups(1, 1, 1);
            pass.set_pipeline(&s.kick);
            pass.dispatch_workgroups_indirect(&self.rounds, 0);
        }
        if rounds < self.max_rounds {
            pass.set_pipeline(&self.unfinished);
            pass.dispatch_workgroups(1, 1, 1);
        }
        dispatch(pass, &s.finish, &self.bg, &[], self.n);
    }
}
