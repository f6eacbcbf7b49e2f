//! Stages `factor`, `divergence` and `pressure` of the incompressible solver
//! (shaders/dfsph.wgsl + ghosts.wgsl; CPU twin src/sim/cpu/dfsph.rs): α and the walls'
//! images, and the two solves as rounds of indirect dispatches that a converged solve
//! empties on the GPU, so a step never waits for a readback. Each entry point binds
//! only the part of group 0 it uses ([`uses`]), so that none binds more than 10 storage
//! buffers, as a browser allows (docs/web.md).

use super::buffers::SolverBuffers;
use super::context::Context;
use super::pipeline::{Bind, bind, bind_subset, dispatch, pipeline, pipeline_groups};
use super::shader::{COMMON, GHOSTS, KERNELS, NEIGHBOURS, REDUCE, ShaderSource, Specialisation, WALK};

/// Storage buffers the most a DFSPH entry point binds: `source`'s (checked in
/// tests/gpu/web_limits.rs and against naga in tests/gpu/shaders.rs).
pub const STORAGE: u32 = 10;

pub const SHADER: ShaderSource = ShaderSource {
    name: "dfsph.wgsl",
    includes: &[&COMMON, &KERNELS, &NEIGHBOURS, &WALK, &GHOSTS, &REDUCE],
    body: include_str!("../../shaders/dfsph.wgsl"),
};

/// Group 0's bindings, binding i the i-th (the shader's order).
fn group0(b: &SolverBuffers) -> [Bind<'_>; 16] {
    use Bind::*;
    [
        Uniform(&b.sim),
        Read(&b.count),
        Read(&b.cell_s),
        Read(&b.xq_s),
        ReadWrite(&b.vr_s),
        ReadWrite(&b.density),
        ReadWrite(&b.solve),
        Read(&b.warm_s),
        ReadWrite(&b.warm),
        ReadWrite(&b.partial),
        ReadWrite(&b.control),
        ReadWrite(&b.pressure),
        ReadWrite(&b.accel),
        Read(&b.nbr),
        Read(&b.nbr_hi),
        Read(&b.nbr_count),
    ]
}

/// The neighbour sum's bindings: sim, start, cell_s, xq_s, vr_s, solve (κ), the lists.
const SUM: [u32; 9] = [0, 1, 2, 3, 4, 6, 13, 14, 15];

/// The bindings of group 0 that `entry` uses, as naga finds them (tests/gpu/shaders.rs).
pub fn uses(entry: &str) -> Vec<u32> {
    let sum_and = |extra: &[u32]| {
        let mut v = SUM.to_vec();
        v.extend_from_slice(extra);
        v.sort_unstable();
        v
    };
    match entry {
        "factor" => sum_and(&[5]),
        "wall_viscosity" => sum_and(&[12]),
        "source_divergence" | "source_density" => sum_and(&[9, 10]),
        "kick_divergence" | "kick_density" => sum_and(&[10]),
        "warm_divergence" | "warm_density" => vec![0, 6, 7, 10],
        "decide_divergence" | "decide_density" => vec![0, 9, 10],
        "finish_divergence" => vec![0, 6, 8, 10],
        "finish_density" => vec![0, 4, 6, 8, 10, 11],
        "begin" | "unfinished" => vec![10],
        _ => (0..16).collect(),
    }
}

/// One entry point's pipeline and its bind group 0.
struct Entry {
    pipe: wgpu::ComputePipeline,
    bg: wgpu::BindGroup,
}

impl Entry {
    fn run(&self, pass: &mut wgpu::ComputePass<'_>, n: u32) {
        dispatch(pass, &self.pipe, &self.bg, &[], n);
    }

    /// Sets it for an indirect or single-workgroup dispatch.
    fn set(&self, pass: &mut wgpu::ComputePass<'_>) {
        pass.set_pipeline(&self.pipe);
        pass.set_bind_group(0, &self.bg, &[]);
    }
}

/// The entry points of one solve.
struct SolvePipes {
    source: Entry,
    warm: Entry,
    decide: Entry,
    kick: Entry,
    finish: Entry,
}

pub struct DfsphPass {
    factor: Entry,
    wall_viscosity: Option<Entry>,
    begin: Entry,
    unfinished: Entry,
    divergence: SolvePipes,
    density: SolvePipes,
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
        let all = group0(b);
        let (rounds_bgl, rounds_bg) = bind(ctx, "dfsph rounds", &[Bind::ReadWrite(&b.rounds)]);
        // `begin` and `decide` also bind the rounds' arguments as group 1.
        let entry = |name: &str, rounds: bool| {
            let (bgl, bg) = bind_subset(ctx, &format!("dfsph:{name}"), &all, &uses(name));
            let pipe = if rounds {
                pipeline_groups(ctx, &SHADER, name, spec, &[&bgl, &rounds_bgl])
            } else {
                pipeline(ctx, &SHADER, name, spec, &bgl)
            };
            Entry { pipe, bg }
        };
        let solve = |kind: &str| SolvePipes {
            source: entry(&format!("source_{kind}"), false),
            warm: entry(&format!("warm_{kind}"), false),
            decide: entry(&format!("decide_{kind}"), true),
            kick: entry(&format!("kick_{kind}"), false),
            finish: entry(&format!("finish_{kind}"), false),
        };
        Self {
            factor: entry("factor", false),
            wall_viscosity: wall_viscosity.then(|| entry("wall_viscosity", false)),
            begin: entry("begin", true),
            unfinished: entry("unfinished", false),
            divergence: solve("divergence"),
            density: solve("density"),
            rounds_bg,
            rounds: b.rounds.clone(),
            n: b.n,
            max_rounds: max_iterations + 1,
        }
    }

    pub fn encode_factor(&self, pass: &mut wgpu::ComputePass<'_>) {
        self.factor.run(pass, self.n);
    }

    /// The images' share of the viscosity, added to the accelerations `forces` left.
    pub fn encode_wall_viscosity(&self, pass: &mut wgpu::ComputePass<'_>) {
        if let Some(e) = &self.wall_viscosity {
            e.run(pass, self.n);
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
        s.source.run(pass, self.n);
        s.warm.run(pass, self.n);
        s.kick.run(pass, self.n);
        // Group 1 is set again with each pipeline that binds it: the others' group 0
        // layouts differ from theirs.
        self.begin.set(pass);
        pass.set_bind_group(1, &self.rounds_bg, &[]);
        pass.dispatch_workgroups(1, 1, 1);
        for _ in 0..rounds.min(self.max_rounds) {
            s.source.set(pass);
            pass.dispatch_workgroups_indirect(&self.rounds, 0);
            s.decide.set(pass);
            pass.set_bind_group(1, &self.rounds_bg, &[]);
            pass.dispatch_workgroups(1, 1, 1);
            s.kick.set(pass);
            pass.dispatch_workgroups_indirect(&self.rounds, 0);
        }
        if rounds < self.max_rounds {
            self.unfinished.set(pass);
            pass.dispatch_workgroups(1, 1, 1);
        }
        s.finish.run(pass, self.n);
    }
}
