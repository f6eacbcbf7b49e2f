// The surface fields (src/surface/field.rs): the colour field c with ∇c and
// Zhu–Bridson's φ with ∇φ, summed over the 3 × 3 (× 3) cells in the CPU's order, and
// the window, refinement and normal rule. The including stage declares `sim`, `surf`,
// `start` and `field_s`, which the spray stage writes per sorted particle: its position
// and its volume m/ρ at the current positions, 0 for a spray particle, which every
// field leaves out (src/surface/spray.rs): one load per candidate. The spray stage's
// flags (`spray_s`) are SPRAY for a spray particle and RIM for one on the fluid's rim.

const SPRAY = 1u;
const RIM = 2u;

struct Surf {
    // x, y: the window [min, max]; z: descent α; w: the iso level.
    window: vec4<f32>,
    // Level curve: xy the grid's lower corner, zw its cell sides.
    grid: vec4<f32>,
    // Template points per particle.
    k: u32,
    steps: u32,
    // 0: colour, 1: Zhu–Bridson.
    field: u32,
    // 0: the thesis's descent, 1: Newton steps to the iso level.
    refine: u32,
    radius: f32,
    zb_radius: f32,
    // Level curve: cells per side.
    res: u32,
    halvings: u32,
    // Spray: the fewest neighbours a particle needs to carry the surface; a droplet's radius.
    spray: u32,
    droplet_radius: f32,
    // The rim: fewer neighbours than this; the cap's cosine; the least lean, squared;
    // the container box's lower and upper faces (xyz: the lean's mirror images).
    rim: u32,
    cap: f32,
    lean2: f32,
    lo: vec4<f32>,
    hi: vec4<f32>,
}

// A particle that carries a marching-spheres template (the carriers stage's list): its
// lean (zero: no cap) and its sorted index.
struct Carrier {
    lean: vec3<f32>,
    index: u32,
}

struct FieldSample {
    value: f32,
    grad: vec3<f32>,
}

// c(q), and ∇c(q) when `grad` (the window test needs no gradient).
fn colour(q: vec3<f32>, grad_too: bool) -> FieldSample {
    let rows = rows_of(sim, q, cell_coords(sim, q));
    var value = 0.0;
    var grad = vec3<f32>(0.0);
    for (var z = rows.lo.z; z <= rows.hi.z; z++) {
        for (var y = rows.lo.y; y <= rows.hi.y; y++) {
            let run = row_range(sim, rows, y, z);
            for (var j = run.x; j < run.y; j++) {
                // A spray particle's volume is 0: its terms are 0.
                let f = field_s[j];
                let d = q - f.xyz;
                let r2 = d.x * d.x + d.y * d.y + d.z * d.z;
                if r2 < sim.support2 {
                    let vol = f.w;
                    let w = sim.support2 - r2;
                    value += vol * (sim.poly6_c * w * w * w);
                    if grad_too {
                        grad += d * (-6.0 * sim.poly6_c * w * w) * vol;
                    }
                }
            }
        }
    }
    return FieldSample(value, grad);
}

// The share of c(q) from the particles of q's own cell: a lower bound of c(q) (every
// term is ≥ 0) from about 1/27 of the candidates, to reject interior points early.
fn colour_own_cell(q: vec3<f32>) -> f32 {
    let c = cell_linear(sim, cell_coords(sim, q));
    var value = 0.0;
    for (var j = start[c]; j < start[c + 1u]; j++) {
        let f = field_s[j];
        let d = q - f.xyz;
        let r2 = d.x * d.x + d.y * d.y + d.z * d.z;
        if r2 < sim.support2 {
            let w = sim.support2 - r2;
            value += f.w * (sim.poly6_c * w * w * w);
        }
    }
    return value;
}

// Weights k(s) = (1 − s²)³; ∇q̄ from the weights' gradients (docs/surface.md), summed
// only when `grad_too`.
fn zhu_bridson(q: vec3<f32>, grad_too: bool) -> FieldSample {
    let rows = rows_of(sim, q, cell_coords(sim, q));
    let inv2 = 1.0 / sim.support2;
    var s = 0.0;
    var sd = vec3<f32>(0.0);
    var gs = vec3<f32>(0.0);
    var m0 = vec3<f32>(0.0);
    var m1 = vec3<f32>(0.0);
    var m2 = vec3<f32>(0.0);
    for (var z = rows.lo.z; z <= rows.hi.z; z++) {
        for (var y = rows.lo.y; y <= rows.hi.y; y++) {
            let run = row_range(sim, rows, y, z);
            for (var j = run.x; j < run.y; j++) {
                let f = field_s[j];
                if f.w <= 0.0 {
                    continue;
                }
                let d = f.xyz - q;
                let t = 1.0 - (d.x * d.x + d.y * d.y + d.z * d.z) * inv2;
                if t > 0.0 {
                    let kk = t * t * t;
                    s += kk;
                    sd += d * kk;
                    if grad_too {
                        let gk = d * (6.0 * t * t * inv2);
                        gs += gk;
                        m0 += d * gk.x;
                        m1 += d * gk.y;
                        m2 += d * gk.z;
                    }
                }
            }
        }
    }
    if s <= 0.0 {
        return FieldSample(sim.support, vec3<f32>(0.0));
    }
    let off = sd / s;
    let dist = length(off);
    if dist <= 0.0 {
        return FieldSample(-surf.zb_radius, vec3<f32>(0.0));
    }
    if !grad_too {
        return FieldSample(dist - surf.zb_radius, vec3<f32>(0.0));
    }
    let u = -off / dist;
    let ou = dot(off, u);
    let g = vec3<f32>(u.x - (dot(m0, u) - gs.x * ou) / s, u.y - (dot(m1, u) - gs.y * ou) / s,
                      u.z - (dot(m2, u) - gs.z * ou) / s);
    return FieldSample(dist - surf.zb_radius, g);
}

fn field(q: vec3<f32>) -> FieldSample {
    if surf.field == 0u {
        return colour(q, true);
    }
    return zhu_bridson(q, true);
}

// The field's value alone: the same bits as field(q).value.
fn field_value(q: vec3<f32>) -> f32 {
    if surf.field == 0u {
        return colour(q, false).value;
    }
    return zhu_bridson(q, false).value;
}

fn accepts(value: f32) -> bool {
    return value >= surf.window.x && value <= surf.window.y;
}

fn newton(target_value: f32, q: vec3<f32>, s: FieldSample) -> vec3<f32> {
    let g2 = dot(s.grad, s.grad);
    if g2 > 0.0 {
        return q - s.grad * ((s.value - target_value) / g2);
    }
    return q;
}

struct Refined {
    q: vec3<f32>,
    s: FieldSample,
}

// `surf.steps` refinement steps, as Rule::refine.
fn refine(q0: vec3<f32>, s0: FieldSample) -> Refined {
    var q = q0;
    var s = s0;
    for (var i = 0u; i < surf.steps; i++) {
        if surf.field == 1u {
            q = newton(0.0, q, s);
        } else if surf.refine == 1u {
            q = newton(surf.window.w, q, s);
        } else {
            var step = s.grad * surf.window.z;
            for (var h = 0u; h <= surf.halvings; h++) {
                let t = field(q - step);
                if t.value >= surf.window.x {
                    q = q - step;
                    s = t;
                    break;
                }
                step = step * 0.5;
            }
            continue;
        }
        s = field(q);
    }
    return Refined(q, s);
}

// The outward unit normal; zero where the gradient vanishes (no surfel there).
fn outward(s: FieldSample) -> vec3<f32> {
    let g = length(s.grad);
    if !(g > 0.0) {
        return vec3<f32>(0.0);
    }
    if surf.field == 0u {
        return -s.grad / g;
    }
    return s.grad / g;
}
