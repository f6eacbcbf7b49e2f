// Stage `grid`, part 1: each particle's cell and its rank within the cell (the
// atomic count's old value), counting the particles per cell.

@group(0) @binding(0) var<uniform> sim: Sim;
@group(0) @binding(1) var<storage, read> pos: array<vec4<f32>>;
@group(0) @binding(2) var<storage, read_write> cell: array<u32>;
@group(0) @binding(3) var<storage, read_write> rank: array<u32>;
// cells + 1 entries; the prefix sum turns it into the cell starts.
@group(0) @binding(4) var<storage, read_write> count: array<atomic<u32>>;

@compute @workgroup_size(WG)
fn clear(@builtin(workgroup_id) wid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>,
         @builtin(local_invocation_index) l: u32) {
    let i = flat_group(wid, nwg) * WG + l;
    if i <= sim.dims.w {
        atomicStore(&count[i], 0u);
    }
}

@compute @workgroup_size(WG)
fn count_cells(@builtin(workgroup_id) wid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>,
               @builtin(local_invocation_index) l: u32) {
    let i = flat_group(wid, nwg) * WG + l;
    if i >= sim.n {
        return;
    }
    let c = cell_linear(sim, cell_coords(sim, pos[i].xyz));
    cell[i] = c;
    rank[i] = atomicAdd(&count[c], 1u);
}
