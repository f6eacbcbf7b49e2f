// Stage `density`'s outputs on adapters with fewer storage buffers a stage: the packed
// copies are left to `pack` (pack.wgsl), so density binds 10 (docs/web.md).
@group(0) @binding(10) var<storage, read_write> wall_s: array<vec4<f32>>;

fn store_packed(i: u32, xi: vec3<f32>, p: f32, rho: f32) {}
