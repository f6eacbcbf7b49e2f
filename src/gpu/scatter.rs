//! Stage `grid`, part 2 (shaders/scatter.wgsl): reorder positions, velocities, ids
//! and cells into cell order.

use super::buffers::Buffers;
use super::{Bind, Context, ShaderSource, Specialisation, bind_group, dispatch, layout, pipeline};

pub const SHADER: ShaderSource =
    ShaderSource { name: "scatter.wgsl", includes: &[], body: include_str!("../../shaders/scatter.wgsl") };

pub struct ScatterPass {
    pipe: wgpu::ComputePipeline,
    bg: wgpu::BindGroup,
    n: u32,
}

impl ScatterPass {
    pub fn new(ctx: &Context, spec: Specialisation, b: &Buffers) -> Self {
        use Bind::*;
        let mut binds = vec![Uniform];
        binds.extend([Read; 6]);
        binds.extend([ReadWrite; 4]);
        let bgl = layout(ctx, "scatter", &binds);
        let bg = bind_group(
            ctx,
            "scatter",
            &bgl,
            &[
                (&b.sim, None),
                (&b.cell, None),
                (&b.rank, None),
                (&b.count, None),
                (&b.pos, None),
                (&b.vel, None),
                (&b.id, None),
                (&b.pos_s, None),
                (&b.vel_s, None),
                (&b.id_s, None),
                (&b.cell_s, None),
            ],
        );
        Self { pipe: pipeline(ctx, &SHADER, "main", spec, &bgl), bg, n: b.n }
    }

    pub fn encode(&self, pass: &mut wgpu::ComputePass<'_>) {
        dispatch(pass, &self.pipe, &self.bg, &[], self.n);
    }
}
