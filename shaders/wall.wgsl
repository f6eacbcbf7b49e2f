// The walls' share of a particle's density and their pressure force (src/sim/wall.rs,
// docs/model.md, walls): the nearest plane's Φ(d) or the sharp box's inclusion–exclusion
// over its face planes, Σ Φ(d_k) − Σ Φ₂(d_k, d_l) + Φ₃, whichever is larger. The
// including stage binds `wall_table` (WallTable::gpu_f32): (Φ, Γ, 0, 0) at WALL_N + 1
// distances, then the edges' (Φ₂(a, b), Γ₂(a, b), Γ₂(b, a), 0) on (EDGE_N + 1)², then
// (3D) the corners' (Φ₃, Γ₃ along each of the three normals) on (CORNER_N + 1)³, so
// that a lookup loads one vec4 per corner of its cell (a load at a per-lane index is a
// loop over the lanes on llvmpipe, docs/gpu.md).

const EDGE_AT: u32 = WALL_N + 1u;
const CORNER_AT: u32 = EDGE_AT + (EDGE_N + 1u) * (EDGE_N + 1u);

// Where distance d falls among n intervals over [0, support]: (interval, fraction),
// interval −1 at or beyond the support (WallTable::slot).
fn wall_slot_n(d: f32, n: u32) -> vec2<f32> {
    let u = max(d, 0.0) / sim.support * f32(n);
    if u >= f32(n) {
        return vec2<f32>(-1.0, 0.0);
    }
    let i = floor(u);
    return vec2<f32>(i, u - i);
}

// (Φ, Γ)(d) of one wall.
fn wall_plane(d: f32) -> vec2<f32> {
    let s = wall_slot_n(d, WALL_N);
    if s.x < 0.0 {
        return vec2<f32>(0.0);
    }
    let k = u32(s.x);
    return mix(wall_table[k].xy, wall_table[k + 1u].xy, s.y);
}

// (Φ₂(a, b), Γ₂(a, b), Γ₂(b, a)): Γ₂ along the first argument's wall normal.
fn wall_edge(a: f32, b: f32) -> vec3<f32> {
    let s = wall_slot_n(a, EDGE_N);
    let t = wall_slot_n(b, EDGE_N);
    if s.x < 0.0 || t.x < 0.0 {
        return vec3<f32>(0.0);
    }
    let e = EDGE_N + 1u;
    let at = EDGE_AT + u32(s.x) * e + u32(t.x);
    let lo = mix(wall_table[at], wall_table[at + 1u], t.y);
    let hi = mix(wall_table[at + e], wall_table[at + e + 1u], t.y);
    return mix(lo, hi, s.y).xyz;
}

// (Φ₃(a, b, c), Γ₃ along a's, b's and c's wall normals).
fn wall_corner(a: f32, b: f32, c: f32) -> vec4<f32> {
    let s = wall_slot_n(a, CORNER_N);
    let t = wall_slot_n(b, CORNER_N);
    let u = wall_slot_n(c, CORNER_N);
    if s.x < 0.0 || t.x < 0.0 || u.x < 0.0 {
        return vec4<f32>(0.0);
    }
    let n = CORNER_N + 1u;
    var plane: array<vec4<f32>, 2>;
    for (var q = 0u; q < 2u; q++) {
        let at = CORNER_AT + ((u32(s.x) + q) * n + u32(t.x)) * n + u32(u.x);
        let lo = mix(wall_table[at], wall_table[at + 1u], u.y);
        let hi = mix(wall_table[at + n], wall_table[at + n + 1u], u.y);
        plane[q] = mix(lo, hi, t.y);
    }
    return mix(plane[0], plane[1], s.y);
}

// (Φ, Γ⃗): the walls' density share per unit rest density at xi and the vector that
// −c (p/ρ²) ρ0 scales into the wall pressure acceleration.
fn wall_share(xi: vec3<f32>) -> vec4<f32> {
    let near = -sdf(sim, xi);
    if near >= sim.support {
        return vec4<f32>(0.0);
    }
    let plane = wall_plane(near);
    let rel = xi - sim.box_centre.xyz;
    let half = sim.box_inner.xyz + vec3<f32>(sim.box_centre.w);
    var d = vec3<f32>(sim.support);
    for (var k = 0u; k < DIM; k++) {
        d[k] = half[k] - abs(rel[k]);
    }
    let on = d < vec3<f32>(sim.support);
    var phi = 0.0;
    var g = vec3<f32>(0.0);
    for (var k = 0u; k < DIM; k++) {
        if on[k] {
            let w = wall_plane(d[k]);
            phi += w.x;
            g[k] += w.y;
        }
    }
    if on.x && on.y {
        let e = wall_edge(d.x, d.y);
        phi -= e.x;
        g -= vec3<f32>(e.y, e.z, 0.0);
    }
    if DIM == 3u {
        if on.x && on.z {
            let e = wall_edge(d.x, d.z);
            phi -= e.x;
            g -= vec3<f32>(e.y, 0.0, e.z);
        }
        if on.y && on.z {
            let e = wall_edge(d.y, d.z);
            phi -= e.x;
            g -= vec3<f32>(0.0, e.y, e.z);
        }
        if all(on) {
            let c = wall_corner(d.x, d.y, d.z);
            phi += c.x;
            g += c.yzw;
        }
    }
    if phi > plane.x {
        return vec4<f32>(phi, select(g, -g, rel < vec3<f32>(0.0)));
    }
    return vec4<f32>(plane.x, box_normal(sim, xi) * plane.y);
}
