// Particles as sphere impostors (3D) or discs (2D): one camera-facing quad per particle,
// read in place from the particle buffers (src/gpu/particles.rs); the fragment writes the
// sphere's own depth and shades it (src/view/render/impostors.rs).

@group(1) @binding(0) var<storage, read> pos: array<vec4<f32>>;
@group(1) @binding(1) var<storage, read> vel: array<vec4<f32>>;
@group(1) @binding(2) var<storage, read> density: array<f32>;
@group(1) @binding(3) var<storage, read> pressure: array<f32>;

struct VOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) uv: vec2<f32>,
    @location(1) centre: vec3<f32>,
    @location(2) colour: vec3<f32>,
}

struct FOut {
    @location(0) colour: vec4<f32>,
    @builtin(frag_depth) depth: f32,
}

fn quantity(i: u32) -> f32 {
    let q = u32(g.ramp.z);
    if q == 1u {
        return length(vel[i].xyz);
    }
    if q == 2u {
        return density[i];
    }
    return pressure[i];
}

@vertex
fn vs(@builtin(vertex_index) v: u32, @builtin(instance_index) i: u32) -> VOut {
    let corner = vec2<f32>(f32(v & 1u), f32(v >> 1u)) * 2.0 - 1.0;
    let centre = (g.view * (g.model * vec4<f32>(pos[i].xyz, 1.0))).xyz;
    let r = g.ramp.w;
    var out: VOut;
    // The quad sits at the sphere's front so its depth never hides the sphere's.
    out.clip = g.proj * vec4<f32>(centre + vec3<f32>(corner * r, r), 1.0);
    out.uv = corner;
    out.centre = centre;
    if u32(g.ramp.z) == 0u {
        out.colour = g.fluid.rgb;
    } else {
        out.colour = ramp(g.modes.x, unit(quantity(i), g.ramp.x, g.ramp.y));
    }
    return out;
}

@fragment
fn fs(in: VOut) -> FOut {
    let d2 = dot(in.uv, in.uv);
    if d2 > 1.0 {
        discard;
    }
    var n = vec3<f32>(in.uv, sqrt(1.0 - d2));
    if g.fluid.w > 0.5 {
        n = vec3<f32>(0.3 * in.uv, 1.0);
    }
    n = normalize(n);
    let p = in.centre + g.ramp.w * n;
    let clip = g.proj * vec4<f32>(p, 1.0);
    let l = normalize(g.light.xyz);
    let diffuse = max(dot(n, l), 0.0);
    let h = normalize(l + vec3<f32>(0.0, 0.0, 1.0));
    let spec = pow(max(dot(n, h), 0.0), 40.0) * 0.35;
    var out: FOut;
    out.colour = vec4<f32>(in.colour * (g.light.w + (1.0 - g.light.w) * diffuse) + vec3<f32>(spec), 1.0);
    out.depth = clip.z / clip.w;
    return out;
}
