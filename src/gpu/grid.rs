//! Stage `grid`, part 1 (shaders/grid.wgsl): clear the per-cell counts, then each
//! particle's cell and its rank in that cell, counting.

use super::buffers::Buffers;
use super::{Bind, Context, ShaderSource, Specialisation, bind_group, dispatch, layout, pipeline};

pub const SHADER: ShaderSource =
    ShaderSource { name: "grid.wgsl", includes: &[], body: include_str!("../../shaders/grid.wgsl") };

pub struct GridPass {
    clear: wgpu::ComputePipeline,
    count: wgpu::ComputePipeline,
    bg: wgpu::BindGroup,
    n: u32,
    cells: u32,
}

impl GridPass {
    pub fn new(ctx: &Context, spec: Specialisation, b: &Buffers) -> Self {
        use Bind::*;
        let bgl = layout(ctx, "grid", &[Uniform, Read, ReadWrite, ReadWrite, ReadWrite]);
        let bg = bind_group(
            ctx,
            "grid",
            &bgl,
            &[(&b.sim, None), (&b.pos, None), (&b.cell, None), (&b.rank, None), (&b.count, None)],
        );
        Self {
            clear: pipeline(ctx, &SHADER, "clear", spec, &bgl),
            count: pipeline(ctx, &SHADER, "count_cells", spec, &bgl),
            bg,
            n: b.n,
            cells: b.cells,
        }
    }

    pub fn encode(&self, pass: &mut wgpu::ComputePass<'_>) {
        dispatch(pass, &self.clear, &self.bg, &[], self.cells + 1);
        dispatch(pass, &self.count, &self.bg, &[], self.n);
    }
}
