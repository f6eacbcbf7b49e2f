// Stage `density` on adapters with subgroups (docs/gpu.md, subgroups): the lanes of a
// subgroup (consecutive sorted particles, mostly of one cell) walk the union of their
// candidate rows together; each chunk of 8 candidates is loaded once, one per lane, and
// broadcast from lanes 0..7 (constant lanes: one register extract on llvmpipe), instead
// of every lane gathering every candidate. Needs subgroups of at least 8 lanes. A lane
// counts only its own rows' candidates, in the same order as `main`, so the sums and
// the lists are those of `main` (density.wgsl). naga takes subgroup builtins without
// WGSL's `enable subgroups;` (it rejects the directive), given the device feature.

const EMPTY: vec2<u32> = vec2<u32>(0xffffffffu, 0u);

// Candidate j at xj for particle i: its kernel term when it is in i's own row range
// `own`, and its bit (j - s) when it is within the support (itself too). Past the row's end j is in no
// lane's range, so a short last chunk adds nothing.
fn visit(xi: vec3<f32>, own: vec2<u32>, s: u32, j: u32, xj: vec3<f32>, k: Kernel,
         sum: ptr<function, f32>, bits: ptr<function, u32>) {
    let d = xi - xj;
    let r2 = dot(d, d);
    let in_own = j >= own.x && j < own.y;
    *sum += select(0.0, density_kernel(k, r2), in_own);
    *bits |= select(0u, 1u << (j - s), r2 < k.support2 && in_own);
}

@compute @workgroup_size(WG)
fn main_sg(@builtin(workgroup_id) wid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>,
           @builtin(local_invocation_index) l: u32, @builtin(subgroup_invocation_id) lane: u32) {
    let i0 = flat_group(wid, nwg) * WG + l;
    // Lanes past the end stay to the end (shuffles read every lane), as the last particle.
    let i = min(i0, sim.n - 1u);
    let xi = pos_s[i].xyz;
    let rows = rows_of(sim, xi, cell_unlinear(sim, cell_s[i]));
    let k = kernel_of(sim);
    var count = vec2<u32>(0u);
    var sum = 0.0;
    for (var z = subgroupMin(rows.lo.z); z <= subgroupMax(rows.hi.z); z++) {
        for (var y = subgroupMin(rows.lo.y); y <= subgroupMax(rows.hi.y); y++) {
            var own = EMPTY;
            if all(vec2<u32>(y, z) >= rows.lo.yz) && all(vec2<u32>(y, z) <= rows.hi.yz) {
                let r = row_range(sim, rows, y, z);
                own = select(EMPTY, r, r.x < r.y);
            }
            let lo = subgroupMin(own.x);
            let hi = subgroupMax(own.y);
            for (var s = lo; s < hi; s += 32u) {
                let e = min(s + 32u, hi);
                var bits = 0u;
                for (var c = s; c < e; c += 8u) {
                    let m = pos_s[min(c + (lane & 7u), e - 1u)];
                    visit(xi, own, s, c, subgroupBroadcast(m, 0u).xyz, k, &sum, &bits);
                    visit(xi, own, s, c + 1u, subgroupBroadcast(m, 1u).xyz, k, &sum, &bits);
                    visit(xi, own, s, c + 2u, subgroupBroadcast(m, 2u).xyz, k, &sum, &bits);
                    visit(xi, own, s, c + 3u, subgroupBroadcast(m, 3u).xyz, k, &sum, &bits);
                    visit(xi, own, s, c + 4u, subgroupBroadcast(m, 4u).xyz, k, &sum, &bits);
                    visit(xi, own, s, c + 5u, subgroupBroadcast(m, 5u).xyz, k, &sum, &bits);
                    visit(xi, own, s, c + 6u, subgroupBroadcast(m, 6u).xyz, k, &sum, &bits);
                    visit(xi, own, s, c + 7u, subgroupBroadcast(m, 7u).xyz, k, &sum, &bits);
                }
                if NEIGHBOUR_SLOTS != 0u {
                    // Itself is no neighbour: its bit cleared once per block, not tested per candidate.
                    bits &= ~select(0u, 1u << (i - s), i - s < 32u);
                    record(i, s, bits, &count);
                }
            }
        }
    }
    if i0 < sim.n {
        finish(i, xi, sum, count);
    }
}
