// Stages `factor`, `divergence` and `pressure` of the incompressible solver, DFSPH
// (twin: src/sim/cpu/dfsph.rs; docs/model.md, incompressible solver). The velocities
// being corrected live in vr_s.xyz (density packed them there), the density with the
// walls' images in vr_s.w. A solve is: `source` (for the warm start's sign), `warm`,
// `kick`, then max_iterations + 1 rounds of `source` (which adds the step the last kick
// applied to the total, and makes the round's stiffness step), `decide`, `kick` (which
// applies the step; no pass writes `solve` while a kick reads its neighbours' steps);
// the rounds' particle passes are dispatched indirectly from `args`, which `decide`
// empties once the mean source is within the tolerance, so nothing is read back.
// The neighbours come from the lists density recorded, or from a scan of the cells
// where a list overflowed; both in cell order (the CPU twin's lists hold the same
// neighbours in another order, so the sums agree to rounding).

@group(0) @binding(0) var<uniform> sim: Sim;
@group(0) @binding(1) var<storage, read> start: array<u32>;
@group(0) @binding(2) var<storage, read> cell_s: array<u32>;
@group(0) @binding(3) var<storage, read> xq_s: array<vec4<f32>>;
@group(0) @binding(4) var<storage, read_write> vr_s: array<vec4<f32>>;
@group(0) @binding(5) var<storage, read_write> density: array<f32>;
// Per sorted particle: α_i = 1 / (|Σ_j m∇W_ij|² + Σ_j |m∇W_ij|²), images included (x);
// this round's source term (y) and its stiffness step (z); the stiffness applied in all
// (w). One buffer, so that no entry point binds more than 10 storage buffers (a
// browser's limit; each binds only what it uses, src/gpu/dfsph.rs).
@group(0) @binding(6) var<storage, read_write> solve: array<vec4<f32>>;
// The stiffness each solve applied last step (density, divergence), dt taken out:
// re-ordered with the particles by scatter (warm_s), written back here (warm).
@group(0) @binding(7) var<storage, read> warm_s: array<vec2<f32>>;
@group(0) @binding(8) var<storage, read_write> warm: array<vec2<f32>>;
// One sum per workgroup of `source`.
@group(0) @binding(9) var<storage, read_write> partial: array<f32>;
@group(0) @binding(10) var<storage, read_write> control: Control;
@group(0) @binding(11) var<storage, read_write> pressure: array<f32>;
@group(0) @binding(12) var<storage, read_write> accel: array<vec4<f32>>;
// The neighbour lists density recorded (neighbours.wgsl).
@group(0) @binding(13) var<storage, read> nbr: array<vec2<u32>>;
@group(0) @binding(14) var<storage, read> nbr_hi: array<vec2<u32>>;
@group(0) @binding(15) var<storage, read> nbr_count: array<u32>;
// The rounds' indirect dispatch arguments: control.full, or none once the solve is
// done. Only `begin` and `decide` bind it (group 1): a dispatch may not read its own
// arguments from a buffer it binds for writing.
@group(1) @binding(0) var<storage, read_write> args: vec4<u32>;

// What a neighbour sum collects.
const FACTOR: u32 = 0u;
const RATE: u32 = 1u;
const PUSH: u32 = 2u;
// The Laplacian viscosity with the images only (the fluid's is forces').
const VISC: u32 = 3u;

struct Sums {
    density: f32,
    sum: vec3<f32>,
    sum2: f32,
    // Neighbours and images with a gradient.
    count: u32,
    rate: f32,
    push: vec3<f32>,
    visc: vec3<f32>,
}

struct Own {
    x: vec3<f32>,
    v: vec3<f32>,
    kappa: f32,
}

var<workgroup> finished: u32;

// What neighbour j (mask 0), or its image across the faces in `mask`, adds at
// d = x_i − x_j. An image as close as the particle itself (a particle on a face) adds
// its density only.
fn term(o: Own, k: Kernel, what: u32, j: u32, mask: u32, d: vec3<f32>, r2: f32, s: ptr<function, Sums>) {
    if mask != 0u && what == FACTOR {
        (*s).density += sim.mass * density_kernel(k, r2);
    }
    let r = sqrt(r2);
    if mask != 0u && r <= k.h * 1e-6 {
        return;
    }
    let g = grad_kernel(k, d, r) * sim.mass;
    (*s).count += 1u;
    if what == FACTOR {
        (*s).sum += g;
        (*s).sum2 += dot(g, g);
    } else if what == RATE {
        (*s).rate += dot(o.v - reflect_velocity(vr_s[j].xyz, mask), g);
    } else if what == PUSH {
        (*s).push += g * (o.kappa + solve[j].z);
    } else if mask != 0u {
        let vj = reflect_velocity(vr_s[j].xyz, mask);
        // vr_s.w is ρ_j as `factor` left it, images included (= density[j]).
        (*s).visc += (vj - o.v) * (sim.mu * sim.mass * visc_laplacian(k, r) / vr_s[j].w);
    }
}

// The images of particle j (i itself included) that particle i sees: one per non-empty
// subset of its near faces.
fn images(o: Own, k: Kernel, what: u32, w: Walls, j: u32, xj: vec3<f32>, s: ptr<function, Sums>) {
    for (var mask = w.near; mask != 0u; mask = (mask - 1u) & w.near) {
        let d = o.x - reflect_across(xj, mask, w.faces);
        let r2 = dot(d, d);
        if r2 < k.support2 {
            term(o, k, what, j, mask, d, r2, s);
        }
    }
}

// Neighbour j (within the support, not i) and its images.
fn neighbour(o: Own, k: Kernel, what: u32, w: Walls, j: u32, s: ptr<function, Sums>) {
    let xj = xq_s[j].xyz;
    let d = o.x - xj;
    if what != VISC {
        term(o, k, what, j, 0u, d, dot(d, d), s);
    }
    if w.near != 0u {
        images(o, k, what, w, j, xj, s);
    }
}

// Particle i's sum over its neighbours and, when the walls count, the images of itself
// and of them.
fn sums(i: u32, what: u32) -> Sums {
    let k = kernel_of(sim);
    let xi = xq_s[i].xyz;
    let o = Own(xi, vr_s[i].xyz, select(0.0, solve[i].z, what == PUSH));
    var s = Sums(0.0, vec3<f32>(0.0), 0.0, 0u, 0.0, vec3<f32>(0.0), vec3<f32>(0.0));
    var w = Walls(vec3<f32>(0.0), 0u);
    if WALL_DENSITY != 0u {
        w = walls_of(sim, xi);
        images(o, k, what, w, i, xi, &s);
    }
    // Only the images have a share of this viscosity.
    if what == VISC && w.near == 0u {
        return s;
    }
    let counts = select(0u, nbr_count[i], NEIGHBOUR_SLOTS != 0u);
    if NEIGHBOUR_SLOTS != 0u && list_fits(counts) {
        var walk = walk_of(i);
        for (var n = 0u; n < (counts & 0xffffu); n++) {
            neighbour(o, k, what, w, walk_next(&walk), &s);
        }
        return s;
    }
    let rows = rows_of(sim, xi, cell_unlinear(sim, cell_s[i]));
    for (var z = rows.lo.z; z <= rows.hi.z; z++) {
        for (var y = rows.lo.y; y <= rows.hi.y; y++) {
            let run = row_range(sim, rows, y, z);
            for (var j = run.x; j < run.y; j++) {
                let d = xi - xq_s[j].xyz;
                if dot(d, d) < k.support2 && j != i {
                    neighbour(o, k, what, w, j, &s);
                }
            }
        }
    }
    return s;
}

fn particle(wid: vec3<u32>, nwg: vec3<u32>, l: u32) -> u32 {
    return flat_group(wid, nwg) * WG + l;
}

@compute @workgroup_size(WG)
fn factor(@builtin(workgroup_id) wid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>,
          @builtin(local_invocation_index) l: u32) {
    let i = particle(wid, nwg, l);
    if i >= sim.n {
        return;
    }
    let s = sums(i, FACTOR);
    let rho = density[i] + s.density;
    density[i] = rho;
    vr_s[i] = vec4<f32>(vr_s[i].xyz, rho);
    let denom = dot(s.sum, s.sum) + s.sum2;
    solve[i].x = select(0.0, 1.0 / denom, denom > sim.dfsph_error.w);
}

@compute @workgroup_size(WG)
fn wall_viscosity(@builtin(workgroup_id) wid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>,
                  @builtin(local_invocation_index) l: u32) {
    let i = particle(wid, nwg, l);
    if i >= sim.n {
        return;
    }
    let s = sums(i, VISC);
    accel[i] += vec4<f32>(s.visc / vr_s[i].w, 0.0);
}

// A solve's constants: the dt it corrects over, the source's scale into a stiffness,
// the tolerance on the mean source, the least iterations, the factor that takes dt
// out of the stiffness kept, and its slot in `warm`.
struct Solve {
    dt: f32,
    scale: f32,
    tolerance: f32,
    least: u32,
    keep: f32,
    slot: u32,
}

fn solve_of(density_solve: bool) -> Solve {
    if density_solve {
        let dt = control.dt;
        return Solve(dt, 1.0 / (dt * dt), sim.dfsph_error.x * sim.rest_density, 2u, dt * dt, 0u);
    }
    let dt = control.dt_last;
    return Solve(dt, 1.0 / dt, sim.dfsph_error.y * sim.rest_density / dt, 1u, dt, 1u);
}

// The source term of particle i: its compression after the step (density solve), or
// its dρ/dt (divergence solve; none with too few neighbours), never negative; and the
// stiffness step κ_i = ω α_i s_i (scaled to the solve's dt) the round's kick applies
// if `decide` goes on. Each workgroup's sum of the sources into `partial`.
fn source_terms(wid: vec3<u32>, nwg: vec3<u32>, l: u32, density_solve: bool) {
    let i = particle(wid, nwg, l);
    var e = 0.0;
    if i < sim.n {
        let s = sums(i, RATE);
        if density_solve {
            e = max(vr_s[i].w + control.dt * s.rate - sim.rest_density, 0.0);
        } else if s.count >= sim.min_neighbours {
            e = max(s.rate, 0.0);
        }
        // The step the last kick applied joins the total (the solve's first source,
        // before the warm start, adds a stale one that the warm start clears).
        let a = solve[i];
        solve[i] = vec4<f32>(a.x, e, e * a.x * sim.dfsph_error.z * solve_of(density_solve).scale, a.w + a.z);
    }
    reduce(l, e, false);
    if l == 0u {
        partial[flat_group(wid, nwg)] = red[0];
    }
}

@compute @workgroup_size(WG)
fn source_divergence(@builtin(workgroup_id) wid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>,
                     @builtin(local_invocation_index) l: u32) {
    source_terms(wid, nwg, l, false);
}

@compute @workgroup_size(WG)
fn source_density(@builtin(workgroup_id) wid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>,
                  @builtin(local_invocation_index) l: u32) {
    source_terms(wid, nwg, l, true);
}

// Before a solve: no iterations yet, the rounds' passes dispatched.
@compute @workgroup_size(1)
fn begin() {
    control.iterations = 0u;
    control.done = 0u;
    args = control.full;
}

// After fewer rounds than the cap's: a solve not done marks its step (capped bit 2),
// which the host then takes again with every round.
@compute @workgroup_size(1)
fn unfinished() {
    if control.done == 0u {
        control.capped |= 4u;
    }
}

// The warm start: half of what the last step applied, only where the source is
// positive now (as SPlisHSPlasH), as the step the first kick applies and adds to the
// total.
fn warm_start(i: u32, density_solve: bool) {
    if i >= sim.n {
        return;
    }
    let c = solve_of(density_solve);
    let a = solve[i];
    solve[i] = vec4<f32>(a.x, a.y, select(0.0, warm_s[i][c.slot] * (0.5 / c.keep), a.y > 0.0), 0.0);
}

@compute @workgroup_size(WG)
fn warm_divergence(@builtin(workgroup_id) wid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>,
                   @builtin(local_invocation_index) l: u32) {
    warm_start(particle(wid, nwg, l), false);
}

@compute @workgroup_size(WG)
fn warm_density(@builtin(workgroup_id) wid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>,
                @builtin(local_invocation_index) l: u32) {
    warm_start(particle(wid, nwg, l), true);
}

// After a round's sources: stop when the mean is within the tolerance (after the least
// iterations) or at the cap, else count one more iteration.
fn decide_round(l: u32, density_solve: bool) {
    // Once done, the remaining rounds cost this one load (the rounds' particle passes
    // have no workgroups).
    if l == 0u {
        finished = control.done;
    }
    if workgroupUniformLoad(&finished) != 0u {
        return;
    }
    var acc = 0.0;
    let groups = (sim.n + WG - 1u) / WG;
    for (var j = l; j < groups; j += WG) {
        acc += partial[j];
    }
    reduce(l, acc, false);
    if l != 0u {
        return;
    }
    let c = solve_of(density_solve);
    let e = red[0] / f32(max(sim.n, 1u));
    let it = control.iterations;
    if (it >= c.least && e <= c.tolerance) || it >= sim.max_iterations {
        control.done = 1u;
        args = vec4<u32>(0u);
        let capped = u32(it >= sim.max_iterations && e > c.tolerance);
        if density_solve {
            control.dens_iterations = it;
            control.dens_error = e / sim.rest_density;
            control.capped |= capped << 1u;
        } else {
            control.div_iterations = it;
            control.div_error = e * c.dt / sim.rest_density;
            control.capped = capped;
        }
    } else {
        control.iterations = it + 1u;
    }
}

@compute @workgroup_size(WG)
fn decide_divergence(@builtin(local_invocation_index) l: u32) {
    decide_round(l, false);
}

@compute @workgroup_size(WG)
fn decide_density(@builtin(local_invocation_index) l: u32) {
    decide_round(l, true);
}

// Δv_i = −dt Σ_j (κ_i + κ_j) m∇W_ij over the neighbours and the images, with this
// round's steps κ (the next round's source adds κ_i to the stiffness applied in all).
fn kick_velocity(i: u32, density_solve: bool) {
    if i >= sim.n {
        return;
    }
    let s = sums(i, PUSH);
    let vr = vr_s[i];
    vr_s[i] = vec4<f32>(vr.xyz - s.push * solve_of(density_solve).dt, vr.w);
}

@compute @workgroup_size(WG)
fn kick_divergence(@builtin(workgroup_id) wid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>,
                   @builtin(local_invocation_index) l: u32) {
    kick_velocity(particle(wid, nwg, l), false);
}

@compute @workgroup_size(WG)
fn kick_density(@builtin(workgroup_id) wid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>,
                @builtin(local_invocation_index) l: u32) {
    kick_velocity(particle(wid, nwg, l), true);
}

// What the next step's warm start reads; the density solve's pressure p = κ ρ².
@compute @workgroup_size(WG)
fn finish_divergence(@builtin(workgroup_id) wid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>,
                     @builtin(local_invocation_index) l: u32) {
    let i = particle(wid, nwg, l);
    if i < sim.n {
        warm[i].y = solve[i].w * solve_of(false).keep;
    }
}

@compute @workgroup_size(WG)
fn finish_density(@builtin(workgroup_id) wid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>,
                  @builtin(local_invocation_index) l: u32) {
    let i = particle(wid, nwg, l);
    if i < sim.n {
        warm[i].x = solve[i].w * solve_of(true).keep;
        let rho = vr_s[i].w;
        pressure[i] = solve[i].w * rho * rho;
    }
}
