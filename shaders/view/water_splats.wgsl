// The water view's particle splats (src/view/render/water/mod.rs; CPU twins in
// src/view/render/water/splats.rs), one thread per
// particle, in compute: each sphere's nearest view distance (-z) per pixel by atomicMax
// of its inverted bits (positive floats order as their bits; 0 = no fluid), and soft
// Gaussian discs whose weights add up, in fixed point, to the fluid's thickness on a
// grid of half the picture's resolution. On a software rasteriser a small quad's setup
// and a depth-writing fragment cost more than this loop (docs/benchmarks.md).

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

// A camera-facing square of half-size `r` about a view-space centre, `front` towards the
// eye, in pixels of the picture: its centre and half-size. The square is parallel to the
// screen, so its projection is a square too (perspective or orthographic).
struct Footprint {
    centre: vec2<f32>,
    half: f32,
    // The square is in front of the camera, within the depth range.
    seen: bool,
}

fn footprint(c: vec3<f32>, r: f32, front: f32) -> Footprint {
    let q = g.proj * vec4<f32>(c.xy, c.z + front, 1.0);
    let e = g.proj * vec4<f32>(c.x + r, c.y, c.z + front, 1.0);
    let size = w.screen.xy;
    let px = vec2<f32>(0.5 * (q.x / q.w + 1.0) * size.x, 0.5 * (1.0 - q.y / q.w) * size.y);
    let half = (0.5 * (e.x / e.w + 1.0) * size.x) - px.x;
    let z = q.z / q.w;
    return Footprint(px, half, q.w > 0.0 && z >= 0.0 && z <= 1.0 && half > 0.0);
}

fn view_centre(i: u32) -> vec3<f32> {
    return (g.view * (g.model * vec4<f32>(pos[i].xyz, 1.0))).xyz;
}

@compute @workgroup_size(256)
fn depth_splats(@builtin(workgroup_id) wid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>,
                @builtin(local_invocation_index) lid: u32) {
    let i = (wid.x + wid.y * nwg.x) * 256u + lid;
    if i >= w.splat.x {
        return;
    }
    let r = DEPTH_RADII * g.ramp.w;
    let c = view_centre(i);
    let f = footprint(c, r, r);
    if !f.seen {
        return;
    }
    let size = vec2<i32>(w.screen.xy);
    // Pixels whose centres lie within the square, as the rasteriser covers them.
    let lo = max(vec2<i32>(ceil((f.centre - f.half) - 0.5)), vec2<i32>(0));
    let hi = min(vec2<i32>(floor((f.centre + f.half) - 0.5)), size - 1);
    for (var y = lo.y; y <= hi.y; y++) {
        for (var x = lo.x; x <= hi.x; x++) {
            let uv = vec2<f32>(f32(x) + 0.5 - f.centre.x, f.centre.y - f32(y) - 0.5) / f.half;
            let d2 = dot(uv, uv);
            if d2 <= 1.0 {
                let d = -(c.z + r * sqrt(1.0 - d2));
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
    let i = (wid.x + wid.y * nwg.x) * 256u + lid;
    if i >= w.splat.x {
        return;
    }
    let c = view_centre(i);
    var f = footprint(c, THICK_RADII * g.ramp.w, 0.0);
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
    let lo = max(vec2<i32>(ceil((f.centre - f.half) / 2.0 - 0.5)), vec2<i32>(0));
    let hi = min(vec2<i32>(floor((f.centre + f.half) / 2.0 - 0.5)), size - 1);
    for (var y = lo.y; y <= hi.y; y++) {
        for (var x = lo.x; x <= hi.x; x++) {
            let uv = vec2<f32>(2.0 * f32(x) + 1.0 - f.centre.x, f.centre.y - 2.0 * f32(y) - 1.0) / f.half;
            let d2 = dot(uv, uv);
            if d2 <= 1.0 {
                atomicAdd(&thick_sum[u32(y * size.x + x)], u32(peak * exp(-4.5 * d2) * THICK_UNIT + 0.5));
            }
        }
    }
}
