// Stage `density`: ρ_i = m Σ_j W(r_ij) over the 3 × 3 (× 3) cells (itself included),
// plus the walls' share ρ0 Φ(d) when they count, then the equation of state
// (docs/model.md).

@group(0) @binding(0) var<uniform> sim: Sim;
@group(0) @binding(1) var<storage, read> start: array<u32>;
@group(0) @binding(2) var<storage, read> cell_s: array<u32>;
@group(0) @binding(3) var<storage, read> pos_s: array<vec4<f32>>;
@group(0) @binding(4) var<storage, read_write> density: array<f32>;
@group(0) @binding(5) var<storage, read_write> pressure: array<f32>;
// (Φ, Γ) at the WALL_N + 1 table distances.
@group(0) @binding(6) var<storage, read> wall_table: array<vec2<f32>>;

fn wall_density(xi: vec3<f32>) -> f32 {
    if WALL == 0u {
        return 0.0;
    }
    let s = wall_slot(sim, -sdf(sim, xi));
    if s.x < 0.0 {
        return 0.0;
    }
    let k = u32(s.x);
    let a = wall_table[k].x;
    return sim.rest_density * (a + s.y * (wall_table[k + 1u].x - a));
}

fn eos(rho: f32) -> f32 {
    var p: f32;
    if EOS == 0u {
        p = sim.eos_k * (rho - sim.rest_density);
    } else {
        p = sim.eos_k * (pow(rho / sim.rest_density, sim.eos_gamma) - 1.0);
    }
    if sim.clamp_negative != 0u {
        p = max(p, 0.0);
    }
    return p;
}

@compute @workgroup_size(WG)
fn main(@builtin(workgroup_id) wid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>,
        @builtin(local_invocation_index) l: u32) {
    let i = flat_group(wid, nwg) * WG + l;
    if i >= sim.n {
        return;
    }
    let xi = pos_s[i].xyz;
    let c = cell_unlinear(sim, cell_s[i]);
    let lo = max(c, vec3<u32>(1u)) - vec3<u32>(1u);
    let hi = min(c + vec3<u32>(1u), sim.dims.xyz - vec3<u32>(1u));
    var sum = 0.0;
    for (var z = lo.z; z <= hi.z; z++) {
        for (var y = lo.y; y <= hi.y; y++) {
            let first = start[cell_linear(sim, vec3<u32>(lo.x, y, z))];
            let last = start[cell_linear(sim, vec3<u32>(hi.x, y, z)) + 1u];
            for (var j = first; j < last; j++) {
                let d = xi - pos_s[j].xyz;
                sum += density_kernel(sim, dot(d, d));
            }
        }
    }
    let rho = sum * sim.mass + wall_density(xi);
    density[i] = rho;
    pressure[i] = eos(rho);
}
