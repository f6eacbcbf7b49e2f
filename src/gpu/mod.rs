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

/// The specialisation of a scene: the plan's features as override constants shared by
/// every pipeline, so code a scene does not use is not compiled in.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Specialisation {
    pub dim: u32,
    pub bspline: bool,
    /// 0 Laplacian, 1 Monaghan, 2 none.
    pub viscosity: u32,
    pub tait: bool,
    pub central: bool,
    pub friction: bool,
    pub symmetric: bool,
    pub wall: bool,
    /// Neighbour-list slots per particle (NLIST); 0: `forces` scans the cells
    /// (src/gpu/neighbours.rs picks it for the solver's buffers).
    pub neighbours: u32,
}

impl Specialisation {
    pub fn of(p: &crate::sim::params::Params) -> Self {
        use crate::sim::plan::{Plan, ViscosityTerm};
        let f = Plan::of(p).features;
        Self {
            dim: f.dim,
            bspline: f.kernel == crate::sim::kernels::KernelSet::Bspline,
            viscosity: match f.viscosity {
                ViscosityTerm::Laplacian => 0,
                ViscosityTerm::Monaghan => 1,
                ViscosityTerm::None => 2,
            },
            tait: f.tait,
            central: f.central_force,
            friction: f.friction,
            symmetric: f.symmetric_pressure,
            wall: f.wall_density,
            neighbours: 0,
        }
    }

    /// No optional feature (for passes that use none, and test hooks).
    pub fn plain(dim: u32) -> Self {
        Self {
            dim,
            bspline: false,
            viscosity: 0,
            tait: false,
            central: false,
            friction: false,
            symmetric: false,
            wall: false,
            neighbours: 0,
        }
    }

    /// The overrides the module `src` declares (naga rejects unknown names).
    pub fn constants(&self, src: &str) -> Vec<(&'static str, f64)> {
        let flag = |b: bool| f64::from(u8::from(b));
        let all = [
            ("DIM", f64::from(self.dim)),
            ("KERNEL", flag(self.bspline)),
            ("VISC", f64::from(self.viscosity)),
            ("EOS", flag(self.tait)),
            ("CENTRAL", flag(self.central)),
            ("FRICTION", flag(self.friction)),
            ("PRESSURE", flag(self.symmetric)),
            ("WALL", flag(self.wall)),
            ("NLIST", f64::from(self.neighbours)),
        ];
        all.into_iter().filter(|(name, _)| src.contains(&format!("override {name}"))).collect()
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
