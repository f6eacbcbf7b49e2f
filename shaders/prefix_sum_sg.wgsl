// `scan_blocks` (prefix_sum.wgsl) on adapters with subgroups (docs/gpu.md, subgroups):
// each subgroup scans its lanes with one subgroup sum, one invocation scans the
// subgroups' totals, so a block takes two workgroup barriers instead of 2 log2(WG) + 1
// (llvmpipe runs a barrier as a switch of every invocation group's coroutine). Assumes
// a subgroup's lanes are consecutive local invocations, as on llvmpipe and on the GPUs
// with subgroups we know of; tests/gpu/kernels.rs checks the scan exactly.

@compute @workgroup_size(WG)
fn scan_blocks_sg(@builtin(workgroup_id) wid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>,
                  @builtin(local_invocation_index) l: u32, @builtin(subgroup_size) sg: u32) {
    let block = flat_group(wid, nwg);
    let i = block * WG + l;
    var v = 0u;
    if i < level.n {
        v = data[i];
    }
    let x = subgroupInclusiveAdd(v);
    let g = l / sg;
    if l % sg == sg - 1u {
        tile[g] = x;
    }
    workgroupBarrier();
    if l == 0u {
        var acc = 0u;
        for (var k = 0u; k < WG / sg; k++) {
            let t = tile[k];
            tile[k] = acc;
            acc += t;
        }
        if block * WG < level.n {
            sums[block] = acc;
        }
    }
    workgroupBarrier();
    if i < level.n {
        data[i] = tile[g] + x - v;
    }
}
