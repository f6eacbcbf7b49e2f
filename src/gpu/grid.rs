//! Stage `grid`, part 1 (shaders/grid.wgsl): clear the per-cell counts, then each
//! particle's cell and its rank in that cell, counting.

use super::buffers::SolverBuffers;
use super::context::Context;
use super::pipeline::{Bind, bind, dispatch, pipeline};
use super::shader::{COMMON, ShaderSource, Specialisation};

pub const SHADER: ShaderSource =
    ShaderSource { name: "grid.wgsl", includes: &[&COMMON], body: include_str!("../../shaders/grid.wgsl") };

pub struct GridPass {
    clear: wgpu::ComputePipeline,
    count: wgpu::ComputePipeline,
    bg: wgpu::BindGroup,
    n: u32,
    cells: u32,
}

impl GridPass {
    pub fn new(ctx: &Context, spec: Specialisation, b: &SolverBuffers) -> Self {
        use Bind::*;
        let (bgl, bg) = bind(
            ctx,
            "grid",
            &[Uniform(&b.sim), Read(&b.pos), ReadWrite(&b.cell), ReadWrite(&b.rank), ReadWrite(&b.count)],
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
