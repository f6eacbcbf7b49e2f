// Exclusive prefix sum, one level of a multi-level scan: each workgroup scans 256
// entries in place and writes its total to `sums`; after the next level has scanned
// `sums`, `add_sums` adds each block's offset back.

struct ScanLevel {
    n: u32,
}

@group(0) @binding(0) var<uniform> level: ScanLevel;
@group(0) @binding(1) var<storage, read_write> data: array<u32>;
@group(0) @binding(2) var<storage, read_write> sums: array<u32>;

var<workgroup> tile: array<u32, WG>;

@compute @workgroup_size(WG)
fn scan_blocks(@builtin(workgroup_id) wid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>,
               @builtin(local_invocation_index) l: u32) {
    let block = flat_group(wid, nwg);
    let i = block * WG + l;
    var v = 0u;
    if i < level.n {
        v = data[i];
    }
    tile[l] = v;
    workgroupBarrier();
    for (var off = 1u; off < WG; off = off * 2u) {
        var add = 0u;
        if l >= off {
            add = tile[l - off];
        }
        workgroupBarrier();
        tile[l] = tile[l] + add;
        workgroupBarrier();
    }
    if i < level.n {
        data[i] = tile[l] - v;
    }
    if l == WG - 1u && block * WG < level.n {
        sums[block] = tile[l];
    }
}

@compute @workgroup_size(WG)
fn add_sums(@builtin(workgroup_id) wid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>,
            @builtin(local_invocation_index) l: u32) {
    let block = flat_group(wid, nwg);
    let i = block * WG + l;
    if i < level.n {
        data[i] = data[i] + sums[block];
    }
}
