//! Stage `sensor` (shaders/sensor.wgsl): the last step's accelerations into the
//! current cell order, then one thread per slice corner (the CPU twin:
//! src/surface/sensor.rs). Samples: (k + 1)² × vec4 (scalar, velocity).

use super::buffers::{SolverBuffers, SurfaceInputs};
use super::context::Context;
use super::pipeline::{Bind, bind, dispatch, pipeline};
use super::shader::{COMMON, NEIGHBOURS, ShaderSource, Specialisation};

pub const SHADER: ShaderSource = ShaderSource {
    name: "sensor.wgsl",
    includes: &[&COMMON, &NEIGHBOURS],
    body: include_str!("../../shaders/sensor.wgsl"),
};

pub struct SamplePass {
    scatter: wgpu::ComputePipeline,
    main: wgpu::ComputePipeline,
    bg: wgpu::BindGroup,
    n: u32,
    corners: u32,
}

impl SamplePass {
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        ctx: &Context,
        spec: Specialisation,
        b: &SolverBuffers,
        i: &SurfaceInputs,
        uniform: &wgpu::Buffer,
        accel_s: &wgpu::Buffer,
        samples: &wgpu::Buffer,
        k: u32,
    ) -> Self {
        use Bind::*;
        let (bgl, bg) = bind(
            ctx,
            "sensor",
            &[
                Uniform(i.sim),
                Uniform(uniform),
                Read(i.start),
                Read(i.pos_s),
                Read(i.rho_s),
                Read(i.p_s),
                Read(&b.vel_s),
                Read(&b.cell),
                Read(&b.rank),
                Read(&b.accel),
                ReadWrite(accel_s),
                ReadWrite(samples),
            ],
        );
        Self {
            scatter: pipeline(ctx, &SHADER, "scatter_accel", spec, &bgl),
            main: pipeline(ctx, &SHADER, "main", spec, &bgl),
            bg,
            n: b.n,
            corners: (k + 1) * (k + 1),
        }
    }

    pub fn encode(&self, pass: &mut wgpu::ComputePass<'_>) {
        dispatch(pass, &self.scatter, &self.bg, &[], self.n);
        dispatch(pass, &self.main, &self.bg, &[], self.corners);
    }
}
