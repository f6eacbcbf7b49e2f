// The rounded box (src/sim/container.rs): sdf, normal, and the exact exit point of a
// segment as the largest exit parameter over the convex pieces (slabs, corner
// spheres or circles, edge cylinders). Intervals are vec3(lo, hi, valid).

fn box_q(sim: Sim, p: vec3<f32>) -> vec3<f32> {
    return abs(p - sim.box_centre.xyz) - sim.box_inner.xyz;
}

fn sdf(sim: Sim, p: vec3<f32>) -> f32 {
    let q = box_q(sim, p);
    var outside = 0.0;
    var max_q = -BIG;
    for (var k = 0u; k < DIM; k++) {
        let qp = max(q[k], 0.0);
        outside += qp * qp;
        max_q = max(max_q, q[k]);
    }
    return sqrt(outside) + min(max_q, 0.0) - sim.box_centre.w;
}

fn box_normal(sim: Sim, p: vec3<f32>) -> vec3<f32> {
    let q = box_q(sim, p);
    let rel = p - sim.box_centre.xyz;
    var sgn = vec3<f32>(1.0);
    var g = vec3<f32>(0.0);
    var len2 = 0.0;
    for (var k = 0u; k < DIM; k++) {
        if rel[k] < 0.0 {
            sgn[k] = -1.0;
        }
        g[k] = max(q[k], 0.0) * sgn[k];
        len2 += g[k] * g[k];
    }
    if len2 > 0.0 {
        return g * (1.0 / sqrt(len2));
    }
    var best = 0u;
    for (var k = 0u; k < DIM; k++) {
        if q[k] > q[best] {
            best = k;
        }
    }
    var n = vec3<f32>(0.0);
    n[best] = sgn[best];
    return n;
}

// Where a + t d lies in the centred box |x_k| ≤ ext_k over the axes in `mask`.
fn box_interval(a: vec3<f32>, d: vec3<f32>, ext: vec3<f32>, mask: vec3<bool>) -> vec3<f32> {
    var lo = -BIG;
    var hi = BIG;
    for (var k = 0u; k < DIM; k++) {
        if !mask[k] {
            continue;
        }
        if d[k] == 0.0 {
            if abs(a[k]) > ext[k] {
                return vec3<f32>(0.0);
            }
            continue;
        }
        let t1 = (-ext[k] - a[k]) / d[k];
        let t2 = (ext[k] - a[k]) / d[k];
        lo = max(lo, min(t1, t2));
        hi = min(hi, max(t1, t2));
    }
    return vec3<f32>(lo, hi, select(0.0, 1.0, lo <= hi));
}

// Where |m + t u| ≤ r; unused components of m and u are zero.
fn round_interval(m: vec3<f32>, u: vec3<f32>, r: f32) -> vec3<f32> {
    let qa = dot(u, u);
    if qa == 0.0 {
        return vec3<f32>(-BIG, BIG, select(0.0, 1.0, dot(m, m) <= r * r));
    }
    // The roots of |u|² t² + 2 (m·u) t + |m|² − r² = 0 about the line's point nearest
    // the centre, m + tc u with tc = −m·u/|u|²: tc ± sqrt((r² − |f|²)/|u|²), f = m + tc u.
    // In f32 the textbook discriminant (m·u)² − |u|² (|m|² − r²) cancels |m|² against
    // (m·u)²/|u|² and loses r² when |m| ≫ r (a far from a small corner radius).
    let tc = -dot(m, u) / qa;
    let f = m + u * tc;
    let h = r * r - dot(f, f);
    if h < 0.0 {
        return vec3<f32>(0.0);
    }
    let s = sqrt(h / qa);
    return vec3<f32>(tc - s, tc + s, 1.0);
}

fn intersect_intervals(x: vec3<f32>, y: vec3<f32>) -> vec3<f32> {
    if x.z == 0.0 || y.z == 0.0 {
        return vec3<f32>(0.0);
    }
    let lo = max(x.x, y.x);
    let hi = min(x.y, y.y);
    return vec3<f32>(lo, hi, select(0.0, 1.0, lo <= hi));
}

// Largest exit parameter so far: (best, found).
var<private> exit_best: vec2<f32>;

fn take(iv: vec3<f32>) {
    if iv.z != 0.0 && iv.x <= iv.y {
        exit_best = vec2<f32>(select(iv.y, max(exit_best.x, iv.y), exit_best.y != 0.0), 1.0);
    }
}

fn exit_parameter(sim: Sim, a0: vec3<f32>, d: vec3<f32>) -> vec2<f32> {
    exit_best = vec2<f32>(0.0);
    let a = a0 - sim.box_centre.xyz;
    let e = sim.box_inner.xyz;
    let r = sim.box_centre.w;
    for (var k = 0u; k < DIM; k++) {
        var ext = e;
        ext[k] = e[k] + r;
        take(box_interval(a, d, ext, vec3<bool>(true)));
    }
    for (var corner = 0u; corner < (1u << DIM); corner++) {
        var s = vec3<f32>(0.0);
        for (var k = 0u; k < DIM; k++) {
            s[k] = select(-e[k], e[k], ((corner >> k) & 1u) == 1u);
        }
        take(round_interval(a - s, d, r));
    }
    if DIM == 3u {
        for (var k = 0u; k < 3u; k++) {
            let i = (k + 1u) % 3u;
            let j = (k + 2u) % 3u;
            for (var corner = 0u; corner < 4u; corner++) {
                let si = select(-e[i], e[i], (corner & 1u) == 1u);
                let sj = select(-e[j], e[j], (corner & 2u) == 2u);
                let disc = round_interval(vec3<f32>(a[i] - si, a[j] - sj, 0.0),
                                          vec3<f32>(d[i], d[j], 0.0), r);
                var only_k = vec3<bool>(false);
                only_k[k] = true;
                take(intersect_intervals(disc, box_interval(a, d, e, only_k)));
            }
        }
    }
    return exit_best;
}

// The contact of segment a → b with the wall: (point, found) and its normal.
struct Contact {
    point: vec3<f32>,
    normal: vec3<f32>,
    hit: bool,
}

fn intersect(sim: Sim, a: vec3<f32>, b: vec3<f32>) -> Contact {
    var c: Contact;
    let sb = sdf(sim, b);
    if sb <= 0.0 {
        c.hit = false;
        return c;
    }
    let d = b - a;
    let t = exit_parameter(sim, a, d);
    if t.y != 0.0 {
        c.point = a + d * min(max(t.x, 0.0), 1.0);
    } else {
        c.point = b - box_normal(sim, b) * sb;
    }
    c.normal = box_normal(sim, c.point);
    c.hit = true;
    return c;
}

fn respond(sim: Sim, v: vec3<f32>, n: vec3<f32>) -> vec3<f32> {
    let vn = dot(v, n);
    if vn <= 0.0 {
        return v;
    }
    return v - n * (vn * (1.0 + sim.wall_factor));
}

// The move a → a + v dt with the wall, as RoundedBox::advance: after a contact the
// particle is put back just inside (pushback box_inner.w) and the wall responds.
struct Moved {
    pos: vec3<f32>,
    vel: vec3<f32>,
}

// A new velocity at x after the terminal-velocity cap and the central force's friction
// (src/sim/cpu/integrate.rs `limit`).
fn limit(sim: Sim, step: Step, x: vec3<f32>, v: vec3<f32>) -> vec3<f32> {
    var nv = v;
    if sim.v_max >= 0.0 {
        let s2 = dot(nv, nv);
        if s2 > sim.v_max * sim.v_max {
            nv = nv * (sim.v_max / sqrt(s2));
        }
    }
    if FRICTION != 0u && step.friction_on != 0u {
        let to = x - step.central.xyz;
        if dot(to, to) <= step.central.w * step.central.w {
            nv = nv * step.friction_keep;
        }
    }
    return nv;
}

fn advance(sim: Sim, a: vec3<f32>, v: vec3<f32>, dt: f32) -> Moved {
    let b = a + v * dt;
    let c = intersect(sim, a, b);
    if c.hit {
        return Moved(c.point - c.normal * sim.box_inner.w, respond(sim, v, c.normal));
    }
    return Moved(b, v);
}
