// Stage `integrate`: leapfrog kick (half on the first step), terminal velocity,
// central-force friction, then the move with exact collision and wall response.
// Writes back into the primary buffers, which so stay in this step's cell order.

@group(0) @binding(0) var<uniform> sim: Sim;
@group(0) @binding(1) var<uniform> step: Step;
@group(0) @binding(2) var<storage, read> pos_s: array<vec4<f32>>;
@group(0) @binding(3) var<storage, read> vel_s: array<vec4<f32>>;
@group(0) @binding(4) var<storage, read> id_s: array<u32>;
@group(0) @binding(5) var<storage, read> accel: array<vec4<f32>>;
@group(0) @binding(6) var<storage, read_write> pos: array<vec4<f32>>;
@group(0) @binding(7) var<storage, read_write> vel: array<vec4<f32>>;
@group(0) @binding(8) var<storage, read_write> id: array<u32>;

@compute @workgroup_size(WG)
fn main(@builtin(workgroup_id) wid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>,
        @builtin(local_invocation_index) l: u32) {
    let i = flat_group(wid, nwg) * WG + l;
    if i >= sim.n {
        return;
    }
    let x = pos_s[i].xyz;
    let nv = limit(sim, step, x, vel_s[i].xyz + accel[i].xyz * step.gravity.w);
    let m = advance(sim, x, nv, sim.dt);
    pos[i] = vec4<f32>(m.pos, 0.0);
    vel[i] = vec4<f32>(m.vel, 0.0);
    id[i] = id_s[i];
}
