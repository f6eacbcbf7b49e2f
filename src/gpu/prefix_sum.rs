//! Exclusive prefix sum in place over a `u32` buffer (shaders/prefix_sum.wgsl),
//! multi-level: blocks of 256 are scanned and their totals scanned at the next level
//! until one block remains, then the block offsets are added back down. Three levels
//! cover 16.7M entries, each further level 256× more; dispatches split beyond 65 535.

use super::context::Context;
use super::params::ScanLevel;
use super::pipeline::{Bind, WORKGROUP, dispatch, group, layout, pipeline};
use super::shader::{COMMON, PREFIX_SUM, ShaderSource, Specialisation};
use super::shareable::uniform_bytes;
use wgpu::util::DeviceExt;

pub const SHADER: ShaderSource =
    ShaderSource { name: PREFIX_SUM.name, includes: PREFIX_SUM.needs, body: PREFIX_SUM.text };

/// The block scan on adapters with subgroups: entry `scan_blocks_sg` (docs/gpu.md, subgroups).
pub const SHADER_SUBGROUPS: ShaderSource = ShaderSource {
    name: "prefix_sum_sg.wgsl",
    includes: &[&COMMON, &PREFIX_SUM],
    body: include_str!("../../shaders/prefix_sum_sg.wgsl"),
};

pub struct PrefixSum {
    scan: wgpu::ComputePipeline,
    add: wgpu::ComputePipeline,
    /// Per level: its length and the bind group (data = this level, sums = the next).
    levels: Vec<(u32, wgpu::BindGroup)>,
    /// Keeps the block-sum buffers and level uniforms alive.
    _buffers: Vec<wgpu::Buffer>,
}

impl PrefixSum {
    /// Scans the first `n` entries of `data`.
    pub fn new(ctx: &Context, data: &wgpu::Buffer, n: u32) -> Self {
        let spec = Specialisation::plain(3);
        let mut lens = vec![n];
        while let Some(&last) = lens.last()
            && last > WORKGROUP
        {
            lens.push(last.div_ceil(WORKGROUP));
        }
        // One sums buffer per level; the top level's receives the grand total.
        let sums: Vec<wgpu::Buffer> = lens
            .iter()
            .enumerate()
            .map(|(k, &len)| {
                ctx.device.create_buffer(&wgpu::BufferDescriptor {
                    label: Some(&format!("prefix_sum block sums {k}")),
                    size: 4 * u64::from(len.div_ceil(WORKGROUP)),
                    usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC,
                    mapped_at_creation: false,
                })
            })
            .collect();
        let uniforms: Vec<wgpu::Buffer> = lens
            .iter()
            .enumerate()
            .map(|(k, &len)| {
                ctx.device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                    label: Some(&format!("prefix_sum level {k}")),
                    contents: &uniform_bytes(&ScanLevel { n: len }),
                    usage: wgpu::BufferUsages::UNIFORM,
                })
            })
            .collect();
        // Level k scans its data (the input, or the level below's sums) into its sums.
        let bindings = |k: usize| {
            let this = if k == 0 { data } else { &sums[k - 1] };
            [Bind::Uniform(&uniforms[k]), Bind::ReadWrite(this), Bind::ReadWrite(&sums[k])]
        };
        let bgl = layout(ctx, "prefix_sum", &bindings(0));
        let levels = (0..lens.len())
            .map(|k| (lens[k], group(ctx, &format!("prefix_sum level {k}"), &bgl, &bindings(k))))
            .collect();
        let scan = if ctx.subgroups {
            pipeline(ctx, &SHADER_SUBGROUPS, "scan_blocks_sg", spec, &bgl)
        } else {
            pipeline(ctx, &SHADER, "scan_blocks", spec, &bgl)
        };
        let add = pipeline(ctx, &SHADER, "add_sums", spec, &bgl);
        Self { scan, add, levels, _buffers: uniforms.into_iter().chain(sums).collect() }
    }

    pub fn encode(&self, pass: &mut wgpu::ComputePass<'_>) {
        for (len, bg) in &self.levels {
            dispatch(pass, &self.scan, bg, &[], *len);
        }
        for (len, bg) in self.levels.iter().rev().skip(1) {
            dispatch(pass, &self.add, bg, &[], *len);
        }
    }
}
