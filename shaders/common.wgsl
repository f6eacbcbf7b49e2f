// Shared by every stage: the specialisation constants (the plan's `Features` of
// src/sim/plan.rs, by the same names), the uniform structs (src/gpu/params.rs, checked
// member by member in tests/gpu/shaders.rs) and the split-dispatch index.

// 2 or 3; 2D scenes keep z = 0 everywhere, as the CPU reference does.
override DIM: u32 = 3u;
// `KernelSet`: 0 Müller kernels, 1 cubic B-spline.
override KERNEL: u32 = 0u;
// `ViscosityTerm`: 0 none, 1 Laplacian viscosity, 2 Monaghan artificial viscosity.
override VISCOSITY: u32 = 1u;
const VISCOSITY_LAPLACIAN: u32 = 1u;
const VISCOSITY_MONAGHAN: u32 = 2u;
// 0: linear p = k (ρ − ρ0), 1: Tait p = B ((ρ/ρ0)^γ − 1).
override TAIT: u32 = 0u;
// 0: Müller's pressure force, 1: the symmetric p_i/ρ_i² + p_j/ρ_j² (docs/model.md).
override SYMMETRIC_PRESSURE: u32 = 1u;
// 1: the walls count in the density and push with a wall pressure force (docs/model.md).
override WALL_DENSITY: u32 = 1u;
// Intervals of the wall tables Φ, Γ over [0, support] (src/sim/wall.rs WALL_N).
const WALL_N: u32 = 64u;
// Intervals per axis of the edge and corner tables (src/sim/wall.rs EDGE_N, CORNER_N).
const EDGE_N: u32 = 32u;
const CORNER_N: u32 = 16u;
// 1 when the timeline has a central-force phase (forces), and one with friction
// (integrate); 0 leaves that code out of the pipeline.
override CENTRAL_FORCE: u32 = 1u;
override FRICTION: u32 = 1u;
// 1: the incompressible solver (dfsph.wgsl, advect.wgsl); its walls, when they count,
// are the fluid's mirror images (ghosts.wgsl), not the wall tables.
override DFSPH: u32 = 0u;

const WG: u32 = 256u;
// Stands in for ±∞ in the interval arithmetic (WGSL has no infinity literal).
const BIG: f32 = 3.0e38;

struct Sim {
    // xyz: grid origin (the container's lower corner); w: cell side.
    origin: vec4<f32>,
    // xyz: cells per axis; w: cell count.
    dims: vec4<u32>,
    // xyz: container centre; w: corner radius.
    box_centre: vec4<f32>,
    // xyz: inner box half extents (half − r); w: pushback after a contact.
    box_inner: vec4<f32>,
    n: u32,
    clamp_negative: u32,
    h: f32,
    support: f32,
    support2: f32,
    mass: f32,
    poly6_c: f32,
    spiky_c: f32,
    visc_lap_c: f32,
    bspline_c: f32,
    rest_density: f32,
    eos_k: f32,
    eos_gamma: f32,
    speed_of_sound: f32,
    mu: f32,
    alpha: f32,
    beta: f32,
    eta2: f32,
    dt: f32,
    // Negative when there is no terminal velocity.
    v_max: f32,
    wall_factor: f32,
    central_eps: f32,
    // DFSPH (zeros otherwise): x, y: the density and divergence tolerances (relative),
    // z: the relaxation ω, w: the floor of α's denominator.
    dfsph_error: vec4<f32>,
    // x: cfl · spacing, y: dt_min, z: dt_max, w: the closest a particle comes to a face.
    dfsph_step: vec4<f32>,
    max_iterations: u32,
    // Fewer neighbours (images included): no divergence source.
    min_neighbours: u32,
}

// The timeline's values for one step, evaluated on the CPU, or for DFSPH on the GPU at
// its clock's time (timeline.wgsl); one entry per step of a submission, selected by a
// dynamic offset.
struct Step {
    // xyz: gravity in the box's frame; w: the velocity kick (dt, or dt/2 on step 0).
    gravity: vec4<f32>,
    // xyz: central force centre; w: its radius.
    central: vec4<f32>,
    central_accel: f32,
    friction_keep: f32,
    central_on: u32,
    friction_on: u32,
    // The step's slot in the health log (health.wgsl).
    slot: u32,
    // DFSPH: the time the step lands on when it is near, hi + lo; hi < 0: none.
    until_hi: f32,
    until_lo: f32,
}

// DFSPH: the clock and the running solve's state, on the GPU so that no step waits
// for a readback (written by dfsph.wgsl and advect.wgsl, read by health.wgsl and
// timeline.wgsl).
struct Control {
    // The rounds' indirect dispatch arguments while a solve runs (dfsph.wgsl `args`).
    full: vec4<u32>,
    dt: f32,
    // The last step's dt (the divergence solve's: it corrects the velocities that step left).
    dt_last: f32,
    // The simulated time, hi + lo.
    time_hi: f32,
    time_lo: f32,
    // 1: this step lands on the Step's `until`.
    land: u32,
    iterations: u32,
    done: u32,
    div_iterations: u32,
    div_error: f32,
    dens_iterations: u32,
    dens_error: f32,
    // Bit 0: the divergence solve reached its cap; bit 1: the density solve; bit 2: a
    // solve ran out of the rounds encoded (the host takes the batch again).
    capped: u32,
}

// Dispatches beyond 65 535 workgroups are split over y; this is the flat index.
fn flat_group(wid: vec3<u32>, nwg: vec3<u32>) -> u32 {
    return wid.x + wid.y * nwg.x;
}

// Integer cell coordinates, clamped to the grid (as Grid::coords).
fn cell_coords(sim: Sim, p: vec3<f32>) -> vec3<u32> {
    let f = floor((p - sim.origin.xyz) / sim.origin.w);
    let hi = vec3<f32>(sim.dims.xyz) - vec3<f32>(1.0);
    return vec3<u32>(clamp(f, vec3<f32>(0.0), hi));
}

fn cell_linear(sim: Sim, c: vec3<u32>) -> u32 {
    return c.x + sim.dims.x * (c.y + sim.dims.y * c.z);
}

fn cell_unlinear(sim: Sim, l: u32) -> vec3<u32> {
    let x = l % sim.dims.x;
    let yz = l / sim.dims.x;
    return vec3<u32>(x, yz % sim.dims.y, yz / sim.dims.y);
}

// What forces reads of a particle's position and pressure, packed in one vec4: the
// pressure term is p/ρ² for the symmetric force, p for Müller's.
fn pack_xq(x: vec3<f32>, p: f32, rho: f32) -> vec4<f32> {
    return vec4<f32>(x, select(p, p / (rho * rho), SYMMETRIC_PRESSURE == 1u));
}
