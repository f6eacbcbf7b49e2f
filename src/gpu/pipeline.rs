//! The compute passes' plumbing: a pass's bindings as one list (each a use and its
//! buffer, numbered in order), its pipelines from a [`ShaderSource`] and the scene's
//! [`Specialisation`], and dispatches split beyond 65 535 workgroups.

use super::context::Context;
use super::shader::{ShaderSource, Specialisation};

/// Threads per workgroup in every pass (WG in common.wgsl).
pub const WORKGROUP: u32 = 256;
/// Most workgroups per dispatch dimension (WebGPU's limit).
pub const MAX_GROUPS: u32 = 65_535;

/// One binding: how it is used, and the buffer bound there.
#[derive(Clone, Copy, Debug)]
pub enum Bind<'a> {
    Uniform(&'a wgpu::Buffer),
    /// A uniform read at a per-step dynamic offset, its first `size` bytes bound.
    StepUniform(&'a wgpu::Buffer, u64),
    Read(&'a wgpu::Buffer),
    ReadWrite(&'a wgpu::Buffer),
    /// Read-write, its first `size` bytes bound (past them: the surfels' guard).
    ReadWriteFirst(&'a wgpu::Buffer, u64),
    /// A per-step entry written at a dynamic offset, its first `size` bytes bound.
    StepStorage(&'a wgpu::Buffer, u64),
}

impl Bind<'_> {
    /// A storage buffer (counted against `max_storage_buffers_per_shader_stage`).
    pub fn is_storage(&self) -> bool {
        matches!(self, Bind::Read(_) | Bind::ReadWrite(_) | Bind::ReadWriteFirst(..) | Bind::StepStorage(..))
    }

    fn ty(&self) -> wgpu::BufferBindingType {
        match self {
            Bind::Uniform(_) | Bind::StepUniform(..) => wgpu::BufferBindingType::Uniform,
            Bind::Read(_) => wgpu::BufferBindingType::Storage { read_only: true },
            Bind::ReadWrite(_) | Bind::ReadWriteFirst(..) | Bind::StepStorage(..) => {
                wgpu::BufferBindingType::Storage { read_only: false }
            }
        }
    }

    fn resource(&self) -> wgpu::BindingResource<'_> {
        let (buffer, size) = match *self {
            Bind::Uniform(b) | Bind::Read(b) | Bind::ReadWrite(b) => (b, None),
            Bind::StepUniform(b, size) | Bind::ReadWriteFirst(b, size) | Bind::StepStorage(b, size) => {
                (b, std::num::NonZeroU64::new(size))
            }
        };
        wgpu::BindingResource::Buffer(wgpu::BufferBinding { buffer, offset: 0, size })
    }
}

/// The bind group layout of `bindings`, binding i the i-th.
pub fn layout(ctx: &Context, label: &str, bindings: &[Bind]) -> wgpu::BindGroupLayout {
    layout_of(ctx, label, &numbered(bindings))
}

/// The bind group of `bindings` on `layout` (made from bindings of the same uses).
pub fn group(ctx: &Context, label: &str, layout: &wgpu::BindGroupLayout, bindings: &[Bind]) -> wgpu::BindGroup {
    group_of(ctx, label, layout, &numbered(bindings))
}

fn numbered<'a, 'b>(bindings: &'b [Bind<'a>]) -> Vec<(u32, &'b Bind<'a>)> {
    bindings.iter().enumerate().map(|(i, b)| (i as u32, b)).collect()
}

fn layout_of(ctx: &Context, label: &str, bindings: &[(u32, &Bind)]) -> wgpu::BindGroupLayout {
    let entries: Vec<_> = bindings
        .iter()
        .map(|&(i, b)| wgpu::BindGroupLayoutEntry {
            binding: i,
            visibility: wgpu::ShaderStages::COMPUTE,
            ty: wgpu::BindingType::Buffer {
                ty: b.ty(),
                has_dynamic_offset: matches!(b, Bind::StepUniform(..) | Bind::StepStorage(..)),
                min_binding_size: None,
            },
            count: None,
        })
        .collect();
    ctx.device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor { label: Some(label), entries: &entries })
}

fn group_of(ctx: &Context, label: &str, layout: &wgpu::BindGroupLayout, bindings: &[(u32, &Bind)]) -> wgpu::BindGroup {
    let entries: Vec<_> =
        bindings.iter().map(|&(i, b)| wgpu::BindGroupEntry { binding: i, resource: b.resource() }).collect();
    ctx.device.create_bind_group(&wgpu::BindGroupDescriptor { label: Some(label), layout, entries: &entries })
}

/// The layout and the bind group of the bindings numbered `used` out of `bindings`
/// (binding i the i-th): a stage whose entry points each use part of a long list binds
/// only that part, which keeps each under a browser's 10 storage buffers a stage.
pub fn bind_subset(
    ctx: &Context,
    label: &str,
    bindings: &[Bind],
    used: &[u32],
) -> (wgpu::BindGroupLayout, wgpu::BindGroup) {
    let picked: Vec<(u32, &Bind)> = used.iter().map(|&i| (i, &bindings[i as usize])).collect();
    let bgl = layout_of(ctx, label, &picked);
    let bg = group_of(ctx, label, &bgl, &picked);
    (bgl, bg)
}

/// The layout and the bind group of `bindings`.
pub fn bind(ctx: &Context, label: &str, bindings: &[Bind]) -> (wgpu::BindGroupLayout, wgpu::BindGroup) {
    let bgl = layout(ctx, label, bindings);
    let bg = group(ctx, label, &bgl, bindings);
    (bgl, bg)
}

/// Builds the compute pipeline of one entry point of a stage's shader.
pub fn pipeline(
    ctx: &Context,
    src: &ShaderSource,
    entry: &str,
    spec: Specialisation,
    bgl: &wgpu::BindGroupLayout,
) -> wgpu::ComputePipeline {
    pipeline_groups(ctx, src, entry, spec, &[bgl])
}

/// The same with bind groups 0, 1, … laid out by `bgls`.
pub fn pipeline_groups(
    ctx: &Context,
    src: &ShaderSource,
    entry: &str,
    spec: Specialisation,
    bgls: &[&wgpu::BindGroupLayout],
) -> wgpu::ComputePipeline {
    let label = format!("{}:{entry}", src.name);
    let groups: Vec<Option<&wgpu::BindGroupLayout>> = bgls.iter().map(|&b| Some(b)).collect();
    let layout = ctx.device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
        label: Some(&label),
        bind_group_layouts: &groups,
        immediate_size: 0,
    });
    let text = src.text();
    let module = ctx.device.create_shader_module(wgpu::ShaderModuleDescriptor {
        label: Some(src.name),
        source: wgpu::ShaderSource::Wgsl(text.as_str().into()),
    });
    let constants = spec.constants(&text);
    ctx.device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
        label: Some(&label),
        layout: Some(&layout),
        module: &module,
        entry_point: Some(entry),
        compilation_options: wgpu::PipelineCompilationOptions { constants: &constants, ..Default::default() },
        cache: None,
    })
}

/// Workgroups for `n` threads, split over y beyond 65 535 (see `flat_group`).
pub fn groups(n: u32) -> (u32, u32) {
    let g = n.div_ceil(WORKGROUP).max(1);
    let x = g.min(MAX_GROUPS);
    (x, g.div_ceil(x))
}

/// Records one dispatch of `pipe` over `n` threads.
pub fn dispatch(
    pass: &mut wgpu::ComputePass<'_>,
    pipe: &wgpu::ComputePipeline,
    bg: &wgpu::BindGroup,
    offsets: &[u32],
    n: u32,
) {
    let (x, y) = groups(n);
    pass.set_pipeline(pipe);
    pass.set_bind_group(0, bg, offsets);
    pass.dispatch_workgroups(x, y, 1);
}
