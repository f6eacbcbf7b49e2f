// Particles as sphere impostors (3D) or discs (2D): one camera-facing quad per particle,
// read in place from the particle buffers (src/gpu/particles.rs); the fragment writes the
// sphere's own depth and shades it (src/view/render/impostors.rs, view/sphere.wgsl).

@group(1) @binding(0) var<storage, read> pos: array<vec4<f32>>;
@group(1) @binding(1) var<storage, read> vel: array<vec4<f32>>;
@group(1) @binding(2) var<storage, read> density: array<f32>;
@group(1) @binding(3) var<storage, read> pressure: array<f32>;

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
fn vs(@builtin(vertex_index) v: u32, @builtin(instance_index) i: u32) -> SphereOut {
    var colour = g.fluid.rgb;
    if u32(g.ramp.z) != 0u {
        colour = ramp(g.modes.x, unit(quantity(i), g.ramp.x, g.ramp.y));
    }
    return sphere_vertex(v, pos[i].xyz, g.ramp.w, colour);
}

@fragment
fn fs(in: SphereOut) -> SphereFrag {
    if dot(in.uv, in.uv) > 1.0 {
        discard;
    }
    return sphere_shade(in);
}
