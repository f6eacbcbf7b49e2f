// The water view's particle splats (src/view/render/water/mod.rs; CPU twins in
// src/view/render/footprint.rs), one thread per particle, in compute: each sphere's
// nearest view distance (-z) per pixel by atomicMax of its inverted bits (positive
// floats order as their bits; 0 = no fluid), and soft Gaussian discs whose weights add
// up, in fixed point, to the fluid's thickness on a grid of half the picture's
// resolution. On a software rasteriser a small quad's setup and a depth-writing fragment
// cost more than this loop (docs/benchmarks.md).

@group(1) @binding(0) var<storage, read> pos: array<vec4<f32>>;
@group(2) @binding(0) var<uniform> w: Water;
@group(2) @binding(1) var<storage, read_write> dist_bits: array<atomic<u32>>;
@group(2) @binding(2) var<storage, read_write> thick_sum: array<atomic<u32>>;

// Depth spheres of 1.5 radii: discs of 1.42 radii (√2) close a lattice's gaps, which a
// 2D scene has nothing behind to fill.
const DEPTH_RADII: f32 = 1.5;
// Thickness discs reach three radii with a Gaussian of one radius (σ = 1/3 of the disc,
// cut at 3σ), wide enough that a lattice's sum is even to about 1 %.
const THICK_RADII: f32 = 3.0;

@compute @workgroup_size(256)
fn depth_splats(@builtin(workgroup_id) wid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>,
                @builtin(local_invocation_index) lid: u32) {
    let i = splat_particle(wid, nwg, lid);
    if i >= w.splat.x {
        return;
    }
    let r = DEPTH_RADII * g.ramp.w;
    let c = view_centre(pos[i].xyz);
    let f = footprint(c, r, r, w.screen.xy);
    if !f.seen {
        return;
    }
    let size = vec2<i32>(w.screen.xy);
    let lo = span_lo(f, 1.0);
    let hi = span_hi(f, 1.0, size);
    for (var y = lo.y; y <= hi.y; y++) {
        for (var x = lo.x; x <= hi.x; x++) {
            let uv = disc_uv(f, vec2<i32>(x, y), 1.0);
            if dot(uv, uv) <= 1.0 {
                let d = sphere_distance(c, r, uv);
                if d > 0.0 {
                    atomicMax(&dist_bits[u32(y * size.x + x)], ~bitcast<u32>(d));
                }
            }
        }
    }
}

@compute @workgroup_size(256)
fn thickness_splats(@builtin(workgroup_id) wid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>,
                    @builtin(local_invocation_index) lid: u32) {
    let i = splat_particle(wid, nwg, lid);
    if i >= w.splat.x {
        return;
    }
    let c = view_centre(pos[i].xyz);
    var f = footprint(c, THICK_RADII * g.ramp.w, 0.0, w.screen.xy);
    if !f.seen {
        return;
    }
    // A Gaussian narrower than the grid's pixel would alias (a lattice's sum turns
    // bumpy): σ is at least one grid pixel, its peak lowered to keep its integral.
    let sigma = max(f.half / THICK_RADII, 2.0);
    let peak = pow(f.half / (THICK_RADII * sigma), 2.0);
    f.half = THICK_RADII * sigma;
    // The grid's pixel (x, y) is centred on the picture's (2x + 1, 2y + 1).
    let size = vec2<i32>(w.splat.yz);
    let lo = span_lo(f, 2.0);
    let hi = span_hi(f, 2.0, size);
    for (var y = lo.y; y <= hi.y; y++) {
        for (var x = lo.x; x <= hi.x; x++) {
            let uv = disc_uv(f, vec2<i32>(x, y), 2.0);
            let d2 = dot(uv, uv);
            if d2 <= 1.0 {
                atomicAdd(&thick_sum[u32(y * size.x + x)], u32(peak * exp(-4.5 * d2) * THICK_UNIT + 0.5));
            }
        }
    }
}
