// A particle's footprint on the picture, which the compute splats share (water_splats.wgsl,
// impostor_splats.wgsl; CPU twins in src/view/render/footprint.rs).

// The particle of a splat thread (256 a workgroup; beyond 65 535 workgroups the
// dispatch is split over y, src/gpu/pipeline.rs `groups`).
fn splat_particle(wid: vec3<u32>, nwg: vec3<u32>, lid: u32) -> u32 {
    return (wid.x + wid.y * nwg.x) * 256u + lid;
}

// A camera-facing square of half-size `r` about a view-space centre, `front` towards the
// eye, on a picture of `size` pixels: its centre and half-size in pixels. The square is
// parallel to the screen, so its projection is a square too (perspective or orthographic).
struct Footprint {
    centre: vec2<f32>,
    half: f32,
    // The square is in front of the camera, within the depth range.
    seen: bool,
}

fn footprint(c: vec3<f32>, r: f32, front: f32, size: vec2<f32>) -> Footprint {
    let q = g.proj * vec4<f32>(c.xy, c.z + front, 1.0);
    let e = g.proj * vec4<f32>(c.x + r, c.y, c.z + front, 1.0);
    let px = vec2<f32>(0.5 * (q.x / q.w + 1.0) * size.x, 0.5 * (1.0 - q.y / q.w) * size.y);
    let half = (0.5 * (e.x / e.w + 1.0) * size.x) - px.x;
    let z = q.z / q.w;
    return Footprint(px, half, q.w > 0.0 && z >= 0.0 && z <= 1.0 && half > 0.0);
}

// The pixels of a grid whose pixel x is centred on the picture's `scale` (x + 0.5) that a
// footprint covers, clamped to the grid's `size`: lo, hi (inclusive).
fn span_lo(f: Footprint, scale: f32) -> vec2<i32> {
    return max(vec2<i32>(ceil((f.centre - f.half) / scale - 0.5)), vec2<i32>(0));
}

fn span_hi(f: Footprint, scale: f32, size: vec2<i32>) -> vec2<i32> {
    return min(vec2<i32>(floor((f.centre + f.half) / scale - 0.5)), size - 1);
}

// The unit-disc coordinates of the grid's pixel `p` in a footprint (y up).
fn disc_uv(f: Footprint, p: vec2<i32>, scale: f32) -> vec2<f32> {
    let at = scale * (vec2<f32>(p) + 0.5);
    return vec2<f32>(at.x - f.centre.x, f.centre.y - at.y) / f.half;
}

fn view_centre(p: vec3<f32>) -> vec3<f32> {
    return (g.view * (g.model * vec4<f32>(p, 1.0))).xyz;
}

// A sphere's view distance at unit-disc coordinates `uv` (|uv| ≤ 1) of its front.
fn sphere_distance(c: vec3<f32>, r: f32, uv: vec2<f32>) -> f32 {
    return -(c.z + r * sqrt(1.0 - dot(uv, uv)));
}
