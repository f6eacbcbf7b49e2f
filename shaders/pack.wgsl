// Stage `density`, part 2 where density cannot bind its packed outputs (density_out_split.wgsl):
// the copies forces reads, from the density and pressure just computed.

@group(0) @binding(0) var<uniform> sim: Sim;
@group(0) @binding(1) var<storage, read> pos_s: array<vec4<f32>>;
@group(0) @binding(2) var<storage, read> vel_s: array<vec4<f32>>;
@group(0) @binding(3) var<storage, read> density: array<f32>;
@group(0) @binding(4) var<storage, read> pressure: array<f32>;
@group(0) @binding(5) var<storage, read_write> xq_s: array<vec4<f32>>;
@group(0) @binding(6) var<storage, read_write> vr_s: array<vec4<f32>>;

@compute @workgroup_size(WG)
fn main(@builtin(workgroup_id) wid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>,
        @builtin(local_invocation_index) l: u32) {
    let i = flat_group(wid, nwg) * WG + l;
    if i >= sim.n {
        return;
    }
    let rho = density[i];
    xq_s[i] = pack_xq(pos_s[i].xyz, pressure[i], rho);
    vr_s[i] = vec4<f32>(vel_s[i].xyz, rho);
}
