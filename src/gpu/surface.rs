//! The surface and sensor passes after the simulation steps (docs/surface.md): the
//! solver's sort re-run at the current positions, the density there (into buffers of
//! our own, so the solver's stay in the step's order for the renderer), then marching
//! spheres (3D) or the level curve (2D), and the sensor slice. Surfels are appended to
//! a buffer of fixed capacity through an atomic counter and the indirect draw arguments
//! are written on the GPU, so drawing needs no readback.

use super::append::AppendPass;
use super::buffers::{SURFEL, SurfaceInputs, SurfelBuffers};
use super::carriers::CarriersPass;
use super::context::{Context, GpuError};
use super::density::DensityPass;
use super::params::{Sensor, Surf};
use super::sensor::SamplePass;
use super::shareable::{Vec4, read_storage, uniform_bytes};
use super::solver::GpuSolver;
use super::{curve, spheres, spray};
use crate::sim::params::Params;
use crate::sim::solver::Solver;
use crate::surface::curve::Corners;
use crate::surface::field::HALVINGS;
use crate::surface::sensor::{SensorParams, SliceFrame};
use crate::surface::{FieldKind, Refine, SurfaceError, SurfaceParams, Surfel};
use wgpu::util::DeviceExt;

/// The guard region's fill (tests read it back).
pub use super::buffers::GUARD_WORD;

/// Sizes and the optional sensor.
#[derive(Clone, Copy, Debug, Default)]
pub struct Options {
    /// Surfel capacity (default: `default_capacity`).
    pub capacity: Option<u32>,
    /// Guarded surfels past the capacity (tests).
    pub guard: u32,
    pub sensor: Option<SensorParams>,
}

/// Room for the surfels of N particles: all k N when small, else a quarter (surface
/// particles are a minority), at most 4M (128 MiB). 2D: one per corner.
pub fn default_capacity(dim: u32, n: u32, sp: &SurfaceParams) -> u32 {
    if dim == 2 {
        return (sp.resolution + 1) * (sp.resolution + 1);
    }
    let all = u64::from(n) * u64::from(sp.template_points);
    all.min((all / 4).max(1 << 16)).min(1 << 22) as u32
}

struct SensorState {
    pass: SamplePass,
    uniform: wgpu::Buffer,
    samples: wgpu::Buffer,
    k: u32,
    dim: u32,
    bounds: ([f64; 3], [f64; 3]),
    _accel_s: wgpu::Buffer,
}

pub struct SurfacePasses {
    density: DensityPass,
    /// Spray (flags and droplets), then in 3D the carriers and marching spheres, in 2D
    /// the level curve.
    spray: AppendPass,
    carriers: Option<CarriersPass>,
    extract: AppendPass,
    /// The carriers' dispatch arguments and count (cleared before each run).
    args: wgpu::Buffer,
    out: SurfelBuffers,
    droplets: SurfelBuffers,
    sensor: Option<SensorState>,
    _buffers: [wgpu::Buffer; 7],
}

/// The `Surf` uniform of a scene.
pub fn surf_uniform(p: &Params, sp: &SurfaceParams) -> Surf {
    let g = Corners::new(&p.container, sp.resolution);
    let (lo, hi) = sp.window(p.support, (p.dim == 2).then_some(g.cell));
    let (box_lo, box_hi) = p.container.bounds();
    let face = |f: [f64; 3]| Vec4([f[0] as f32, f[1] as f32, f[2] as f32, 0.0]);
    Surf {
        window: Vec4([lo as f32, hi as f32, sp.descent_alpha as f32, sp.iso as f32]),
        grid: Vec4([g.min[0], g.min[1], g.cell[0], g.cell[1]]),
        k: sp.template_points,
        steps: sp.descent_steps,
        field: u32::from(sp.field == FieldKind::ZhuBridson),
        refine: u32::from(sp.refine == Refine::Newton),
        radius: if p.dim == 2 { g.half_length() } else { sp.splat_radius(p.support) as f32 },
        zb_radius: (sp.zb_radius * p.support) as f32,
        res: sp.resolution,
        halvings: HALVINGS,
        spray: sp.spray_neighbours(p.dim, p.support, p.spacing),
        droplet_radius: (0.5 * p.spacing) as f32,
        rim: sp.rim_neighbours(p.dim, p.support, p.spacing),
        cap: sp.cap as f32,
        lean2: sp.lean2(p.spacing) as f32,
        lo: face(box_lo),
        hi: face(box_hi),
    }
}

fn sensor_uniform(f: &SliceFrame, sp: &SensorParams) -> Sensor {
    let v = |a: [f32; 3]| Vec4([a[0], a[1], a[2], 0.0]);
    Sensor { origin: v(f.origin), du: v(f.du), dv: v(f.dv), k: f.k, quantity: sp.quantity.code() }
}

impl SurfacePasses {
    pub fn new(solver: &GpuSolver, sp: &SurfaceParams, opts: &Options) -> Result<Self, GpuError> {
        sp.validate()?;
        let (ctx, p, b, spec) = (solver.context(), solver.params(), solver.buffers(), solver.specialisation());
        let d = &ctx.device;
        let word = 4 * u64::from(b.n.max(1));
        let storage = |label: &str, size: u64| {
            d.create_buffer(&wgpu::BufferDescriptor {
                label: Some(label),
                size,
                usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC,
                mapped_at_creation: false,
            })
        };
        let rho_s = storage("surface density", word);
        let p_s = storage("surface pressure", word);
        let surf = d.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("surface constants"),
            contents: &uniform_bytes(&surf_uniform(p, sp)),
            usage: wgpu::BufferUsages::UNIFORM,
        });
        let mut template: Vec<[f32; 4]> = sp.template(p.support).iter().map(|e| [e[0], e[1], e[2], 0.0]).collect();
        template.resize(template.len().max(1), [0.0; 4]);
        let points = d.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("marching-spheres template"),
            contents: bytemuck::cast_slice(&template),
            usage: wgpu::BufferUsages::STORAGE,
        });
        let capacity = opts.capacity.unwrap_or_else(|| default_capacity(p.dim, b.n, sp));
        let out = SurfelBuffers::new(ctx, capacity, opts.guard)?;
        // At most one droplet per particle: never full.
        let droplets = SurfelBuffers::new(ctx, b.n.max(1), 0)?;
        let flags = storage("spray flags", word);
        let field = storage("surface field particles", 4 * word);
        // One `Carrier` (shaders/field.wgsl: a lean and an index, 16 bytes) a particle.
        let list = storage("marching-spheres carriers", 4 * word);
        let args = d.create_buffer(&wgpu::BufferDescriptor {
            label: Some("marching-spheres dispatch"),
            size: 16,
            usage: wgpu::BufferUsages::STORAGE
                | wgpu::BufferUsages::INDIRECT
                | wgpu::BufferUsages::COPY_DST
                | wgpu::BufferUsages::COPY_SRC,
            mapped_at_creation: false,
        });
        let scope = d.push_error_scope(wgpu::ErrorFilter::Validation);
        let density = DensityPass::with_outputs(ctx, spec, b, &rho_s, &p_s);
        let inputs =
            SurfaceInputs { sim: &b.sim, surf: &surf, start: &b.count, pos_s: &b.pos_s, rho_s: &rho_s, p_s: &p_s };
        let spray = spray::pass(ctx, spec, &inputs, [&flags, &field], &droplets, b.n);
        let (carriers, extract) = if p.dim == 3 {
            b.n.checked_mul(sp.template_points).ok_or(GpuError::Limit {
                what: "marching spheres".into(),
                needed: u64::from(b.n) * u64::from(sp.template_points),
                limit: "u32 thread index (particles × template points)",
                max: u64::from(u32::MAX),
            })?;
            let carriers = CarriersPass::new(ctx, spec, &inputs, [&flags, &field, &list, &args], b.n);
            (Some(carriers), spheres::pass(ctx, spec, &inputs, [&points, &field, &list, &args], &out))
        } else {
            (None, curve::pass(ctx, spec, &inputs, &field, &out, sp.resolution))
        };
        let sensor = match opts.sensor {
            None => None,
            Some(ssp) => {
                let bounds = p.container.bounds();
                let frame = SliceFrame::new(&ssp, p.dim, bounds.0, bounds.1)?;
                let uniform = d.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                    label: Some("sensor constants"),
                    contents: &uniform_bytes(&sensor_uniform(&frame, &ssp)),
                    usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
                });
                let side = u64::from(ssp.k + 1);
                ctx.check_storage("the sensor samples", 16 * side * side)?;
                let samples = storage("sensor samples", 16 * side * side);
                let accel_s = storage("sensor accelerations", 16 * u64::from(b.n.max(1)));
                let pass = SamplePass::new(ctx, spec, b, &inputs, &uniform, &accel_s, &samples, ssp.k);
                Some(SensorState { pass, uniform, samples, k: ssp.k, dim: p.dim, bounds, _accel_s: accel_s })
            }
        };
        if let Some(e) = super::context::scope_error(scope) {
            return Err(e);
        }
        Ok(Self {
            density,
            spray,
            carriers,
            extract,
            args,
            out,
            droplets,
            sensor,
            _buffers: [rho_s, p_s, surf, points, flags, field, list],
        })
    }

    /// Encodes the re-sort, the density, the extraction (when `surfels`) and the sensor
    /// after whatever `enc` already holds (the steps).
    pub fn encode(&self, enc: &mut wgpu::CommandEncoder, solver: &GpuSolver, surfels: bool) {
        solver.encode_sort(enc);
        if surfels {
            enc.clear_buffer(&self.out.counter, 0, None);
            enc.clear_buffer(&self.droplets.counter, 0, None);
            enc.clear_buffer(&self.args, 0, None);
        }
        let mut pass =
            enc.begin_compute_pass(&wgpu::ComputePassDescriptor { label: Some("surface"), timestamp_writes: None });
        self.density.encode(&mut pass);
        if surfels {
            self.spray.encode(&mut pass);
            if let Some(c) = &self.carriers {
                c.encode(&mut pass);
            }
            self.extract.encode(&mut pass);
        }
        if let Some(s) = &self.sensor {
            s.pass.encode(&mut pass);
        }
    }

    /// Encodes, submits and waits.
    pub fn run(&self, solver: &GpuSolver) -> Result<(), GpuError> {
        let ctx = solver.context();
        let mut enc = ctx.device.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("surface") });
        self.encode(&mut enc, solver, true);
        ctx.queue.submit([enc.finish()]);
        ctx.wait()
    }

    /// The surfel array, for a read-only storage binding (its first `capacity` entries).
    pub fn surfels(&self) -> &wgpu::Buffer {
        &self.out.surfels
    }

    /// `wgpu::util::DrawIndirectArgs` for `draw_indirect`: 4 vertices, one instance per surfel.
    pub fn indirect(&self) -> &wgpu::Buffer {
        &self.out.indirect
    }

    /// The droplets (spray particles, as surfels of their radius) and their
    /// `DrawIndirectArgs`, as [`Self::surfels`] and [`Self::indirect`].
    pub fn droplets(&self) -> &wgpu::Buffer {
        &self.droplets.surfels
    }

    pub fn droplet_indirect(&self) -> &wgpu::Buffer {
        &self.droplets.indirect
    }

    /// The droplets of the last run (in the GPU's append order).
    pub fn read_droplets(&self, ctx: &Context) -> Result<Vec<Surfel>, GpuError> {
        let n: u32 = bytemuck::pod_read_unaligned(&ctx.read(&self.droplets.counter, 0, 4)?);
        if n == 0 {
            return Ok(Vec::new());
        }
        Ok(read_storage(&ctx.read(&self.droplets.surfels, 0, SURFEL * u64::from(n))?))
    }

    pub fn capacity(&self) -> u32 {
        self.out.capacity()
    }

    /// Surfels asked for by the last run (kept or not).
    pub fn wanted(&self, ctx: &Context) -> Result<u32, GpuError> {
        Ok(bytemuck::pod_read_unaligned(&ctx.read(&self.out.counter, 0, 4)?))
    }

    /// The particles that carried a marching-spheres template in the last run (3D).
    pub fn carriers(&self, ctx: &Context) -> Result<u32, GpuError> {
        Ok(bytemuck::pod_read_unaligned(&ctx.read(&self.args, 12, 4)?))
    }

    /// Surfels the last run could not store.
    pub fn overflow(&self, ctx: &Context) -> Result<u32, GpuError> {
        Ok(self.wanted(ctx)?.saturating_sub(self.out.capacity()))
    }

    /// The stored surfels (in the GPU's append order).
    pub fn read_surfels(&self, ctx: &Context) -> Result<Vec<Surfel>, GpuError> {
        let n = self.wanted(ctx)?.min(self.out.capacity());
        if n == 0 {
            return Ok(Vec::new());
        }
        Ok(read_storage(&ctx.read(&self.out.surfels, 0, SURFEL * u64::from(n))?))
    }

    /// The whole surfel buffer, guard included, as words (tests).
    pub fn read_raw(&self, ctx: &Context) -> Result<Vec<u32>, GpuError> {
        Ok(bytemuck::cast_slice(&ctx.read(&self.out.surfels, 0, self.out.surfels.size())?).to_vec())
    }

    pub fn read_indirect(&self, ctx: &Context) -> Result<[u32; 4], GpuError> {
        Ok(bytemuck::pod_read_unaligned(&ctx.read(&self.out.indirect, 0, 16)?))
    }

    /// The sensor's (k + 1)² samples, row-major, u fastest: (scalar, vx, vy, vz).
    pub fn samples(&self) -> Option<&wgpu::Buffer> {
        self.sensor.as_ref().map(|s| &s.samples)
    }

    pub fn k(&self) -> Option<u32> {
        self.sensor.as_ref().map(|s| s.k)
    }

    pub fn read_samples(&self, ctx: &Context) -> Result<Vec<[f32; 4]>, GpuError> {
        let Some(s) = &self.sensor else { return Ok(Vec::new()) };
        Ok(bytemuck::cast_slice(&ctx.read(&s.samples, 0, s.samples.size())?).to_vec())
    }

    /// Moves the slice or changes its quantity (k stays), for the next run.
    pub fn set_sensor(&self, ctx: &Context, sp: &SensorParams) -> Result<(), GpuError> {
        let Some(s) = &self.sensor else { return Ok(()) };
        if sp.k != s.k {
            return Err(SurfaceError::Param {
                what: "the sensor size k",
                expected: "unchanged",
                got: sp.k.to_string(),
            }
            .into());
        }
        let frame = SliceFrame::new(sp, s.dim, s.bounds.0, s.bounds.1)?;
        ctx.queue.write_buffer(&s.uniform, 0, &uniform_bytes(&sensor_uniform(&frame, sp)));
        Ok(())
    }
}
