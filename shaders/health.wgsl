// Stage `health` (twin: Summary::of in src/sim/health/mod.rs): after every step the
// particles are reduced to the few numbers the health check needs, into the step's slot
// of the health log, so a check reads back 68 bytes a step, not the state. Two
// dispatches: `partial`, one workgroup per CHUNK particles (as the CPU twin's chunks),
// each into its record of `partials`; then `finish`, one workgroup, over the records.
// Finiteness is tested on the bits: WGSL may assume floats are finite.

@group(0) @binding(0) var<uniform> sim: Sim;
@group(0) @binding(1) var<uniform> step: Step;
@group(0) @binding(2) var<storage, read> pos: array<vec4<f32>>;
@group(0) @binding(3) var<storage, read> vel: array<vec4<f32>>;
@group(0) @binding(4) var<storage, read> id: array<u32>;
@group(0) @binding(5) var<storage, read> density: array<f32>;
@group(0) @binding(6) var<storage, read_write> partials: array<HealthRecord>;
// Per slot, one HealthRecord: non_finite, first_non_finite, outside, first_outside, fastest,
// max |v|², Σ |v|², particles at the v_max cap (|v| ≥ 0.999 v_max: AT_CAP in
// src/sim/health/rules.rs), −Σ g·(x − c), Σ e(ρ).
@group(0) @binding(7) var<storage, read_write> health_log: array<HealthRecord>;
// DFSPH: the clock and the step's solves, copied into the step's record.
@group(0) @binding(8) var<storage, read> control: Control;

// Particles per `partial` workgroup (CHUNK in src/sim/health/mod.rs).
const CHUNK: u32 = 4096u;

// Chunks of particles, one at least (so an empty fluid still has a record).
fn chunks() -> u32 {
    return max((sim.n + CHUNK - 1u) / CHUNK, 1u);
}

struct HealthRecord {
    nf: u32,
    nf_id: u32,
    out: u32,
    out_id: u32,
    fast: u32,
    v2: f32,
    ke: f32,
    cap: u32,
    pe: f32,
    u: f32,
    // DFSPH (zeros otherwise; `finish` only): the clock after the step and its solves.
    time_hi: f32,
    time_lo: f32,
    dt: f32,
    div_iterations: u32,
    dens_iterations: u32,
    dens_error: f32,
    capped: u32,
}

var<workgroup> w: array<HealthRecord, WG>;

fn empty() -> HealthRecord {
    return HealthRecord(0u, 0xffffffffu, 0u, 0xffffffffu, 0xffffffffu, 0.0, 0.0, 0u, 0.0, 0.0, 0.0, 0.0, 0.0, 0u, 0u,
                        0.0, 0u);
}

// a then b: sums add, ids take the lowest, the fastest the lower id on a tie.
fn merge(a: HealthRecord, b: HealthRecord) -> HealthRecord {
    var r = a;
    r.nf = a.nf + b.nf;
    r.nf_id = min(a.nf_id, b.nf_id);
    r.out = a.out + b.out;
    r.out_id = min(a.out_id, b.out_id);
    if b.v2 > a.v2 || (b.v2 == a.v2 && b.fast < a.fast) {
        r.v2 = b.v2;
        r.fast = b.fast;
    }
    r.ke = a.ke + b.ke;
    r.cap = a.cap + b.cap;
    r.pe = a.pe + b.pe;
    r.u = a.u + b.u;
    return r;
}

// Reduces the workgroup's records into w[0].
fn reduce(l: u32, mine: HealthRecord) {
    w[l] = mine;
    for (var half = WG / 2u; half > 0u; half /= 2u) {
        workgroupBarrier();
        if l < half {
            w[l] = merge(w[l], w[l + half]);
        }
    }
    workgroupBarrier();
}

fn finite3(v: vec3<f32>) -> bool {
    let e = bitcast<vec3<u32>>(v) & vec3<u32>(0x7f800000u);
    return all(e != vec3<u32>(0x7f800000u));
}

// e(ρ) = ∫ from ρ0 to ρ of p/ρ'² dρ', J/kg (twin: EosEnergy in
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

@compute @workgroup_size(WG)
fn partial(@builtin(workgroup_id) wid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>,
           @builtin(local_invocation_index) l: u32) {
    let g = flat_group(wid, nwg);
    // The split over y may leave workgroups past the last chunk.
    if g >= chunks() {
        return;
    }
    let end = min(sim.n, (g + 1u) * CHUNK);
    var r = empty();
    let gravity = step.gravity.xyz;
    // Negative when there is no cap.
    let cap_v = 0.999 * sim.v_max;
    for (var i = g * CHUNK + l; i < end; i += WG) {
        let x = pos[i].xyz;
        let v = vel[i].xyz;
        let k = id[i];
        if !(finite3(x) && finite3(v)) {
            r.nf += 1u;
            r.nf_id = min(r.nf_id, k);
            continue;
        }
        r.pe -= dot(gravity, x - sim.box_centre.xyz);
        r.u += eos_energy(density[i]);
        if sdf(sim, x) > 0.0 {
            r.out += 1u;
            r.out_id = min(r.out_id, k);
        }
        let v2 = dot(v, v);
        if v2 > r.v2 || (v2 == r.v2 && k < r.fast) {
            r.v2 = v2;
            r.fast = k;
        }
        r.ke += v2;
        if sim.v_max >= 0.0 && v2 >= cap_v * cap_v {
            r.cap += 1u;
        }
    }
    reduce(l, r);
    if l == 0u {
        partials[g] = w[0];
    }
}

@compute @workgroup_size(WG)
fn finish(@builtin(local_invocation_index) l: u32) {
    var r = empty();
    for (var j = l; j < chunks(); j += WG) {
        r = merge(r, partials[j]);
    }
    reduce(l, r);
    if l == 0u {
        var r = w[0];
        if DFSPH != 0u {
            r.time_hi = control.time_hi;
            r.time_lo = control.time_lo;
            r.dt = control.dt_last;
            r.div_iterations = control.div_iterations;
            r.dens_iterations = control.dens_iterations;
            r.dens_error = control.dens_error;
            r.capped = control.capped;
        }
        health_log[step.slot] = r;
    }
}
