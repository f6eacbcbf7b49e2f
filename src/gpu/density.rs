//! Stage `density` (shaders/density.wgsl): density and pressure per sorted particle.

use super::buffers::Buffers;
use super::{Bind, Context, ShaderSource, Specialisation, bind_group, dispatch, layout, pipeline};

pub const SHADER: ShaderSource = ShaderSource {
    name: "density.wgsl",
    includes: &["kernels.wgsl", "container.wgsl", "neighbours.wgsl", "wall.wgsl"],
    body: include_str!("../../shaders/density.wgsl"),
};

/// The same stage on adapters with subgroups: entry `main_sg` (docs/gpu.md, subgroups).
pub const SHADER_SUBGROUPS: ShaderSource = ShaderSource {
    name: "density_sg.wgsl",
    includes: &["kernels.wgsl", "container.wgsl", "neighbours.wgsl", "wall.wgsl", "density.wgsl"],
    body: include_str!("../../shaders/density_sg.wgsl"),
};

pub struct DensityPass {
    pipe: wgpu::ComputePipeline,
    bg: wgpu::BindGroup,
    n: u32,
}

impl DensityPass {
    pub fn new(ctx: &Context, spec: Specialisation, b: &Buffers) -> Self {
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
        b: &Buffers,
        density: &wgpu::Buffer,
        pressure: &wgpu::Buffer,
    ) -> Self {
        Self::build(ctx, Specialisation { neighbour_slots: 0, ..spec }, b, density, pressure)
    }

    fn build(
        ctx: &Context,
        spec: Specialisation,
        b: &Buffers,
        density: &wgpu::Buffer,
        pressure: &wgpu::Buffer,
    ) -> Self {
        use Bind::*;
        let bgl = layout(
            ctx,
            "density",
            &[
                Uniform, Read, Read, Read, ReadWrite, ReadWrite, Read, ReadWrite, ReadWrite, ReadWrite, Read,
                ReadWrite, ReadWrite, ReadWrite,
            ],
        );
        let bg = bind_group(
            ctx,
            "density",
            &bgl,
            &[
                (&b.sim, None),
                (&b.count, None),
                (&b.cell_s, None),
                (&b.pos_s, None),
                (density, None),
                (pressure, None),
                (&b.wall_table, None),
                (&b.nbr, None),
                (&b.nbr_hi, None),
                (&b.nbr_count, None),
                (&b.vel_s, None),
                (&b.xq_s, None),
                (&b.vr_s, None),
                (&b.wall_s, None),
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
