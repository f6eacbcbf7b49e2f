//! Stages `time_step`, `predict` and `advect` of the incompressible solver
//! (shaders/advect.wgsl + container.wgsl; CPU twin src/sim/cpu/advect.rs): the CFL
//! time step into the GPU's clock, the non-pressure kick, and the move with the
//! clock's tick.

use super::buffers::SolverBuffers;
use super::context::Context;
use super::pipeline::{Bind, bind, dispatch, pipeline};
use super::shader::{COMMON, CONTAINER, REDUCE, ShaderSource, Specialisation};

pub const SHADER: ShaderSource = ShaderSource {
    name: "advect.wgsl",
    includes: &[&COMMON, &CONTAINER, &REDUCE],
    body: include_str!("../../shaders/advect.wgsl"),
};

pub struct AdvectPass {
    time_step: wgpu::ComputePipeline,
    clock: wgpu::ComputePipeline,
    predict: wgpu::ComputePipeline,
    advect: wgpu::ComputePipeline,
    tick: wgpu::ComputePipeline,
    bg: wgpu::BindGroup,
    n: u32,
}

impl AdvectPass {
    pub fn new(ctx: &Context, spec: Specialisation, b: &SolverBuffers) -> Self {
        use Bind::*;
        let (bgl, bg) = bind(
            ctx,
            "advect",
            &[
                Uniform(&b.sim),
                StepUniform(&b.steps, b.step_size),
                Read(&b.xq_s),
                ReadWrite(&b.vr_s),
                Read(&b.accel),
                ReadWrite(&b.partial),
                ReadWrite(&b.control),
                Read(&b.id_s),
                ReadWrite(&b.pos),
                ReadWrite(&b.vel),
                ReadWrite(&b.id),
            ],
        );
        let pipe = |entry: &str| pipeline(ctx, &SHADER, entry, spec, &bgl);
        Self {
            time_step: pipe("time_step"),
            clock: pipe("clock"),
            predict: pipe("predict"),
            advect: pipe("advect"),
            tick: pipe("tick"),
            bg,
            n: b.n,
        }
    }

    /// The largest predicted speed per workgroup, then dt into the clock.
    pub fn encode_time_step(&self, pass: &mut wgpu::ComputePass<'_>, offset: u32) {
        dispatch(pass, &self.time_step, &self.bg, &[offset], self.n);
        pass.set_pipeline(&self.clock);
        pass.dispatch_workgroups(1, 1, 1);
    }

    pub fn encode_predict(&self, pass: &mut wgpu::ComputePass<'_>, offset: u32) {
        dispatch(pass, &self.predict, &self.bg, &[offset], self.n);
    }

    /// The move, then time += dt.
    pub fn encode_advect(&self, pass: &mut wgpu::ComputePass<'_>, offset: u32) {
        dispatch(pass, &self.advect, &self.bg, &[offset], self.n);
        pass.set_pipeline(&self.tick);
        pass.dispatch_workgroups(1, 1, 1);
    }
}
