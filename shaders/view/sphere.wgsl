// A lit sphere impostor (src/view/render/mod.rs, VIEW_SPHERE): a camera-facing quad at
// the sphere's front whose fragments write the sphere's own depth; a flat disc in 2D.
// The particles' impostors and the spray's droplets share it.

struct SphereOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) uv: vec2<f32>,
    @location(1) centre: vec3<f32>,
    @location(2) colour: vec3<f32>,
    @location(3) @interpolate(flat) radius: f32,
}

struct SphereFrag {
    @location(0) colour: vec4<f32>,
    @builtin(frag_depth) depth: f32,
}

// Corner `v` (0..4, a strip) of the quad of the sphere at world position `p`.
fn sphere_vertex(v: u32, p: vec3<f32>, r: f32, colour: vec3<f32>) -> SphereOut {
    let corner = vec2<f32>(f32(v & 1u), f32(v >> 1u)) * 2.0 - 1.0;
    let centre = (g.view * (g.model * vec4<f32>(p, 1.0))).xyz;
    var out: SphereOut;
    // The quad sits at the sphere's front so its depth never hides the sphere's.
    out.clip = g.proj * vec4<f32>(centre + vec3<f32>(corner * r, r), 1.0);
    out.uv = corner;
    out.centre = centre;
    out.colour = colour;
    out.radius = r;
    return out;
}

// The shaded sphere at a fragment inside the disc (`in.uv` within the unit circle).
fn sphere_shade(in: SphereOut) -> SphereFrag {
    let d2 = dot(in.uv, in.uv);
    var n = vec3<f32>(in.uv, sqrt(max(1.0 - d2, 0.0)));
    if g.fluid.w > 0.5 {
        n = vec3<f32>(0.3 * in.uv, 1.0);
    }
    n = normalize(n);
    let p = in.centre + in.radius * n;
    let clip = g.proj * vec4<f32>(p, 1.0);
    let l = normalize(g.light.xyz);
    let diffuse = max(dot(n, l), 0.0);
    let h = normalize(l + vec3<f32>(0.0, 0.0, 1.0));
    let spec = pow(max(dot(n, h), 0.0), 40.0) * 0.35;
    var out: SphereFrag;
    out.colour = vec4<f32>(in.colour * (g.light.w + (1.0 - g.light.w) * diffuse) + vec3<f32>(spec), 1.0);
    out.depth = clip.z / clip.w;
    return out;
}
