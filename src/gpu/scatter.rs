//! Stage `grid`, part 2 (shaders/scatter.wgsl): reorder positions, velocities, ids
//! and cells (and DFSPH's warm start) into cell order.

use super::buffers::SolverBuffers;
use super::context::Context;
use super::pipeline::{Bind, bind, dispatch, pipeline};
use super::shader::{COMMON, ShaderSource, Specialisation};

pub const SHADER: ShaderSource =
    ShaderSource { name: "scatter.wgsl", includes: &[&COMMON], body: include_str!("../../shaders/scatter.wgsl") };
/// DFSPH's warm start, apart so that neither pass binds more than 10 storage buffers
/// (a browser's limit, docs/web.md).
pub const WARM_SHADER: ShaderSource = ShaderSource {
    name: "scatter_warm.wgsl",
    includes: &[&COMMON],
    body: include_str!("../../shaders/scatter_warm.wgsl"),
};

pub struct ScatterPass {
    pipe: wgpu::ComputePipeline,
    bg: wgpu::BindGroup,
    warm: Option<(wgpu::ComputePipeline, wgpu::BindGroup)>,
    n: u32,
}

impl ScatterPass {
    pub fn new(ctx: &Context, spec: Specialisation, b: &SolverBuffers) -> Self {
        use Bind::*;
        let (bgl, bg) = bind(
            ctx,
            "scatter",
            &[
                Uniform(&b.sim),
                Read(&b.cell),
                Read(&b.rank),
                Read(&b.count),
                Read(&b.pos),
                Read(&b.vel),
                Read(&b.id),
                ReadWrite(&b.pos_s),
                ReadWrite(&b.vel_s),
                ReadWrite(&b.id_s),
                ReadWrite(&b.cell_s),
            ],
        );
        let warm = spec.features.dfsph.then(|| {
            let (bgl, bg) = bind(
                ctx,
                "scatter warm start",
                &[Uniform(&b.sim), Read(&b.cell), Read(&b.rank), Read(&b.count), Read(&b.warm), ReadWrite(&b.warm_s)],
            );
            (pipeline(ctx, &WARM_SHADER, "main", spec, &bgl), bg)
        });
        Self { pipe: pipeline(ctx, &SHADER, "main", spec, &bgl), bg, warm, n: b.n }
    }

    pub fn encode(&self, pass: &mut wgpu::ComputePass<'_>) {
        dispatch(pass, &self.pipe, &self.bg, &[], self.n);
        if let Some((pipe, bg)) = &self.warm {
            dispatch(pass, pipe, bg, &[], self.n);
        }
    }
}
