// The water view's screen passes (src/view/render/water.rs, docs/viewer.md "Water"):
// the narrow-range filter of the splats' view distance (Truong & Yuksel 2018), one axis
// per pass; then the shading: normals from the filtered distance, Fresnel (Schlick)
// reflection of a sky gradient, and refraction of the scene behind, absorbed by the
// thickness (Beer–Lambert), after van der Laan et al. 2009.

@group(1) @binding(0) var<uniform> w: Water;
@group(1) @binding(1) var dist_tex: texture_2d<f32>;
@group(1) @binding(2) var scene_tex: texture_2d<f32>;
@group(1) @binding(3) var scene_smp: sampler;
// The splats' outputs (water_splats.wgsl).
@group(1) @binding(4) var<storage, read> dist_bits: array<u32>;
@group(1) @binding(5) var<storage, read> thick_sum: array<u32>;

// The distance target's clear value: no fluid there (water.rs `EMPTY`).
const NONE: f32 = 1e19;

@vertex
fn screen_vs(@builtin(vertex_index) v: u32) -> @builtin(position) vec4<f32> {
    let uv = vec2<f32>(f32((v << 1u) & 2u), f32(v & 2u));
    return vec4<f32>(uv * 2.0 - 1.0, 0.0, 1.0);
}

// The splats' nearest distance per pixel, as a texture for the filter.
@fragment
fn resolve_fs(@builtin(position) frag: vec4<f32>) -> @location(0) f32 {
    let p = vec2<i32>(frag.xy);
    let bits = dist_bits[u32(p.y) * u32(w.screen.x) + u32(p.x)];
    if bits == 0u {
        return 2.0 * NONE;
    }
    return bitcast<f32>(~bits);
}

// The splats' weight at the picture's pixel `p`: bilinear between the thickness grid's
// pixels (each centred on the picture's 2x + 1, 2y + 1).
fn thickness_at(p: vec2<i32>) -> f32 {
    let size = vec2<i32>(w.splat.yz);
    let q = (vec2<f32>(p) + 0.5) * 0.5 - 0.5;
    let q0 = vec2<i32>(floor(q));
    let f = q - vec2<f32>(q0);
    var sum = 0.0;
    for (var k = 0; k < 4; k++) {
        let o = vec2<i32>(k & 1, k >> 1u);
        let c = clamp(q0 + o, vec2<i32>(0), size - 1);
        let wt = mix(1.0 - f, f, vec2<f32>(o));
        sum += wt.x * wt.y * f32(thick_sum[u32(c.y * size.x + c.x)]);
    }
    return sum / THICK_UNIT;
}

fn dist_at(p: vec2<i32>) -> f32 {
    let s = vec2<i32>(w.screen.xy);
    if any(p < vec2<i32>(0)) || any(p >= s) {
        return 2.0 * NONE;
    }
    return textureLoad(dist_tex, p, 0).r;
}

// Pixels per metre at view distance `d` (perspective or orthographic).
fn px_per_m(d: f32) -> f32 {
    let cw = g.proj[3][3] - g.proj[2][3] * d;
    return 0.5 * w.screen.y * g.proj[1][1] / max(cw, 1e-6);
}

// One side's sample: dropped (with its mirror) in front of the range, clamped behind
// it, and widening the range otherwise.
struct Side {
    near: f32,
    far: f32,
}

fn narrow_range(p: vec2<i32>, dir: vec2<i32>) -> f32 {
    let d = dist_at(p);
    if d > NONE {
        return d;
    }
    let r = g.ramp.w;
    let sigma = max(w.blur.x * r * px_per_m(d), 0.5);
    let n = min(i32(ceil(3.0 * sigma)), i32(w.blur.y));
    let range = w.blur.z * r;
    let behind = d + w.blur.w * r;
    var sides = array<Side, 2>(Side(d - range, d + range), Side(d - range, d + range));
    var sum = d;
    var wsum = 1.0;
    for (var k = 1; k <= n; k++) {
        let wk = exp(-f32(k * k) / (2.0 * sigma * sigma));
        var s = vec2<f32>(dist_at(p + k * dir), dist_at(p - k * dir));
        var wt = vec2<f32>(wk);
        for (var j = 0; j < 2; j++) {
            if s[j] > NONE || s[j] < sides[j].near {
                // No fluid, or in front: left out with its mirror, so that the window
                // stays symmetric and a sloped surface keeps its depth.
                wt = vec2<f32>(0.0);
            } else if s[j] > sides[j].far {
                s[j] = behind;
            } else {
                sides[j].near = min(sides[j].near, s[j] - range);
                sides[j].far = max(sides[j].far, s[j] + range);
            }
        }
        sum += dot(s, wt);
        wsum += wt.x + wt.y;
    }
    return sum / wsum;
}

@fragment
fn filter_x_fs(@builtin(position) frag: vec4<f32>) -> @location(0) f32 {
    return narrow_range(vec2<i32>(frag.xy), vec2<i32>(1, 0));
}

@fragment
fn filter_y_fs(@builtin(position) frag: vec4<f32>) -> @location(0) f32 {
    return narrow_range(vec2<i32>(frag.xy), vec2<i32>(0, 1));
}

// The view-space point of pixel `p` at view distance `d`, solved from the projection's
// terms (no skew, as the camera's perspective and orthographic matrices and px_per_m).
fn view_pos(p: vec2<i32>, d: f32) -> vec3<f32> {
    let ndc = vec2<f32>((f32(p.x) + 0.5) / w.screen.x * 2.0 - 1.0, 1.0 - (f32(p.y) + 0.5) / w.screen.y * 2.0);
    let z = -d;
    let cw = g.proj[2][3] * z + g.proj[3][3];
    let x = (ndc.x * cw - g.proj[2][0] * z - g.proj[3][0]) / g.proj[0][0];
    let y = (ndc.y * cw - g.proj[2][1] * z - g.proj[3][1]) / g.proj[1][1];
    return vec3<f32>(x, y, z);
}

// The surface's tangent along `step` (pixels): the one-sided difference that changes
// depth less, so silhouettes do not bend the normal (van der Laan et al.).
fn tangent(p: vec2<i32>, c: vec3<f32>, step: vec2<i32>) -> vec3<f32> {
    let df = dist_at(p + step);
    let db = dist_at(p - step);
    let f = view_pos(p + step, df) - c;
    let b = c - view_pos(p - step, db);
    if df < NONE && (db >= NONE || abs(f.z) < abs(b.z)) {
        return f;
    }
    if db < NONE {
        return b;
    }
    return vec3<f32>(f32(step.x), -f32(step.y), 0.0);
}

fn sky(dir: vec3<f32>) -> vec3<f32> {
    let horizon = vec3<f32>(0.62, 0.7, 0.78);
    let zenith = vec3<f32>(0.1, 0.28, 0.62);
    let ground = vec3<f32>(0.03, 0.03, 0.035);
    if dir.y >= 0.0 {
        return mix(horizon, zenith, sqrt(dir.y));
    }
    return mix(horizon, ground, min(-4.0 * dir.y, 1.0));
}

struct ShadeOut {
    @location(0) colour: vec4<f32>,
    @builtin(frag_depth) depth: f32,
}

@fragment
fn shade_fs(@builtin(position) frag: vec4<f32>) -> ShadeOut {
    let p = vec2<i32>(frag.xy);
    let uv = frag.xy / w.screen.xy;
    let d = dist_at(p);
    if d > NONE {
        return ShadeOut(textureSampleLevel(scene_tex, scene_smp, uv, 0.0), 1.0);
    }
    let c = view_pos(p, d);
    let n = normalize(cross(tangent(p, c, vec2<i32>(0, 1)), tangent(p, c, vec2<i32>(1, 0))));
    // Towards the eye: the view-space position for a perspective camera, +Z for a flat one.
    var e = normalize(-c);
    if g.fluid.w > 0.5 {
        e = vec3<f32>(0.0, 0.0, 1.0);
    }
    let cos_i = max(dot(n, e), 0.0);
    let fresnel = 0.02 + 0.98 * pow(1.0 - cos_i, 5.0);
    let reflected = sky(normalize((w.inv_view * vec4<f32>(reflect(-e, n), 0.0)).xyz));
    let t = thickness_at(p) * w.screen.z;
    let through = exp(-w.absorb.rgb * t);
    let behind = textureSampleLevel(scene_tex, scene_smp, uv + vec2<f32>(-n.x, n.y) * w.screen.w, 0.0).rgb;
    let l = normalize(g.light.xyz);
    let scatter = w.deep.rgb * (g.light.w + (1.0 - g.light.w) * max(dot(n, l), 0.0));
    let body = behind * through + scatter * (vec3<f32>(1.0) - through);
    let spec = pow(max(dot(n, normalize(l + e)), 0.0), 120.0) * 0.8;
    let clip = g.proj * vec4<f32>(c, 1.0);
    return ShadeOut(vec4<f32>(mix(body, reflected, fresnel) + vec3<f32>(spec), 1.0), clip.z / clip.w);
}
