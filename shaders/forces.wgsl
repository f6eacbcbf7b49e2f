// Stage `forces` (docs/model.md): the symmetric or Müller pressure force, the wall
// pressure force when walls count, Laplacian or Monaghan viscosity, gravity and the
// central force, as an acceleration. It walks the neighbour lists `density` recorded
// (NEIGHBOUR_SLOTS), or, without them or for a particle whose list overflowed, scans the cells;
// both visit the neighbours in the same (cell) order, so they give the same sums.

@group(0) @binding(0) var<uniform> sim: Sim;
@group(0) @binding(1) var<uniform> step: Step;
@group(0) @binding(2) var<storage, read> start: array<u32>;
@group(0) @binding(3) var<storage, read> cell_s: array<u32>;
// Per sorted particle, written by density: (position, pressure term: p/ρ² for the
// symmetric force, p for Müller's) and (velocity, density).
@group(0) @binding(4) var<storage, read> xq_s: array<vec4<f32>>;
@group(0) @binding(5) var<storage, read> vr_s: array<vec4<f32>>;
@group(0) @binding(6) var<storage, read_write> accel: array<vec4<f32>>;
// The walls' Γ⃗ per sorted particle, written by density (wall.wgsl).
@group(0) @binding(7) var<storage, read> wall_s: array<vec4<f32>>;
@group(0) @binding(8) var<storage, read> nbr: array<vec2<u32>>;
@group(0) @binding(9) var<storage, read> nbr_hi: array<vec2<u32>>;
@group(0) @binding(10) var<storage, read> nbr_count: array<u32>;

// The constants the pair terms use, read from the uniform once per invocation
// (kernels.wgsl, Kernel).
struct Consts {
    k: Kernel,
    mass: f32,
    mu: f32,
    eta2: f32,
    alpha: f32,
    sound: f32,
    beta: f32,
}

// Particle i's own values, read once; q: its pressure term (as xq_s).
struct Own {
    x: vec3<f32>,
    v: vec3<f32>,
    rho: f32,
    q: f32,
}

// What neighbour j adds: to f, forces per volume (divided by ρ_i at the end), and to
// a, accelerations.
fn pair(o: Own, c: Consts, j: u32, d: vec3<f32>, r2: f32, f: ptr<function, vec3<f32>>, a: ptr<function, vec3<f32>>) {
    let r = sqrt(r2);
    let grad = grad_kernel(c.k, d, r);
    let vr = vr_s[j];
    let rhoj = vr.w;
    let qj = xq_s[j].w;
    if SYMMETRIC_PRESSURE == 1u {
        *a -= grad * (c.mass * (o.q + qj));
    } else {
        *f -= grad * (c.mass * (o.q + qj) / (2.0 * rhoj));
    }
    let vj = vr.xyz;
    if VISCOSITY == VISCOSITY_LAPLACIAN {
        *f += (vj - o.v) * (c.mu * c.mass * visc_laplacian(c.k, r) / rhoj);
    } else if VISCOSITY == VISCOSITY_MONAGHAN {
        let vr = dot(o.v - vj, d);
        if vr < 0.0 {
            let mu = c.k.h * vr / (r2 + c.eta2);
            let rho_bar = 0.5 * (o.rho + rhoj);
            let pi_ij = (-c.alpha * c.sound * mu + c.beta * mu * mu) / rho_bar;
            *a -= grad * (c.mass * pi_ij);
        }
    }
}

// −c (p/ρ²) ρ0 Γ⃗: the mirror-particle pressure force of the walls (wall.wgsl; q: the
// pressure term).
// (The incompressible solver's walls push through its solves.)
fn wall_accel(i: u32, q: f32, rho: f32) -> vec3<f32> {
    if WALL_DENSITY == 0u || DFSPH != 0u {
        return vec3<f32>(0.0);
    }
    let p_rho2 = select(q / (rho * rho), q, SYMMETRIC_PRESSURE == 1u);
    let c = select(1.0, 2.0, SYMMETRIC_PRESSURE == 1u);
    return wall_s[i].xyz * (-(c * p_rho2) * sim.rest_density);
}

@compute @workgroup_size(WG)
fn main(@builtin(workgroup_id) wid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>,
        @builtin(local_invocation_index) l: u32) {
    let i = flat_group(wid, nwg) * WG + l;
    if i >= sim.n {
        return;
    }
    let xq = xq_s[i];
    let vr = vr_s[i];
    let o = Own(xq.xyz, vr.xyz, vr.w, xq.w);
    let c = Consts(kernel_of(sim), sim.mass, sim.mu, sim.eta2, sim.alpha, sim.speed_of_sound, sim.beta);
    let xi = o.x;
    var f = vec3<f32>(0.0);
    var a = vec3<f32>(0.0);
    let counts = select(0u, nbr_count[i], NEIGHBOUR_SLOTS != 0u);
    if NEIGHBOUR_SLOTS != 0u && list_fits(counts) {
        var walk = walk_of(i);
        for (var k = 0u; k < (counts & 0xffffu); k++) {
            let j = walk_next(&walk);
            let d = xi - xq_s[j].xyz;
            pair(o, c, j, d, dot(d, d), &f, &a);
        }
    } else {
        let rows = rows_of(sim, xi, cell_unlinear(sim, cell_s[i]));
        for (var z = rows.lo.z; z <= rows.hi.z; z++) {
            for (var y = rows.lo.y; y <= rows.hi.y; y++) {
                let run = row_range(sim, rows, y, z);
                for (var j = run.x; j < run.y; j++) {
                    let d = xi - xq_s[j].xyz;
                    let r2 = dot(d, d);
                    if r2 < c.k.support2 && j != i {
                        pair(o, c, j, d, r2, &f, &a);
                    }
                }
            }
        }
    }
    var acc = f / o.rho + a + step.gravity.xyz + wall_accel(i, o.q, o.rho);
    if CENTRAL_FORCE != 0u && step.central_on != 0u {
        let to = step.central.xyz - xi;
        let dist = sqrt(dot(to, to));
        if dist > sim.central_eps && dist <= step.central.w {
            acc += to * (step.central_accel / dist);
        }
    }
    accel[i] = vec4<f32>(acc, 0.0);
}
