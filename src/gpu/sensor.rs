//! Stage `sensor` (shaders/sensor.wgsl): the last step's accelerations into the
//! current cell order, then one thread per slice corner (the CPU twin:
//! src/surface/sensor.rs). Samples: (k + 1)² × vec4 (scalar, velocity).

use super::buffers::Buffers;
use super::buffers::Inputs;
use super::{Bind, Context, ShaderSource, Specialisation, bind_group, dispatch, layout, pipeline};

pub const SHADER: ShaderSource = ShaderSource {
    name: "sensor.wgsl",
    includes: &["neighbours.wgsl"],
    body: include_str!("../../shaders/sensor.wgsl"),
};

pub struct SensorPass {
    scatter: wgpu::ComputePipeline,
    main: wgpu::ComputePipeline,
    bg: wgpu::BindGroup,
    n: u32,
    corners: u32,
}

impl SensorPass {
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        ctx: &Context,
        spec: Specialisation,
        b: &Buffers,
        i: &Inputs,
        uniform: &wgpu::Buffer,
        accel_s: &wgpu::Buffer,
        samples: &wgpu::Buffer,
        k: u32,
    ) -> Self {
        use Bind::*;
        let mut binds = vec![Uniform, Uniform];
        binds.extend([Read; 8]);
        binds.extend([ReadWrite; 2]);
        let bgl = layout(ctx, "sensor", &binds);
        let bg = bind_group(
            ctx,
            "sensor",
            &bgl,
            &[
                (i.sim, None),
                (uniform, None),
                (i.start, None),
                (i.pos_s, None),
                (i.rho_s, None),
                (i.p_s, None),
                (&b.vel_s, None),
                (&b.cell, None),
                (&b.rank, None),
                (&b.accel, None),
                (accel_s, None),
                (samples, None),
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
