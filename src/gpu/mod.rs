//! The GPU compute path (wgpu/WGSL): the same stages as the CPU reference — `grid`
//! (cell index + count, `prefix_sum`, `scatter`), `density`, `forces`, `integrate` —
//! one `.rs`/`.wgsl` pair per stage, 2D and 3D from the same sources through override
//! constants, many steps per submission.

pub mod append;
pub mod buffers;
pub mod collide;
pub mod context;
pub mod curve;
pub mod density;
pub mod forces;
pub mod grid;
pub mod health;
pub mod integrate;
pub mod neighbours;
pub mod params;
pub mod particles;
pub mod prefix_sum;
pub mod scatter;
pub mod sensor;
pub mod shareable;
pub mod solver;
pub mod spheres;
pub mod surface;

pub use context::Context;
pub use solver::GpuSolver;

use crate::scene::KernelSet;
use crate::sim::plan::{Features, Plan, ViscosityTerm};

/// Threads per workgroup in every pass (WG in common.wgsl).
pub const WORKGROUP: u32 = 256;
/// Most workgroups per dispatch dimension (WebGPU's limit).
pub const MAX_GROUPS: u32 = 65_535;

const COMMON: &str = include_str!("../../shaders/common.wgsl");
const KERNELS: &str = include_str!("../../shaders/kernels.wgsl");
const CONTAINER: &str = include_str!("../../shaders/container.wgsl");
const FIELD: &str = include_str!("../../shaders/field.wgsl");
const SURFELS: &str = include_str!("../../shaders/surfels.wgsl");
const NEIGHBOURS: &str = include_str!("../../shaders/neighbours.wgsl");
const WALL: &str = include_str!("../../shaders/wall.wgsl");
const DENSITY: &str = include_str!("../../shaders/density.wgsl");
const PREFIX_SUM: &str = include_str!("../../shaders/prefix_sum.wgsl");

/// The shared files a stage may include, by name.
pub const INCLUDES: [(&str, &str); 8] = [
    ("kernels.wgsl", KERNELS),
    ("container.wgsl", CONTAINER),
    ("field.wgsl", FIELD),
    ("surfels.wgsl", SURFELS),
    ("neighbours.wgsl", NEIGHBOURS),
    ("wall.wgsl", WALL),
    ("density.wgsl", DENSITY),
    ("prefix_sum.wgsl", PREFIX_SUM),
];

/// A stage's shader: the file it is written in and the shared files it needs.
#[derive(Clone, Copy, Debug)]
pub struct ShaderSource {
    pub name: &'static str,
    pub includes: &'static [&'static str],
    pub body: &'static str,
}

impl ShaderSource {
    /// The module text: common.wgsl, the shared files in order, then the stage's own;
    /// `Err(name)` for an include that is not in `INCLUDES`.
    pub fn try_text(&self) -> Result<String, &'static str> {
        let mut s = format!("{COMMON}\n");
        for &inc in self.includes {
            let (_, text) = INCLUDES.iter().find(|(n, _)| *n == inc).ok_or(inc)?;
            s.push_str(text);
            s.push('\n');
        }
        s.push_str(self.body);
        Ok(s)
    }

    /// The module text. An unknown include is a programming error, caught by the shader
    /// tests (tests/gpu_shaders.rs), so it panics here rather than compiling less.
    pub fn text(&self) -> String {
        match self.try_text() {
            Ok(s) => s,
            Err(inc) => panic!("{}: unknown WGSL include {inc:?}", self.name),
        }
    }
}

/// Every stage's shader (and the collision test hook's), for the passes and for the
/// validation tests.
pub const SHADERS: [ShaderSource; 13] = [
    grid::SHADER,
    prefix_sum::SHADER,
    prefix_sum::SHADER_SUBGROUPS,
    scatter::SHADER,
    density::SHADER,
    density::SHADER_SUBGROUPS,
    forces::SHADER,
    integrate::SHADER,
    collide::SHADER,
    health::SHADER,
    spheres::SHADER,
    curve::SHADER,
    sensor::SHADER,
];

/// The specialisation of a scene: the plan's features and the neighbour-list slots as
/// override constants shared by every pipeline, so code a scene does not use is not
/// compiled in.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Specialisation {
    pub features: Features,
    /// Neighbour-list slots per particle (`NEIGHBOUR_SLOTS`); 0: `forces` scans the
    /// cells (src/gpu/neighbours.rs picks it for the solver's buffers).
    pub neighbour_slots: u32,
}

impl Specialisation {
    pub fn of(p: &crate::sim::params::Params) -> Self {
        Self { features: Plan::of(p).features, neighbour_slots: 0 }
    }

    /// No optional feature (for passes that use none, and test hooks).
    pub fn plain(dim: u32) -> Self {
        let features = Features {
            dim,
            kernel: KernelSet::Muller,
            viscosity: ViscosityTerm::None,
            tait: false,
            central_force: false,
            friction: false,
            v_max: false,
            symmetric_pressure: false,
            wall_density: false,
        };
        Self { features, neighbour_slots: 0 }
    }

    /// The overrides the module `src` declares (naga rejects unknown names): each
    /// feature under its own name in upper case.
    pub fn constants(&self, src: &str) -> Vec<(&'static str, f64)> {
        let f = &self.features;
        let flag = |b: bool| f64::from(u8::from(b));
        let all = [
            ("DIM", f64::from(f.dim)),
            ("KERNEL", f64::from(f.kernel as u32)),
            ("VISCOSITY", f64::from(f.viscosity as u32)),
            ("TAIT", flag(f.tait)),
            ("CENTRAL_FORCE", flag(f.central_force)),
            ("FRICTION", flag(f.friction)),
            ("SYMMETRIC_PRESSURE", flag(f.symmetric_pressure)),
            ("WALL_DENSITY", flag(f.wall_density)),
            ("NEIGHBOUR_SLOTS", f64::from(self.neighbour_slots)),
        ];
        all.into_iter().filter(|(name, _)| src.contains(&format!("override {name}:"))).collect()
    }
}

/// How a binding is used.
#[derive(Clone, Copy, Debug)]
pub enum Bind {
    Uniform,
    /// A uniform read at a per-step dynamic offset.
    StepUniform,
    Read,
    ReadWrite,
}

/// A bind group layout of buffers, bindings numbered in order.
pub fn layout(ctx: &Context, label: &str, binds: &[Bind]) -> wgpu::BindGroupLayout {
    let entries: Vec<_> = binds
        .iter()
        .enumerate()
        .map(|(i, b)| wgpu::BindGroupLayoutEntry {
            binding: i as u32,
            visibility: wgpu::ShaderStages::COMPUTE,
            ty: wgpu::BindingType::Buffer {
                ty: match b {
                    Bind::Uniform | Bind::StepUniform => wgpu::BufferBindingType::Uniform,
                    Bind::Read => wgpu::BufferBindingType::Storage { read_only: true },
                    Bind::ReadWrite => wgpu::BufferBindingType::Storage { read_only: false },
                },
                has_dynamic_offset: matches!(b, Bind::StepUniform),
                min_binding_size: None,
            },
            count: None,
        })
        .collect();
    ctx.device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor { label: Some(label), entries: &entries })
}

/// Builds the compute pipeline of one entry point of a stage's shader.
pub fn pipeline(
    ctx: &Context,
    src: &ShaderSource,
    entry: &str,
    spec: Specialisation,
    bgl: &wgpu::BindGroupLayout,
) -> wgpu::ComputePipeline {
    let label = format!("{}:{entry}", src.name);
    let layout = ctx.device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
        label: Some(&label),
        bind_group_layouts: &[Some(bgl)],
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

/// A bind group over whole buffers, in binding order; a `(buffer, size)` entry binds
/// only the first `size` bytes (the per-step uniform).
pub fn bind_group(
    ctx: &Context,
    label: &str,
    layout: &wgpu::BindGroupLayout,
    buffers: &[(&wgpu::Buffer, Option<u64>)],
) -> wgpu::BindGroup {
    let entries: Vec<_> = buffers
        .iter()
        .enumerate()
        .map(|(i, (b, size))| wgpu::BindGroupEntry {
            binding: i as u32,
            resource: wgpu::BindingResource::Buffer(wgpu::BufferBinding {
                buffer: b,
                offset: 0,
                size: size.and_then(std::num::NonZeroU64::new),
            }),
        })
        .collect();
    ctx.device.create_bind_group(&wgpu::BindGroupDescriptor { label: Some(label), layout, entries: &entries })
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
