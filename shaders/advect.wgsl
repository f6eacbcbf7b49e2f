// Stages `time_step`, `predict` and `advect` of the incompressible solver (twin:
// src/sim/cpu/advect.rs): the CFL time step from the largest predicted speed, kept in
// the GPU's clock (control) that every later pass reads, the kick v* = v + dt a, and
// the move with the speed cap, the central force's friction, the exact collision and
// the gap to the faces when the walls are images; then the clock's tick.

@group(0) @binding(0) var<uniform> sim: Sim;
@group(0) @binding(1) var<uniform> step: Step;
@group(0) @binding(2) var<storage, read> xq_s: array<vec4<f32>>;
@group(0) @binding(3) var<storage, read_write> vr_s: array<vec4<f32>>;
@group(0) @binding(4) var<storage, read> accel: array<vec4<f32>>;
// One maximum per workgroup of `time_step`.
@group(0) @binding(5) var<storage, read_write> partial: array<f32>;
@group(0) @binding(6) var<storage, read_write> control: Control;
@group(0) @binding(7) var<storage, read> id_s: array<u32>;
@group(0) @binding(8) var<storage, read_write> pos: array<vec4<f32>>;
@group(0) @binding(9) var<storage, read_write> vel: array<vec4<f32>>;
@group(0) @binding(10) var<storage, read_write> id: array<u32>;

// max |v_i + dt_max a_i|² per workgroup.
@compute @workgroup_size(WG)
fn time_step(@builtin(workgroup_id) wid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>,
             @builtin(local_invocation_index) l: u32) {
    let i = flat_group(wid, nwg) * WG + l;
    var v2 = 0.0;
    if i < sim.n {
        let v = vr_s[i].xyz + accel[i].xyz * sim.dfsph_step.z;
        v2 = dot(v, v);
    }
    reduce(l, v2, true);
    if l == 0u {
        partial[flat_group(wid, nwg)] = red[0];
    }
}

// dt = cfl · spacing / max |v| within [dt_min, dt_max], then shortened to land on the
// step's `until` when it is nearer than a step: the time left split into equal steps.
@compute @workgroup_size(WG)
fn clock(@builtin(local_invocation_index) l: u32) {
    var m = 0.0;
    let groups = (sim.n + WG - 1u) / WG;
    for (var j = l; j < groups; j += WG) {
        m = max(m, partial[j]);
    }
    reduce(l, m, true);
    if l != 0u {
        return;
    }
    let v2 = red[0];
    var dt = sim.dfsph_step.z;
    if v2 > 0.0 {
        dt = clamp(sim.dfsph_step.x / sqrt(v2), sim.dfsph_step.y, sim.dfsph_step.z);
    }
    control.land = 0u;
    if step.until_hi >= 0.0 {
        let left = (step.until_hi - control.time_hi) + (step.until_lo - control.time_lo);
        if left > 0.0 {
            // A rounding's worth over a whole number of steps is not one more step.
            let steps = max(ceil(left / dt * (1.0 - 1e-6)), 1.0);
            dt = left / steps;
            control.land = u32(steps == 1.0);
        }
    }
    control.dt = dt;
}

@compute @workgroup_size(WG)
fn predict(@builtin(workgroup_id) wid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>,
           @builtin(local_invocation_index) l: u32) {
    let i = flat_group(wid, nwg) * WG + l;
    if i >= sim.n {
        return;
    }
    let vr = vr_s[i];
    vr_s[i] = vec4<f32>(vr.xyz + accel[i].xyz * control.dt, vr.w);
}

// Writes back into the primary buffers, which so stay in this step's cell order.
@compute @workgroup_size(WG)
fn advect(@builtin(workgroup_id) wid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>,
          @builtin(local_invocation_index) l: u32) {
    let i = flat_group(wid, nwg) * WG + l;
    if i >= sim.n {
        return;
    }
    let x = xq_s[i].xyz;
    // The friction is per step of the scene's dt (sim/cpu/integrate.rs `Friction::over`).
    var this_step = step;
    this_step.friction_keep = pow(step.friction_keep, control.dt / sim.dt);
    let m = advance(sim, x, limit(sim, this_step, x, vr_s[i].xyz), control.dt);
    var p = m.pos;
    var u = m.vel;
    if WALL_DENSITY != 0u {
        // A particle on a face would coincide with its own image and feel no push from
        // it (docs/model.md, walls of the incompressible solver).
        let gap = sim.dfsph_step.w;
        let half = sim.box_inner.xyz + vec3<f32>(sim.box_centre.w);
        let lo = sim.box_centre.xyz - half;
        let hi = sim.box_centre.xyz + half;
        for (var a = 0u; a < DIM; a++) {
            if p[a] < lo[a] + gap {
                p[a] = lo[a] + gap;
                u[a] = max(u[a], 0.0);
            } else if p[a] > hi[a] - gap {
                p[a] = hi[a] - gap;
                u[a] = min(u[a], 0.0);
            }
        }
    }
    pos[i] = vec4<f32>(p, 0.0);
    vel[i] = vec4<f32>(u, 0.0);
    id[i] = id_s[i];
}

// time += dt, in two floats (Knuth's two-sum), or exactly `until` when the step lands.
@compute @workgroup_size(1)
fn tick() {
    let dt = control.dt;
    if control.land != 0u {
        control.time_hi = step.until_hi;
        control.time_lo = step.until_lo;
    } else {
        let a = control.time_hi;
        let s = a + dt;
        let bv = s - a;
        let err = (a - (s - bv)) + (dt - bv);
        let lo = control.time_lo + err;
        let hi = s + lo;
        control.time_hi = hi;
        control.time_lo = lo - (hi - s);
    }
    control.dt_last = dt;
}
