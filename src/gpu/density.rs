//! Stage `density` (shaders/density.wgsl): density and pressure per sorted particle,
//! and the packed copies forces reads. An adapter that binds fewer storage buffers in a
//! stage than that takes (13; a browser's 10: docs/web.md) gets them from a second
//! dispatch, `pack` (shaders/pack.wgsl), instead.

use super::buffers::SolverBuffers;
use super::context::Context;
use super::pipeline::{Bind, bind, dispatch, pipeline};
use super::shader::{
    COMMON, DENSITY, DENSITY_OUT, DENSITY_OUT_SPLIT, KERNELS, NEIGHBOURS, ShaderSource, Specialisation, WALL,
};

pub const SHADER: ShaderSource = ShaderSource {
    name: DENSITY.name,
    includes: &[&COMMON, &KERNELS, &NEIGHBOURS, &WALL, &DENSITY_OUT],
    body: DENSITY.text,
};
/// Without the packed outputs (`pack` writes them).
pub const SHADER_SPLIT: ShaderSource = ShaderSource {
    name: DENSITY.name,
    includes: &[&COMMON, &KERNELS, &NEIGHBOURS, &WALL, &DENSITY_OUT_SPLIT],
    body: DENSITY.text,
};

const SUBGROUPS_BODY: &str = include_str!("../../shaders/density_sg.wgsl");
/// The same stage on adapters with subgroups: entry `main_sg` (docs/gpu.md, subgroups).
pub const SHADER_SUBGROUPS: ShaderSource = ShaderSource {
    name: "density_sg.wgsl",
    includes: &[&COMMON, &KERNELS, &NEIGHBOURS, &DENSITY_OUT, &DENSITY],
    body: SUBGROUPS_BODY,
};
pub const SHADER_SUBGROUPS_SPLIT: ShaderSource = ShaderSource {
    name: "density_sg.wgsl",
    includes: &[&COMMON, &KERNELS, &NEIGHBOURS, &DENSITY_OUT_SPLIT, &DENSITY],
    body: SUBGROUPS_BODY,
};
pub const PACK_SHADER: ShaderSource =
    ShaderSource { name: "pack.wgsl", includes: &[&COMMON], body: include_str!("../../shaders/pack.wgsl") };

pub struct DensityPass {
    pipe: wgpu::ComputePipeline,
    bg: wgpu::BindGroup,
    /// `pack`, where density cannot bind its packed outputs.
    pack: Option<(wgpu::ComputePipeline, wgpu::BindGroup)>,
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
        let common = [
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
        ];
        let fused =
            [&common[..], &[Read(&b.vel_s), ReadWrite(&b.xq_s), ReadWrite(&b.vr_s), ReadWrite(&b.wall_s)]].concat();
        let split = fused.iter().filter(|x| x.is_storage()).count() > ctx.storage_per_stage() as usize;
        let (shader, shader_sg) =
            if split { (SHADER_SPLIT, SHADER_SUBGROUPS_SPLIT) } else { (SHADER, SHADER_SUBGROUPS) };
        let bindings = if split { [&common[..], &[ReadWrite(&b.wall_s)]].concat() } else { fused };
        let (bgl, bg) = bind(ctx, "density", &bindings);
        let pipe = if ctx.subgroups {
            pipeline(ctx, &shader_sg, "main_sg", spec, &bgl)
        } else {
            pipeline(ctx, &shader, "main", spec, &bgl)
        };
        let pack = split.then(|| {
            let (bgl, bg) = bind(
                ctx,
                "pack",
                &[
                    Uniform(&b.sim),
                    Read(&b.pos_s),
                    Read(&b.vel_s),
                    Read(density),
                    Read(pressure),
                    ReadWrite(&b.xq_s),
                    ReadWrite(&b.vr_s),
                ],
            );
            (pipeline(ctx, &PACK_SHADER, "main", spec, &bgl), bg)
        });
        Self { pipe, bg, pack, n: b.n }
    }

    pub fn encode(&self, pass: &mut wgpu::ComputePass<'_>) {
        dispatch(pass, &self.pipe, &self.bg, &[], self.n);
        if let Some((pipe, bg)) = &self.pack {
            dispatch(pass, pipe, bg, &[], self.n);
        }
    }
}
