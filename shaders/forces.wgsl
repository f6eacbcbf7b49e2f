// Stage `forces` (docs/model.md): the symmetric or Müller pressure force, the wall
// pressure force when walls count, Laplacian or Monaghan viscosity, gravity and the
// central force, as an acceleration.

@group(0) @binding(0) var<uniform> sim: Sim;
@group(0) @binding(1) var<uniform> step: Step;
@group(0) @binding(2) var<storage, read> start: array<u32>;
@group(0) @binding(3) var<storage, read> cell_s: array<u32>;
@group(0) @binding(4) var<storage, read> pos_s: array<vec4<f32>>;
@group(0) @binding(5) var<storage, read> vel_s: array<vec4<f32>>;
@group(0) @binding(6) var<storage, read> density: array<f32>;
@group(0) @binding(7) var<storage, read> pressure: array<f32>;
@group(0) @binding(8) var<storage, read_write> accel: array<vec4<f32>>;
// (Φ, Γ) at the WALL_N + 1 table distances.
@group(0) @binding(9) var<storage, read> wall_table: array<vec2<f32>>;

// −c (p/ρ²) ρ0 Γ(d) n: the mirror-particle pressure force of the wall's continuum.
fn wall_accel(xi: vec3<f32>, p: f32, rho: f32) -> vec3<f32> {
    if WALL == 0u {
        return vec3<f32>(0.0);
    }
    let s = wall_slot(sim, -sdf(sim, xi));
    if s.x < 0.0 {
        return vec3<f32>(0.0);
    }
    let k = u32(s.x);
    let a = wall_table[k].y;
    let gamma = a + s.y * (wall_table[k + 1u].y - a);
    let c = select(1.0, 2.0, PRESSURE == 1u);
    return box_normal(sim, xi) * (-(c * p / (rho * rho)) * sim.rest_density * gamma);
}

@compute @workgroup_size(WG)
fn main(@builtin(workgroup_id) wid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>,
        @builtin(local_invocation_index) l: u32) {
    let i = flat_group(wid, nwg) * WG + l;
    if i >= sim.n {
        return;
    }
    let xi = pos_s[i].xyz;
    let vi = vel_s[i].xyz;
    let rhoi = density[i];
    let pi = pressure[i];
    let pi_rho2 = pi / (rhoi * rhoi);
    let c = cell_unlinear(sim, cell_s[i]);
    let lo = max(c, vec3<u32>(1u)) - vec3<u32>(1u);
    let hi = min(c + vec3<u32>(1u), sim.dims.xyz - vec3<u32>(1u));
    // f: forces per volume (divided by ρ_i at the end); a: accelerations.
    var f = vec3<f32>(0.0);
    var a = vec3<f32>(0.0);
    for (var z = lo.z; z <= hi.z; z++) {
        for (var y = lo.y; y <= hi.y; y++) {
            let first = start[cell_linear(sim, vec3<u32>(lo.x, y, z))];
            let last = start[cell_linear(sim, vec3<u32>(hi.x, y, z)) + 1u];
            for (var j = first; j < last; j++) {
                let d = xi - pos_s[j].xyz;
                let r2 = dot(d, d);
                if r2 >= sim.support2 || j == i {
                    continue;
                }
                let r = sqrt(r2);
                let grad = grad_kernel(sim, d, r);
                let rhoj = density[j];
                let pj = pressure[j];
                if PRESSURE == 1u {
                    a -= grad * (sim.mass * (pi_rho2 + pj / (rhoj * rhoj)));
                } else {
                    f -= grad * (sim.mass * (pi + pj) / (2.0 * rhoj));
                }
                let vj = vel_s[j].xyz;
                if VISC == 0u {
                    f += (vj - vi) * (sim.mu * sim.mass * visc_laplacian(sim, r) / rhoj);
                } else if VISC == 1u {
                    let vr = dot(vi - vj, d);
                    if vr < 0.0 {
                        let mu = sim.h * vr / (r2 + sim.eta2);
                        let rho_bar = 0.5 * (rhoi + rhoj);
                        let pi_ij = (-sim.alpha * sim.speed_of_sound * mu + sim.beta * mu * mu) / rho_bar;
                        a -= grad * (sim.mass * pi_ij);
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
