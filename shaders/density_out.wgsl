// Stage `density`'s outputs for forces, written by density itself (docs/gpu.md).
@group(0) @binding(10) var<storage, read> vel_s: array<vec4<f32>>;
// What forces reads of each neighbour, in two vec4s (two loads instead of four; a
// load at a per-lane index is a loop over the lanes on llvmpipe, docs/gpu.md):
// (position, pressure term) and (velocity, density).
@group(0) @binding(11) var<storage, read_write> xq_s: array<vec4<f32>>;
@group(0) @binding(12) var<storage, read_write> vr_s: array<vec4<f32>>;
// The walls' Γ⃗ (wall.wgsl) per sorted particle, for forces: the tables are read here
// only (llvmpipe runs the table code for every lane, walls near or not, docs/gpu.md).
@group(0) @binding(13) var<storage, read_write> wall_s: array<vec4<f32>>;

fn store_packed(i: u32, xi: vec3<f32>, p: f32, rho: f32) {
    xq_s[i] = pack_xq(xi, p, rho);
    vr_s[i] = vec4<f32>(vel_s[i].xyz, rho);
}
