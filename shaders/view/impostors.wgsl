// Particles as spheres (3D) or discs (2D), read in place from the particle buffers
// (src/gpu/particles.rs): the compute splats (impostor_splats.wgsl) found each pixel's
// nearest particle and the covered pixels' bounds; this pass, one quad over them, shades
// each pixel as its particle's sphere and writes the sphere's own depth
// (src/view/render/impostors.rs, view/sphere.wgsl).

@group(1) @binding(0) var<storage, read> pos: array<vec4<f32>>;
@group(1) @binding(1) var<storage, read> vel: array<vec4<f32>>;
@group(1) @binding(2) var<storage, read> density: array<f32>;
@group(1) @binding(3) var<storage, read> pressure: array<f32>;
@group(2) @binding(0) var<uniform> u: Impostor;
@group(2) @binding(1) var<storage, read> dist_bits: array<u32>;
@group(2) @binding(2) var<storage, read> owner: array<u32>;
// !min x, !min y, max x, max y of the covered pixels (impostor_splats.wgsl).
@group(2) @binding(3) var<storage, read> bounds: array<u32, 4>;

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

// The quad over the covered pixels' bounds (a strip; nothing when none is covered): a
// full-screen pass would cost a software rasteriser its every pixel.
@vertex
fn vs(@builtin(vertex_index) v: u32) -> @builtin(position) vec4<f32> {
    let lo = vec2<f32>(f32(~bounds[0]), f32(~bounds[1]));
    let hi = vec2<f32>(f32(bounds[2]), f32(bounds[3])) + 1.0;
    if any(hi <= lo) {
        return vec4<f32>(0.0, 0.0, 0.0, 1.0);
    }
    let px = select(lo, hi, vec2<bool>((v & 1u) != 0u, (v & 2u) != 0u));
    let size = vec2<f32>(u.screen.xy);
    return vec4<f32>(px.x / size.x * 2.0 - 1.0, 1.0 - px.y / size.y * 2.0, 0.0, 1.0);
}

@fragment
fn fs(@builtin(position) frag: vec4<f32>) -> SphereFrag {
    let p = vec2<i32>(frag.xy);
    let k = u32(p.y) * u.screen.x + u32(p.x);
    if dist_bits[k] == 0u {
        discard;
    }
    let i = owner[k];
    var colour = g.fluid.rgb;
    if u32(g.ramp.z) != 0u {
        colour = ramp(g.modes.x, unit(quantity(i), g.ramp.x, g.ramp.y));
    }
    let r = g.ramp.w;
    let c = view_centre(pos[i].xyz);
    let f = footprint(c, r, r, vec2<f32>(u.screen.xy));
    var s: SphereOut;
    s.clip = frag;
    s.uv = disc_uv(f, p, 1.0);
    s.centre = c;
    s.colour = colour;
    s.radius = r;
    return sphere_shade(s);
}
