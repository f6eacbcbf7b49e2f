//! Stage `density` (shaders/density.wgsl): density and pressure per sorted particle.

use super::buffers::SolverBuffers;
use super::context::Context;
use super::pipeline::{Bind, bind, dispatch, pipeline};
use super::shader::{COMMON, DENSITY, KERNELS, NEIGHBOURS, ShaderSource, Specialisation};

pub const SHADER: ShaderSource = ShaderSource { name: DENSITY.name, includes: DENSITY.needs, body: DENSITY.text };

/// The same stage on adapters with subgroups: entry `main_sg` (docs/gpu.md, subgroups).
pub const SHADER_SUBGROUPS: ShaderSource = ShaderSource {
    name: "density_sg.wgsl",
    includes: &[&COMMON, &KERNELS, &NEIGHBOURS, &DENSITY],
    body: include_str!("../../shaders/density_sg.wgsl"),
};

pub struct DensityPass {
    pipe: wgpu::ComputePipeline,
    bg: wgpu::BindGroup,
    n: u32,
}

impl DensityPass {
    pub fn new(ctx: &Context, spec: Specialisation, b: &SolverBuffers) -> Self {
        Self::build(ctx, spec, b, &b.density, &b.pressure)
    }

    /// The same pass writing into other buffers (the surface passes keep the solver's
    /// own density and pressure in the step's order for the renderer), without the
    /// neighbour lists, which only `forces` reads. It still writes the packed `xq_s`,
    /// `vr_s` and `wall_s`, harmlessly: each step's `density` rewrites them before its
    /// `forces`.
    pub fn with_outputs(
        ctx: &Context,
        spec: Specialisation,
        b: &SolverBuffers,
        density: &wgpu::Buffer,
        pressure: &wgpu::Buffer,
    ) -> Self {
        Self::build(ctx, Specialisation { neighbour_slots: 0, ..spec }, b, density, pressure)
    }

    fn build(
        ctx: &Context,
        spec: Specialisation,
        b: &SolverBuffers,
        density: &wgpu::Buffer,
        pressure: &wgpu::Buffer,
    ) -> Self {
        use Bind::*;
        let (bgl, bg) = bind(
            ctx,
            "density",
            &[
                Uniform(&b.sim),
                Read(&b.count),
                Read(&b.cell_s),
                Read(&b.pos_s),
                ReadWrite(density),
                ReadWrite(pressure),
                Read(&b.wall_table),
                ReadWrite(&b.nbr),
                ReadWrite(&b.nbr_hi),
                ReadWrite(&b.nbr_count),
                Read(&b.vel_s),
                ReadWrite(&b.xq_s),
                ReadWrite(&b.vr_s),
                ReadWrite(&b.wall_s),
            ],
        );
        let pipe = if ctx.subgroups {
            pipeline(ctx, &SHADER_SUBGROUPS, "main_sg", spec, &bgl)
        } else {
            pipeline(ctx, &SHADER, "main", spec, &bgl)
        };
        Self { pipe, bg, n: b.n }
    }

    pub fn encode(&self, pass: &mut wgpu::ComputePass<'_>) {
        dispatch(pass, &self.pipe, &self.bg, &[], self.n);
    }
}
