// Stage `grid`, part 2: reorder the particles into cell order (DFSPH's warm start:
// scatter_warm.wgsl, so that neither binds more than a browser's 10 storage buffers).

@group(0) @binding(0) var<uniform> sim: Sim;
@group(0) @binding(1) var<storage, read> cell: array<u32>;
@group(0) @binding(2) var<storage, read> rank: array<u32>;
@group(0) @binding(3) var<storage, read> start: array<u32>;
@group(0) @binding(4) var<storage, read> pos: array<vec4<f32>>;
@group(0) @binding(5) var<storage, read> vel: array<vec4<f32>>;
@group(0) @binding(6) var<storage, read> id: array<u32>;
@group(0) @binding(7) var<storage, read_write> pos_s: array<vec4<f32>>;
@group(0) @binding(8) var<storage, read_write> vel_s: array<vec4<f32>>;
@group(0) @binding(9) var<storage, read_write> id_s: array<u32>;
@group(0) @binding(10) var<storage, read_write> cell_s: array<u32>;

@compute @workgroup_size(WG)
fn main(@builtin(workgroup_id) wid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>,
        @builtin(local_invocation_index) l: u32) {
    let i = flat_group(wid, nwg) * WG + l;
    if i >= sim.n {
        return;
    }
    let c = cell[i];
    let dst = start[c] + rank[i];
    pos_s[dst] = pos[i];
    vel_s[dst] = vel[i];
    id_s[dst] = id[i];
    cell_s[dst] = c;
}
