// Stage `sensor` (src/surface/sensor.rs): `scatter_accel` puts the last step's
// accelerations into the current cell order (as `scatter` does positions); `main`
// samples one corner of the slice: A(q) = Σ m_j A_j/ρ_j W_poly6(q − q_j) for the chosen
// quantity, and the interpolated velocity.

struct Sensor {
    // Corner (0, 0) and the steps along u and v (w unused).
    origin: vec4<f32>,
    du: vec4<f32>,
    dv: vec4<f32>,
    k: u32,
    // 0 pressure, 1 density, 2 speed, 3 |acceleration|.
    quantity: u32,
}

@group(0) @binding(0) var<uniform> sim: Sim;
@group(0) @binding(1) var<uniform> sensor: Sensor;
@group(0) @binding(2) var<storage, read> start: array<u32>;
@group(0) @binding(3) var<storage, read> pos_s: array<vec4<f32>>;
@group(0) @binding(4) var<storage, read> rho_s: array<f32>;
@group(0) @binding(5) var<storage, read> p_s: array<f32>;
@group(0) @binding(6) var<storage, read> vel_s: array<vec4<f32>>;
@group(0) @binding(7) var<storage, read> cell: array<u32>;
@group(0) @binding(8) var<storage, read> rank: array<u32>;
@group(0) @binding(9) var<storage, read> accel: array<vec4<f32>>;
@group(0) @binding(10) var<storage, read_write> accel_s: array<vec4<f32>>;
@group(0) @binding(11) var<storage, read_write> samples: array<vec4<f32>>;

@compute @workgroup_size(WG)
fn scatter_accel(@builtin(workgroup_id) wid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>,
                 @builtin(local_invocation_index) l: u32) {
    let i = flat_group(wid, nwg) * WG + l;
    if i >= sim.n {
        return;
    }
    accel_s[start[cell[i]] + rank[i]] = accel[i];
}

@compute @workgroup_size(WG)
fn main(@builtin(workgroup_id) wid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>,
        @builtin(local_invocation_index) l: u32) {
    let t = flat_group(wid, nwg) * WG + l;
    let side = sensor.k + 1u;
    if t >= side * side {
        return;
    }
    let q = sensor.origin.xyz + sensor.du.xyz * f32(t % side) + sensor.dv.xyz * f32(t / side);
    let rows = rows_of(sim, q, cell_coords(sim, q));
    var a = 0.0;
    var v = vec3<f32>(0.0);
    for (var z = rows.lo.z; z <= rows.hi.z; z++) {
        for (var y = rows.lo.y; y <= rows.hi.y; y++) {
            let run = row_range(sim, rows, y, z);
            for (var j = run.x; j < run.y; j++) {
                let d = q - pos_s[j].xyz;
                let r2 = d.x * d.x + d.y * d.y + d.z * d.z;
                if r2 < sim.support2 {
                    let w0 = sim.support2 - r2;
                    let w = (sim.mass / rho_s[j]) * (sim.poly6_c * w0 * w0 * w0);
                    var s: f32;
                    switch sensor.quantity {
                        case 0u: { s = p_s[j]; }
                        case 1u: { s = rho_s[j]; }
                        case 2u: { s = length(vel_s[j].xyz); }
                        default: { s = length(accel_s[j].xyz); }
                    }
                    a += s * w;
                    v += vel_s[j].xyz * w;
                }
            }
        }
    }
    samples[t] = vec4<f32>(a, v);
}
