// One surface element (src/surface/mod.rs `Surfel`): written by the surface passes
// (surfels.wgsl), drawn by the viewer's splats (view/splats.wgsl).

struct Surfel {
    pos: vec3<f32>,
    radius: f32,
    normal: vec3<f32>,
    value: f32,
}
