// Stage `density`: ρ_i = m Σ_j W(r_ij) over the 3 × 3 (× 3) cells (itself included),
// plus the walls' share ρ0 Φ(d) when they count, then the equation of state
// (docs/model.md). With NEIGHBOUR_SLOTS it also records the neighbours (within the support,
// itself excluded) for `forces`, as the CPU stage does.

@group(0) @binding(0) var<uniform> sim: Sim;
@group(0) @binding(1) var<storage, read> start: array<u32>;
@group(0) @binding(2) var<storage, read> cell_s: array<u32>;
@group(0) @binding(3) var<storage, read> pos_s: array<vec4<f32>>;
@group(0) @binding(4) var<storage, read_write> density: array<f32>;
@group(0) @binding(5) var<storage, read_write> pressure: array<f32>;
// The wall tables (wall.wgsl).
@group(0) @binding(6) var<storage, read> wall_table: array<vec4<f32>>;
// The neighbour lists' two halves, as words (s, bits), and each particle's neighbour
// and word counts (neighbours.wgsl list_counts; more words than fit: its list holds
// nothing forces may use).
@group(0) @binding(7) var<storage, read_write> nbr: array<vec2<u32>>;
@group(0) @binding(8) var<storage, read_write> nbr_hi: array<vec2<u32>>;
@group(0) @binding(9) var<storage, read_write> nbr_count: array<u32>;
// Bindings 10 on, and `store_packed`, come from density_out.wgsl (the step's packed
// copies for forces written here) or density_out_split.wgsl (written by `pack`, on
// adapters that grant fewer than 13 storage buffers a stage: browsers, docs/web.md).

// ρ0 Φ at xi, Γ⃗ stored for forces.
// The incompressible solver's walls are images (dfsph.wgsl `factor`), not tables.
fn wall_density(i: u32, xi: vec3<f32>) -> f32 {
    if WALL_DENSITY == 0u || DFSPH != 0u {
        return 0.0;
    }
    let share = wall_share(xi);
    wall_s[i] = vec4<f32>(share.yzw, 0.0);
    return sim.rest_density * share.x;
}

fn eos(rho: f32) -> f32 {
    var p: f32;
    if TAIT == 0u {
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
    let rows = rows_of(sim, xi, cell_unlinear(sim, cell_s[i]));
    let k = kernel_of(sim);
    var count = vec2<u32>(0u);
    var sum = 0.0;
    for (var z = rows.lo.z; z <= rows.hi.z; z++) {
        for (var y = rows.lo.y; y <= rows.hi.y; y++) {
            let run = row_range(sim, rows, y, z);
            for (var s = run.x; s < run.y; s += 32u) {
                // The neighbours among 32 candidates as bits, stored as one word: a
                // store per candidate, or per neighbour, costs on every lane each time
                // (docs/gpu.md, neighbour lists).
                var bits = 0u;
                for (var j = s; j < min(s + 32u, run.y); j++) {
                    let d = xi - pos_s[j].xyz;
                    let r2 = dot(d, d);
                    sum += density_kernel(k, r2);
                    bits |= select(0u, 1u << (j - s), r2 < k.support2 && j != i);
                }
                if NEIGHBOUR_SLOTS != 0u {
                    record(i, s, bits, &count);
                }
            }
        }
    }
    finish(i, xi, sum, count);
}

// Appends the neighbours marked in `bits` (candidate s + b for bit b) to particle i's
// list as one word; count: (neighbours, words) so far, counting past the slots.
fn record(i: u32, s: u32, bits: u32, count: ptr<function, vec2<u32>>) {
    if bits == 0u {
        return;
    }
    let half = list_half();
    let w = (*count).y;
    if w < half {
        nbr[i * half + w] = vec2<u32>(s, bits);
    } else if w < 2u * half {
        nbr_hi[i * half + w - half] = vec2<u32>(s, bits);
    }
    *count += vec2<u32>(countOneBits(bits), 1u);
}

// Density and pressure of particle i, its neighbour and word counts recorded.
fn finish(i: u32, xi: vec3<f32>, sum: f32, count: vec2<u32>) {
    if NEIGHBOUR_SLOTS != 0u {
        nbr_count[i] = list_counts(count.x, count.y);
    }
    let rho = sum * sim.mass + wall_density(i, xi);
    let p = eos(rho);
    density[i] = rho;
    pressure[i] = p;
    store_packed(i, xi, p, rho);
}
