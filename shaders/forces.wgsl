// Stage `forces` (docs/model.md): the symmetric or Müller pressure force, the wall
// pressure force when walls count, Laplacian or Monaghan viscosity, gravity and the
// central force, as an acceleration. It walks the neighbour lists `density` recorded
// (NLIST), or, without them or for a particle whose list overflowed, scans the cells;
// both visit the neighbours in the same (cell) order, so they give the same sums.

@group(0) @binding(0) var<uniform> sim: Sim;
@group(0) @binding(1) var<uniform> step: Step;
@group(0) @binding(2) var<storage, read> start: array<u32>;
@group(0) @binding(3) var<storage, read> cell_s: array<u32>;
@group(0) @binding(4) var<storage, read> pos_s: array<vec4<f32>>;
@group(0) @binding(5) var<storage, read> vel_s: array<vec4<f32>>;
@group(0) @binding(6) var<storage, read> density: array<f32>;
@group(0) @binding(7) var<storage, read> pressure: array<f32>;
@group(0) @binding(8) var<storage, read_write> accel: array<vec4<f32>>;
// The wall tables (wall.wgsl).
@group(0) @binding(9) var<storage, read> wall_table: array<vec2<f32>>;
@group(0) @binding(10) var<storage, read> nbr: array<u32>;
@group(0) @binding(11) var<storage, read> nbr_hi: array<u32>;
@group(0) @binding(12) var<storage, read> nbr_count: array<u32>;

// Particle i's own values, read once.
struct Own {
    x: vec3<f32>,
    v: vec3<f32>,
    rho: f32,
    p: f32,
    p_rho2: f32,
}

// What neighbour j adds: to f, forces per volume (divided by ρ_i at the end), and to
// a, accelerations.
fn pair(o: Own, j: u32, d: vec3<f32>, r2: f32, f: ptr<function, vec3<f32>>, a: ptr<function, vec3<f32>>) {
    let r = sqrt(r2);
    let grad = grad_kernel(sim, d, r);
    let rhoj = density[j];
    let pj = pressure[j];
    if PRESSURE == 1u {
        *a -= grad * (sim.mass * (o.p_rho2 + pj / (rhoj * rhoj)));
    } else {
        *f -= grad * (sim.mass * (o.p + pj) / (2.0 * rhoj));
    }
    let vj = vel_s[j].xyz;
    if VISC == 0u {
        *f += (vj - o.v) * (sim.mu * sim.mass * visc_laplacian(sim, r) / rhoj);
    } else if VISC == 1u {
        let vr = dot(o.v - vj, d);
        if vr < 0.0 {
            let mu = sim.h * vr / (r2 + sim.eta2);
            let rho_bar = 0.5 * (o.rho + rhoj);
            let pi_ij = (-sim.alpha * sim.speed_of_sound * mu + sim.beta * mu * mu) / rho_bar;
            *a -= grad * (sim.mass * pi_ij);
        }
    }
}

// −c (p/ρ²) ρ0 Γ⃗: the mirror-particle pressure force of the walls (wall.wgsl).
fn wall_accel(xi: vec3<f32>, p: f32, rho: f32) -> vec3<f32> {
    if WALL == 0u {
        return vec3<f32>(0.0);
    }
    let c = select(1.0, 2.0, PRESSURE == 1u);
    return wall_share(xi).yzw * (-(c * p / (rho * rho)) * sim.rest_density);
}

@compute @workgroup_size(WG)
fn main(@builtin(workgroup_id) wid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>,
        @builtin(local_invocation_index) l: u32) {
    let i = flat_group(wid, nwg) * WG + l;
    if i >= sim.n {
        return;
    }
    let rhoi = density[i];
    let pi = pressure[i];
    let o = Own(pos_s[i].xyz, vel_s[i].xyz, rhoi, pi, pi / (rhoi * rhoi));
    let xi = o.x;
    var f = vec3<f32>(0.0);
    var a = vec3<f32>(0.0);
    let count = select(0u, nbr_count[i], NLIST != 0u);
    if NLIST != 0u && count <= NLIST {
        let half = NLIST / 2u;
        let base = i * half;
        for (var k = 0u; k < min(count, half); k++) {
            let j = nbr[base + k];
            let d = xi - pos_s[j].xyz;
            pair(o, j, d, dot(d, d), &f, &a);
        }
        for (var k = half; k < count; k++) {
            let j = nbr_hi[base + k - half];
            let d = xi - pos_s[j].xyz;
            pair(o, j, d, dot(d, d), &f, &a);
        }
    } else {
        let rows = rows_of(sim, xi, cell_unlinear(sim, cell_s[i]));
        for (var z = rows.lo.z; z <= rows.hi.z; z++) {
            for (var y = rows.lo.y; y <= rows.hi.y; y++) {
                let run = row_range(sim, rows, y, z);
                for (var j = run.x; j < run.y; j++) {
                    let d = xi - pos_s[j].xyz;
                    let r2 = dot(d, d);
                    if r2 < sim.support2 && j != i {
                        pair(o, j, d, r2, &f, &a);
                    }
                }
            }
        }
    }
    var acc = f / rhoi + a + step.gravity.xyz + wall_accel(xi, pi, rhoi);
    if CENTRAL != 0u && step.central_on != 0u {
        let to = step.central.xyz - xi;
        let dist = sqrt(dot(to, to));
        if dist > sim.central_eps && dist <= step.central.w {
            acc += to * (step.central_accel / dist);
        }
    }
    accel[i] = vec4<f32>(acc, 0.0);
}
