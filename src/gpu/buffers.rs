//! The buffers the passes bind, apart from the pipelines: the scene's (`SolverBuffers`, the
//! step's stages) and the surface passes' inputs and surfel outputs, so that a stage
//! imports the buffers it binds and not the solver or the surface passes that build it.

use super::context::{Context, GpuError};
use super::neighbours;
use super::params::{Control, Sim, Step, TimelineHead, timeline_frames};
use super::shareable::{storage_bytes, uniform_bytes};
use crate::sim::params::Params;
use crate::sim::timeline::Overrides;
use crate::sim::wall::WallTable;
use crate::surface::Surfel;
use encase::{ShaderSize, ShaderType};
use wgpu::util::DeviceExt;

/// Steps encoded in one submission at most (entries in the step uniform).
pub const BATCH: u32 = 128;

/// Every buffer of a scene, sized from its particle and cell counts.
pub struct SolverBuffers {
    pub n: u32,
    pub cells: u32,
    pub sim: wgpu::Buffer,
    pub steps: wgpu::Buffer,
    /// The step entries' alignment: the uniform offset alignment, 32 at least.
    pub step_align: u64,
    /// Bytes of one step entry (the binding's size).
    pub step_size: u64,
    pub pos: wgpu::Buffer,
    pub vel: wgpu::Buffer,
    pub id: wgpu::Buffer,
    pub cell: wgpu::Buffer,
    pub rank: wgpu::Buffer,
    /// Per-cell counts, scanned in place into the cell starts (cells + 1 entries).
    pub count: wgpu::Buffer,
    pub pos_s: wgpu::Buffer,
    pub vel_s: wgpu::Buffer,
    pub id_s: wgpu::Buffer,
    pub cell_s: wgpu::Buffer,
    pub density: wgpu::Buffer,
    pub pressure: wgpu::Buffer,
    pub accel: wgpu::Buffer,
    /// Per sorted particle, written by `density` for `forces`: (position, pressure
    /// term) and (velocity, density), so that a neighbour costs two loads.
    pub xq_s: wgpu::Buffer,
    pub vr_s: wgpu::Buffer,
    /// The wall tables (`WallTable::gpu_f32`; docs/model.md, walls), bound even when
    /// walls do not count.
    pub wall_table: wgpu::Buffer,
    /// The walls' Γ⃗ per sorted particle: written by density, read by forces.
    pub wall_s: wgpu::Buffer,
    /// Neighbour-list slots per particle (0: no lists; src/gpu/neighbours.rs).
    pub slots: u32,
    /// `slots` neighbours per particle, half in each buffer (one storage binding each),
    /// written by `density`, read by `forces`.
    pub nbr: wgpu::Buffer,
    pub nbr_hi: wgpu::Buffer,
    /// Neighbours (bits 0–15) and list words (16–31) per particle (more words than
    /// `slots / 2`: the list overflowed, and `forces` scans the cells for that particle).
    pub nbr_count: wgpu::Buffer,
    /// DFSPH (one element each otherwise, bound but unused): α, this round's source
    /// and stiffness step, the stiffness applied in all (one vec4 per sorted particle),
    /// the warm start as the last step left it and re-ordered by scatter, the
    /// workgroups' partial sums, and the clock with the running solve's state.
    pub solve: wgpu::Buffer,
    pub warm: wgpu::Buffer,
    pub warm_s: wgpu::Buffer,
    pub partial: wgpu::Buffer,
    pub control: wgpu::Buffer,
    /// The indirect dispatch arguments of the solves' rounds.
    pub rounds: wgpu::Buffer,
    /// The timeline the incompressible solver evaluates at its clock's time
    /// (src/gpu/timeline.rs): the counts with the viewer's overrides, and the frames.
    pub timeline_head: wgpu::Buffer,
    pub timeline_frames: wgpu::Buffer,
}

const STORAGE: wgpu::BufferUsages =
    wgpu::BufferUsages::STORAGE.union(wgpu::BufferUsages::COPY_SRC).union(wgpu::BufferUsages::COPY_DST);

impl SolverBuffers {
    pub(super) fn new(ctx: &Context, p: &Params, points: &[[f64; 3]], slots: Option<u32>) -> Result<Self, GpuError> {
        let n = u32::try_from(points.len()).map_err(|_| GpuError::Limit {
            what: "the particle count".into(),
            needed: points.len() as u64,
            limit: "u32 particle index",
            max: u64::from(u32::MAX),
        })?;
        let sim = Sim::new(p, n);
        let cells = sim.dims.0[3];
        let vec4 = 16 * u64::from(n.max(1));
        let word = 4 * u64::from(n.max(1));
        let slots = slots.map_or_else(|| neighbours::choose(ctx, p, n), |s| s.div_ceil(4) * 4);
        let list = neighbours::half_bytes(n, slots);
        for (what, bytes) in
            [("particle vectors", vec4), ("cell counts", 4 * (u64::from(cells) + 1)), ("neighbour lists", list)]
        {
            ctx.check_storage(what, bytes)?;
        }
        let d = &ctx.device;
        let storage = |label: &str, size: u64| {
            d.create_buffer(&wgpu::BufferDescriptor {
                label: Some(label),
                size,
                usage: STORAGE,
                mapped_at_creation: false,
            })
        };
        let init = |label: &str, contents: &[u8]| {
            d.create_buffer_init(&wgpu::util::BufferInitDescriptor { label: Some(label), contents, usage: STORAGE })
        };
        let mut pos4: Vec<[f32; 4]> = points.iter().map(|q| [q[0] as f32, q[1] as f32, q[2] as f32, 0.0]).collect();
        if pos4.is_empty() {
            pos4.push([0.0; 4]);
        }
        let ids: Vec<u32> = (0..n.max(1)).collect();
        let solver_word = if p.dfsph.is_some() { word } else { 4 };
        let groups = 4 * u64::from(n.div_ceil(super::pipeline::WORKGROUP).max(1));
        // encase's dynamic uniform buffer takes no alignment under WebGPU's least, 32; the
        // incompressible solver's timeline pass writes the entries as storage.
        let limits = d.limits();
        let step_align =
            u64::from(limits.min_uniform_buffer_offset_alignment.max(limits.min_storage_buffer_offset_alignment))
                .max(32);
        let step_size = Step::min_size().get();
        Ok(Self {
            n,
            cells,
            sim: d.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some("sim constants"),
                contents: &uniform_bytes(&sim),
                usage: wgpu::BufferUsages::UNIFORM,
            }),
            steps: d.create_buffer(&wgpu::BufferDescriptor {
                label: Some("per-step timeline"),
                size: step_size.next_multiple_of(step_align) * u64::from(BATCH),
                usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_DST,
                mapped_at_creation: false,
            }),
            step_align,
            step_size,
            pos: init("pos", bytemuck::cast_slice(&pos4)),
            vel: storage("vel", vec4),
            id: init("id", bytemuck::cast_slice(&ids)),
            cell: storage("cell", word),
            rank: storage("rank", word),
            count: storage("cell counts / starts", 4 * (u64::from(cells) + 1)),
            pos_s: storage("pos sorted", vec4),
            vel_s: storage("vel sorted", vec4),
            id_s: storage("id sorted", word),
            cell_s: storage("cell sorted", word),
            density: storage("density", word),
            pressure: storage("pressure", word),
            accel: storage("accel", vec4),
            xq_s: storage("sorted position, pressure term", vec4),
            vr_s: storage("sorted velocity, density", vec4),
            wall_table: init("wall table", bytemuck::cast_slice(&wall_table(p))),
            wall_s: storage("sorted walls' pressure vector", vec4),
            slots,
            nbr: storage("neighbour lists, first half", list),
            nbr_hi: storage("neighbour lists, second half", list),
            nbr_count: storage("neighbour counts", word),
            solve: storage("dfsph alpha, source, stiffness step and applied", 4 * solver_word),
            warm: storage("dfsph warm start", 2 * solver_word),
            warm_s: storage("dfsph warm start sorted", 2 * solver_word),
            partial: storage("dfsph partial sums", groups),
            control: d.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some("dfsph control"),
                contents: &storage_bytes(&Control::start(p, n)),
                usage: STORAGE,
            }),
            rounds: d.create_buffer(&wgpu::BufferDescriptor {
                label: Some("dfsph rounds' dispatch arguments"),
                size: 16,
                usage: STORAGE | wgpu::BufferUsages::INDIRECT,
                mapped_at_creation: false,
            }),
            timeline_head: d.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some("timeline counts and overrides"),
                contents: &uniform_bytes(&TimelineHead::new(&p.timeline, &Overrides::default())),
                usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            }),
            timeline_frames: init("timeline frames", bytemuck::cast_slice(&timeline_frames(&p.timeline))),
        })
    }
}

/// The scene's wall tables as f32, rounded as `Consts<f32>` rounds them.
fn wall_table(p: &Params) -> Vec<[f32; 4]> {
    WallTable::of(p).gpu_f32()
}

/// The buffers the extraction stages read.
pub struct SurfaceInputs<'a> {
    pub sim: &'a wgpu::Buffer,
    pub surf: &'a wgpu::Buffer,
    pub start: &'a wgpu::Buffer,
    pub pos_s: &'a wgpu::Buffer,
    pub rho_s: &'a wgpu::Buffer,
    pub p_s: &'a wgpu::Buffer,
}

/// The surfel array (bound to its first `capacity` entries), the counter and the
/// indirect draw arguments.
pub struct SurfelBuffers {
    pub surfels: wgpu::Buffer,
    pub counter: wgpu::Buffer,
    pub indirect: wgpu::Buffer,
    capacity: u32,
}

/// Bytes per surfel.
pub const SURFEL: u64 = Surfel::SHADER_SIZE.get();
/// The guard region's fill (an f32 NaN pattern no pass writes).
pub const GUARD_WORD: u32 = 0xFFFF_FFFF;

impl SurfelBuffers {
    /// `guard` surfels past the bound range are filled with `GUARD_WORD` (tests check
    /// that no pass writes there).
    pub(super) fn new(ctx: &Context, capacity: u32, guard: u32) -> Result<Self, GpuError> {
        let bytes = SURFEL * u64::from(capacity.max(1) + guard);
        ctx.check_storage("the surfels", bytes)?;
        let d = &ctx.device;
        let usage = wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC | wgpu::BufferUsages::COPY_DST;
        let mut fill = vec![0u32; (bytes / 4) as usize];
        fill[(SURFEL / 4 * u64::from(capacity.max(1))) as usize..].fill(GUARD_WORD);
        Ok(Self {
            surfels: d.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some("surfels"),
                contents: bytemuck::cast_slice(&fill),
                usage,
            }),
            counter: d.create_buffer(&wgpu::BufferDescriptor {
                label: Some("surfel counter"),
                size: 4,
                usage,
                mapped_at_creation: false,
            }),
            indirect: d.create_buffer(&wgpu::BufferDescriptor {
                label: Some("surfel draw arguments"),
                size: std::mem::size_of::<wgpu::util::DrawIndirectArgs>() as u64,
                usage: usage | wgpu::BufferUsages::INDIRECT,
                mapped_at_creation: false,
            }),
            capacity: capacity.max(1),
        })
    }

    pub fn capacity(&self) -> u32 {
        self.capacity
    }

    pub fn bound_bytes(&self) -> u64 {
        SURFEL * u64::from(self.capacity)
    }
}
