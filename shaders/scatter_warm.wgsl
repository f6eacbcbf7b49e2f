// Stage `grid`, part 2, DFSPH: the solves' warm start re-ordered with the particles
// (as scatter.wgsl re-orders them).

@group(0) @binding(0) var<uniform> sim: Sim;
@group(0) @binding(1) var<storage, read> cell: array<u32>;
@group(0) @binding(2) var<storage, read> rank: array<u32>;
@group(0) @binding(3) var<storage, read> start: array<u32>;
@group(0) @binding(4) var<storage, read> warm: array<vec2<f32>>;
@group(0) @binding(5) var<storage, read_write> warm_s: array<vec2<f32>>;

@compute @workgroup_size(WG)
fn main(@builtin(workgroup_id) wid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>,
        @builtin(local_invocation_index) l: u32) {
    let i = flat_group(wid, nwg) * WG + l;
    if i >= sim.n {
        return;
    }
    warm_s[start[cell[i]] + rank[i]] = warm[i];
}
