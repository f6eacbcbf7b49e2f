// The rounded container as glass: a transparent shell, more opaque where it is seen
// edge-on (a Fresnel-like rim), and its outline as lines (src/view/render/container.rs).

struct GlassOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) normal: vec3<f32>,
    @location(1) view_pos: vec3<f32>,
}

@vertex
fn glass_vs(@location(0) p: vec3<f32>, @location(1) n: vec3<f32>) -> GlassOut {
    let world = g.model * vec4<f32>(p, 1.0);
    var out: GlassOut;
    out.clip = g.view_proj * world;
    out.view_pos = (g.view * world).xyz;
    out.normal = (g.view * (g.model * vec4<f32>(n, 0.0))).xyz;
    return out;
}

@fragment
fn glass_fs(in: GlassOut) -> @location(0) vec4<f32> {
    let n = normalize(in.normal);
    // Towards the eye: the view-space position for a perspective camera, +Z for a flat one.
    var e = normalize(-in.view_pos);
    if g.fluid.w > 0.5 {
        e = vec3<f32>(0.0, 0.0, 1.0);
    }
    let facing = abs(dot(n, e));
    let rim = pow(1.0 - facing, 3.0);
    let l = normalize(g.light.xyz);
    let spec = pow(max(dot(reflect(-l, n * sign(dot(n, e))), e), 0.0), 60.0);
    let a = clamp(g.glass.a + 0.55 * rim + 0.5 * spec, 0.0, 1.0);
    return vec4<f32>(g.glass.rgb + vec3<f32>(spec), a);
}

@vertex
fn line_vs(@location(0) p: vec3<f32>) -> @builtin(position) vec4<f32> {
    return g.view_proj * (g.model * vec4<f32>(p, 1.0));
}

@fragment
fn line_fs() -> @location(0) vec4<f32> {
    return g.outline;
}
