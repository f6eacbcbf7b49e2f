// The surface as instanced oriented splats read from a surfel buffer (src/view/render/splats.rs):
// a disc perpendicular to each surfel's normal in 3D, a segment along the level curve in 2D;
// opaque, or "diffuse": fading from the centre and blended. `Surfel`: shaders/surfel.wgsl.

@group(1) @binding(0) var<storage, read> surfels: array<Surfel>;

struct SOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) uv: vec2<f32>,
    @location(1) shade: f32,
}

@vertex
fn vs(@builtin(vertex_index) v: u32, @builtin(instance_index) i: u32) -> SOut {
    let s = surfels[i];
    let corner = vec2<f32>(f32(v & 1u), f32(v >> 1u)) * 2.0 - 1.0;
    let n = normalize((g.model * vec4<f32>(s.normal, 0.0)).xyz);
    let centre = (g.model * vec4<f32>(s.pos, 1.0)).xyz;
    var p: vec3<f32>;
    if g.fluid.w > 0.5 {
        // A segment of length 2r along the in-plane perpendicular of the normal.
        let t = vec3<f32>(-n.y, n.x, 0.0);
        p = centre + t * (corner.x * s.radius) + n * (corner.y * 0.25 * s.radius);
    } else {
        var other = vec3<f32>(1.0, 0.0, 0.0);
        if abs(n.x) > 0.9 {
            other = vec3<f32>(0.0, 1.0, 0.0);
        }
        let a = normalize(cross(n, other));
        let b = cross(n, a);
        p = centre + (a * corner.x + b * corner.y) * s.radius;
    }
    var out: SOut;
    out.clip = g.view_proj * vec4<f32>(p, 1.0);
    out.uv = corner;
    let nv = normalize((g.view * vec4<f32>(n, 0.0)).xyz);
    out.shade = g.light.w + (1.0 - g.light.w) * abs(dot(nv, normalize(g.light.xyz)));
    return out;
}

fn coverage(uv: vec2<f32>) -> f32 {
    if g.fluid.w > 0.5 {
        return 1.0 - abs(uv.y);
    }
    return 1.0 - dot(uv, uv);
}

@fragment
fn opaque_fs(in: SOut) -> @location(0) vec4<f32> {
    if coverage(in.uv) < 0.0 {
        discard;
    }
    return vec4<f32>(g.fluid.rgb * in.shade, 1.0);
}

@fragment
fn diffuse_fs(in: SOut) -> @location(0) vec4<f32> {
    let c = coverage(in.uv);
    if c < 0.0 {
        discard;
    }
    return vec4<f32>(g.fluid.rgb * in.shade, c * c);
}
