// The walls' share of a particle's density and their pressure force (src/sim/wall.rs,
// docs/model.md, walls): the nearest plane's Φ(d) or the sharp box's inclusion–exclusion
// over its face planes, Σ Φ(d_k) − Σ Φ₂(d_k, d_l) + Φ₃, whichever is larger. The
// including stage binds `wall_table`: (Φ, Γ) at WALL_N + 1 distances, then the edge
// table on (EDGE_N + 1)², then (3D) the corner table on (CORNER_N + 1)³.

const EDGE_AT: u32 = WALL_N + 1u;
const CORNER_AT: u32 = EDGE_AT + (EDGE_N + 1u) * (EDGE_N + 1u);

// (Φ, Γ)(d) of one wall.
fn wall_plane(d: f32) -> vec2<f32> {
    let s = wall_slot(sim, d);
    if s.x < 0.0 {
        return vec2<f32>(0.0);
    }
    let k = u32(s.x);
    return mix(wall_table[k], wall_table[k + 1u], s.y);
}

// Interval and fraction of d among n intervals over [0, support]; x < 0 beyond it.
fn wall_slot_n(d: f32, n: u32) -> vec2<f32> {
    let u = max(d, 0.0) / sim.support * f32(n);
    if u >= f32(n) {
        return vec2<f32>(-1.0, 0.0);
    }
    let i = floor(u);
    return vec2<f32>(i, u - i);
}

// (Φ₂, Γ₂)(a, b), Γ₂ along the first wall's normal.
fn wall_edge(a: f32, b: f32) -> vec2<f32> {
    let s = wall_slot_n(a, EDGE_N);
    let t = wall_slot_n(b, EDGE_N);
    if s.x < 0.0 || t.x < 0.0 {
        return vec2<f32>(0.0);
    }
    let e = EDGE_N + 1u;
    let at = EDGE_AT + u32(s.x) * e + u32(t.x);
    let lo = mix(wall_table[at], wall_table[at + 1u], t.y);
    let hi = mix(wall_table[at + e], wall_table[at + e + 1u], t.y);
    return mix(lo, hi, s.y);
}

// (Φ₃, Γ₃)(a, b, c), Γ₃ along the first wall's normal.
fn wall_corner(a: f32, b: f32, c: f32) -> vec2<f32> {
    let s = wall_slot_n(a, CORNER_N);
    let t = wall_slot_n(b, CORNER_N);
    let u = wall_slot_n(c, CORNER_N);
    if s.x < 0.0 || t.x < 0.0 || u.x < 0.0 {
        return vec2<f32>(0.0);
    }
    let n = CORNER_N + 1u;
    var plane: array<vec2<f32>, 2>;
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
        g.x -= e.y;
        g.y -= wall_edge(d.y, d.x).y;
    }
    if DIM == 3u {
        if on.x && on.z {
            let e = wall_edge(d.x, d.z);
            phi -= e.x;
            g.x -= e.y;
            g.z -= wall_edge(d.z, d.x).y;
        }
        if on.y && on.z {
            let e = wall_edge(d.y, d.z);
            phi -= e.x;
            g.y -= e.y;
            g.z -= wall_edge(d.z, d.y).y;
        }
        if all(on) {
            let c = wall_corner(d.x, d.y, d.z);
            phi += c.x;
            g.x += c.y;
            g.y += wall_corner(d.y, d.x, d.z).y;
            g.z += wall_corner(d.z, d.x, d.y).y;
        }
    }
    if phi > plane.x {
        return vec4<f32>(phi, select(g, -g, rel < vec3<f32>(0.0)));
    }
    return vec4<f32>(plane.x, box_normal(sim, xi) * plane.y);
}
