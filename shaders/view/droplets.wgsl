// Spray as droplets (src/view/render/splats.rs): a lit sphere of the droplet's own
// radius (the particle's) at each spray particle (src/surface/spray.rs), in the
// surface's colour, writing its own depth like the particles' impostors (view/sphere.wgsl).
// `Surfel`: shaders/surfel.wgsl.

@group(1) @binding(0) var<storage, read> droplets: array<Surfel>;

@vertex
fn vs(@builtin(vertex_index) v: u32, @builtin(instance_index) i: u32) -> SphereOut {
    let d = droplets[i];
    return sphere_vertex(v, d.pos, d.radius, g.fluid.rgb);
}

@fragment
fn fs(in: SphereOut) -> SphereFrag {
    if dot(in.uv, in.uv) > 1.0 {
        discard;
    }
    return sphere_shade(in);
}
