// The particles view's spheres, in compute (src/view/render/impostors.rs; CPU twins in
// src/view/render/footprint.rs), one thread per particle over the pixels its sphere's
// camera-facing square covers: `impostor_depth` keeps each pixel's nearest view
// distance by atomicMax of its inverted bits (0 = no particle), then `impostor_owner`
// writes the index of the particle whose distance that is (of equal ones, any). The
// resolve pass (impostors.wgsl) shades each pixel from its owner.

@group(1) @binding(0) var<storage, read> pos: array<vec4<f32>>;
@group(2) @binding(0) var<uniform> u: Impostor;
@group(2) @binding(1) var<storage, read_write> dist_bits: array<atomic<u32>>;
@group(2) @binding(2) var<storage, read_write> owner: array<u32>;
// The covered pixels' bounds for the resolve's quad: !min x, !min y, max x, max y (so
// that zeros mean none), reduced per workgroup first.
@group(2) @binding(3) var<storage, read_write> bounds: array<atomic<u32>, 4>;
var<workgroup> group_bounds: array<atomic<u32>, 4>;

// Step 0 keeps the nearest distance (and the workgroup's bounds), step 1 writes the
// owner where it is this one's.
fn walk(i: u32, step: u32) {
    let r = g.ramp.w;
    let c = view_centre(pos[i].xyz);
    let size = vec2<i32>(u.screen.xy);
    let f = footprint(c, r, r, vec2<f32>(size));
    if !f.seen {
        return;
    }
    let lo = span_lo(f, 1.0);
    let hi = span_hi(f, 1.0, size);
    if step == 0u && all(lo <= hi) {
        atomicMax(&group_bounds[0], ~u32(lo.x));
        atomicMax(&group_bounds[1], ~u32(lo.y));
        atomicMax(&group_bounds[2], u32(hi.x));
        atomicMax(&group_bounds[3], u32(hi.y));
    }
    for (var y = lo.y; y <= hi.y; y++) {
        for (var x = lo.x; x <= hi.x; x++) {
            let uv = disc_uv(f, vec2<i32>(x, y), 1.0);
            if dot(uv, uv) <= 1.0 {
                let d = sphere_distance(c, r, uv);
                let k = u32(y * size.x + x);
                if d <= 0.0 {
                    continue;
                }
                if step == 0u {
                    atomicMax(&dist_bits[k], ~bitcast<u32>(d));
                } else if atomicLoad(&dist_bits[k]) == ~bitcast<u32>(d) {
                    owner[k] = i;
                }
            }
        }
    }
}

@compute @workgroup_size(256)
fn impostor_depth(@builtin(workgroup_id) wid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>,
                  @builtin(local_invocation_index) lid: u32) {
    let i = splat_particle(wid, nwg, lid);
    if i < u.screen.z {
        walk(i, 0u);
    }
    workgroupBarrier();
    if lid < 4u {
        let b = atomicLoad(&group_bounds[lid]);
        if b != 0u {
            atomicMax(&bounds[lid], b);
        }
    }
}

@compute @workgroup_size(256)
fn impostor_owner(@builtin(workgroup_id) wid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>,
                  @builtin(local_invocation_index) lid: u32) {
    let i = splat_particle(wid, nwg, lid);
    if i < u.screen.z {
        walk(i, 1u);
    }
}
