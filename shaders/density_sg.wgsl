// Stage `density` on adapters with subgroups (docs/gpu.md, subgroups): the lanes of a
// subgroup (consecutive sorted particles, mostly of one cell) walk the union of their
// candidate rows together; each chunk of candidates is loaded once, one per lane, and
// passed round by shuffles, instead of every lane gathering every candidate. A lane
// counts only its own rows' candidates, in the same order as `main`, so the sums and
// the lists are those of `main` (density.wgsl). naga takes subgroup builtins without
// WGSL's `enable subgroups;` (it rejects the directive), given the device feature.

const EMPTY: vec2<u32> = vec2<u32>(0xffffffffu, 0u);

@compute @workgroup_size(WG)
fn main_sg(@builtin(workgroup_id) wid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>,
           @builtin(local_invocation_index) l: u32, @builtin(subgroup_invocation_id) lane: u32,
           @builtin(subgroup_size) sg: u32) {
    let i0 = flat_group(wid, nwg) * WG + l;
    // Lanes past the end stay to the end (shuffles read every lane), as the last particle.
    let i = min(i0, sim.n - 1u);
    let xi = pos_s[i].xyz;
    let rows = rows_of(sim, xi, cell_unlinear(sim, cell_s[i]));
    let chunk = min(sg, 32u);
    var count = 0u;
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
                for (var c = s; c < e; c += chunk) {
                    let mine = pos_s[min(c + min(lane, chunk - 1u), e - 1u)];
                    for (var k = 0u; k < min(chunk, e - c); k++) {
                        let j = c + k;
                        let d = xi - subgroupShuffle(mine, k).xyz;
                        let r2 = dot(d, d);
                        let in_own = j >= own.x && j < own.y;
                        sum += select(0.0, density_kernel(sim, r2), in_own);
                        bits |= select(0u, 1u << (j - s), r2 < sim.support2 && in_own && j != i);
                    }
                }
                if NLIST != 0u {
                    record(i, s, bits, &count);
                }
            }
        }
    }
    if i0 < sim.n {
        finish(i, xi, sum, count);
    }
}
