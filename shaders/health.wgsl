// Stage `health` (twin: Summary::of in src/sim/health/mod.rs): after every step one
// workgroup reduces every particle to the few numbers the health check needs, into the
// step's slot of the health log, so a check reads back 40 bytes a step, not the state.
// Finiteness is tested on the bits: WGSL may assume floats are finite.

@group(0) @binding(0) var<uniform> sim: Sim;
@group(0) @binding(1) var<uniform> step: Step;
@group(0) @binding(2) var<storage, read> pos: array<vec4<f32>>;
@group(0) @binding(3) var<storage, read> vel: array<vec4<f32>>;
@group(0) @binding(4) var<storage, read> id: array<u32>;
@group(0) @binding(5) var<storage, read> density: array<f32>;
// Per slot, WORDS words: non_finite, first_non_finite, outside, first_outside, fastest,
// bits of max |v|², bits of Σ |v|², particles at the v_max cap (|v| ≥ 0.999 v_max:
// AT_CAP in src/sim/health/rules.rs), bits of −Σ g·(x − c), bits of Σ e(ρ).
@group(0) @binding(6) var<storage, read_write> health_log: array<u32>;

const WORDS: u32 = 10u;

var<workgroup> w_nf: array<u32, WG>;
var<workgroup> w_nf_id: array<u32, WG>;
var<workgroup> w_out: array<u32, WG>;
var<workgroup> w_out_id: array<u32, WG>;
var<workgroup> w_v2: array<f32, WG>;
var<workgroup> w_fast: array<u32, WG>;
var<workgroup> w_ke: array<f32, WG>;
var<workgroup> w_cap: array<u32, WG>;
var<workgroup> w_pe: array<f32, WG>;
var<workgroup> w_u: array<f32, WG>;

// e(ρ) = ∫ from ρ0 to ρ of p/ρ'² dρ', J/kg (twin: eos_energy in
// src/sim/health/energy.rs), in x = ρ/ρ0.
fn eos_energy(rho: f32) -> f32 {
    if !(rho > 0.0) || (sim.clamp_negative != 0u && rho < sim.rest_density) {
        return 0.0;
    }
    let x = rho / sim.rest_density;
    if TAIT == 0u {
        return sim.eos_k * (log(x) + 1.0 / x - 1.0);
    }
    let g1 = sim.eos_gamma - 1.0;
    return sim.eos_k / sim.rest_density * ((pow(x, g1) - 1.0) / g1 + 1.0 / x - 1.0);
}

fn finite3(v: vec3<f32>) -> bool {
    let e = bitcast<vec3<u32>>(v) & vec3<u32>(0x7f800000u);
    return all(e != vec3<u32>(0x7f800000u));
}

@compute @workgroup_size(WG)
fn main(@builtin(local_invocation_index) l: u32) {
    var nf = 0u;
    var nf_id = 0xffffffffu;
    var out = 0u;
    var out_id = 0xffffffffu;
    var v2max = 0.0;
    var fast = 0xffffffffu;
    var ke = 0.0;
    var cap = 0u;
    var pe = 0.0;
    var u = 0.0;
    let g = step.gravity.xyz;
    // Negative when there is no cap.
    let cap_v = 0.999 * sim.v_max;
    for (var i = l; i < sim.n; i += WG) {
        let x = pos[i].xyz;
        let v = vel[i].xyz;
        let k = id[i];
        if !(finite3(x) && finite3(v)) {
            nf += 1u;
            nf_id = min(nf_id, k);
            continue;
        }
        pe -= dot(g, x - sim.box_centre.xyz);
        u += eos_energy(density[i]);
        if sdf(sim, x) > 0.0 {
            out += 1u;
            out_id = min(out_id, k);
        }
        let v2 = dot(v, v);
        if v2 > v2max || (v2 == v2max && k < fast) {
            v2max = v2;
            fast = k;
        }
        ke += v2;
        if sim.v_max >= 0.0 && v2 >= cap_v * cap_v {
            cap += 1u;
        }
    }
    w_nf[l] = nf;
    w_nf_id[l] = nf_id;
    w_out[l] = out;
    w_out_id[l] = out_id;
    w_v2[l] = v2max;
    w_fast[l] = fast;
    w_ke[l] = ke;
    w_cap[l] = cap;
    w_pe[l] = pe;
    w_u[l] = u;
    for (var half = WG / 2u; half > 0u; half /= 2u) {
        workgroupBarrier();
        if l < half {
            let o = l + half;
            w_nf[l] += w_nf[o];
            w_nf_id[l] = min(w_nf_id[l], w_nf_id[o]);
            w_out[l] += w_out[o];
            w_out_id[l] = min(w_out_id[l], w_out_id[o]);
            if w_v2[o] > w_v2[l] || (w_v2[o] == w_v2[l] && w_fast[o] < w_fast[l]) {
                w_v2[l] = w_v2[o];
                w_fast[l] = w_fast[o];
            }
            w_ke[l] += w_ke[o];
            w_cap[l] += w_cap[o];
            w_pe[l] += w_pe[o];
            w_u[l] += w_u[o];
        }
    }
    if l == 0u {
        let b = step.slot * WORDS;
        health_log[b] = w_nf[0];
        health_log[b + 1u] = w_nf_id[0];
        health_log[b + 2u] = w_out[0];
        health_log[b + 3u] = w_out_id[0];
        health_log[b + 4u] = w_fast[0];
        health_log[b + 5u] = bitcast<u32>(w_v2[0]);
        health_log[b + 6u] = bitcast<u32>(w_ke[0]);
        health_log[b + 7u] = w_cap[0];
        health_log[b + 8u] = bitcast<u32>(w_pe[0]);
        health_log[b + 9u] = bitcast<u32>(w_u[0]);
    }
}
