//! Stage `environment` of the incompressible solver (shaders/timeline.wgsl; CPU twin
//! src/sim/timeline.rs, `Schedule::at` with `Overrides::apply`): the timeline's values
//! at the GPU clock's time, into the step's entry, before the step's passes read it.

use super::buffers::SolverBuffers;
use super::context::Context;
use super::params::TimelineHead;
use super::pipeline::{Bind, bind, pipeline};
use super::shader::{COMMON, ShaderSource, Specialisation};
use super::shareable::uniform_bytes;
use crate::sim::timeline::{Overrides, Schedule};

pub const SHADER: ShaderSource =
    ShaderSource { name: "timeline.wgsl", includes: &[&COMMON], body: include_str!("../../shaders/timeline.wgsl") };

pub struct TimelinePass {
    environment: wgpu::ComputePipeline,
    bg: wgpu::BindGroup,
}

impl TimelinePass {
    pub fn new(ctx: &Context, spec: Specialisation, b: &SolverBuffers) -> Self {
        use Bind::*;
        let (bgl, bg) = bind(
            ctx,
            "timeline",
            &[
                Uniform(&b.timeline_head),
                Read(&b.timeline_frames),
                Read(&b.control),
                StepStorage(&b.steps, b.step_size),
            ],
        );
        Self { environment: pipeline(ctx, &SHADER, "environment", spec, &bgl), bg }
    }

    /// The viewer's overrides, from the next step on.
    pub fn set_overrides(&self, ctx: &Context, b: &SolverBuffers, schedule: &Schedule, o: &Overrides) {
        ctx.queue.write_buffer(&b.timeline_head, 0, &uniform_bytes(&TimelineHead::new(schedule, o)));
    }

    /// The step's values from the clock, into its entry at `offset`.
    pub fn encode(&self, pass: &mut wgpu::ComputePass<'_>, offset: u32) {
        pass.set_pipeline(&self.environment);
        pass.set_bind_group(0, &self.bg, &[offset]);
        pass.dispatch_workgroups(1, 1, 1);
    }
}
