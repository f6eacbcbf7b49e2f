// The water view's particle splats (src/view/render/water.rs): spheres that keep the
// nearest view distance (-z) per pixel for the filter, and soft Gaussian discs whose
// weights add up to the fluid's thickness. Quads as in impostors.wgsl.

@group(1) @binding(0) var<storage, read> pos: array<vec4<f32>>;

struct SplatOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) uv: vec2<f32>,
    @location(1) centre: vec3<f32>,
}

// A camera-facing quad of half-size `r` about particle `i`, pushed `front` towards the eye.
fn splat(v: u32, i: u32, r: f32, front: f32) -> SplatOut {
    let corner = vec2<f32>(f32(v & 1u), f32(v >> 1u)) * 2.0 - 1.0;
    let centre = (g.view * (g.model * vec4<f32>(pos[i].xyz, 1.0))).xyz;
    var out: SplatOut;
    out.clip = g.proj * vec4<f32>(centre + vec3<f32>(corner * r, front), 1.0);
    out.uv = corner;
    out.centre = centre;
    return out;
}

// Depth spheres of 1.5 radii: discs of 1.42 radii (√2) close a lattice's gaps, which a
// 2D scene has nothing behind to fill.
const DEPTH_RADII: f32 = 1.5;

@vertex
fn depth_vs(@builtin(vertex_index) v: u32, @builtin(instance_index) i: u32) -> SplatOut {
    let r = DEPTH_RADII * g.ramp.w;
    return splat(v, i, r, r);
}

struct DepthOut {
    @location(0) dist: f32,
    @builtin(frag_depth) depth: f32,
}

@fragment
fn depth_fs(in: SplatOut) -> DepthOut {
    let d2 = dot(in.uv, in.uv);
    if d2 > 1.0 {
        discard;
    }
    let p = in.centre + DEPTH_RADII * g.ramp.w * vec3<f32>(in.uv, sqrt(1.0 - d2));
    let clip = g.proj * vec4<f32>(p, 1.0);
    return DepthOut(-p.z, clip.z / clip.w);
}

// Thickness discs reach three radii with a Gaussian of one radius (σ = 1/3 of the quad,
// cut at 3σ), wide enough that a lattice's sum is even to about 1 %.
@vertex
fn thickness_vs(@builtin(vertex_index) v: u32, @builtin(instance_index) i: u32) -> SplatOut {
    return splat(v, i, 3.0 * g.ramp.w, 0.0);
}

@fragment
fn thickness_fs(in: SplatOut) -> @location(0) vec4<f32> {
    let d2 = dot(in.uv, in.uv);
    if d2 > 1.0 {
        discard;
    }
    return vec4<f32>(exp(-4.5 * d2), 0.0, 0.0, 0.0);
}
