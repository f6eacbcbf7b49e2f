// Stage `spray` (src/surface/spray.rs): one thread per sorted particle. A particle with
// fewer neighbours within the support (itself excluded) than `surf.spray` is flagged
// SPRAY in `spray_s` (the fields leave it out, marching spheres skip it) and appended
// as a droplet: a surfel at the particle, of its radius, no normal, its neighbour
// count. Any other with fewer than `surf.rim` is flagged RIM: it carries a
// marching-spheres template (the carriers stage).
// Each particle's position and volume (0 for spray) go to `field_s`, what the fields sum.

@group(0) @binding(0) var<uniform> sim: Sim;
@group(0) @binding(1) var<uniform> surf: Surf;
@group(0) @binding(2) var<storage, read> start: array<u32>;
@group(0) @binding(3) var<storage, read> pos_s: array<vec4<f32>>;
@group(0) @binding(4) var<storage, read> rho_s: array<f32>;
@group(0) @binding(5) var<storage, read_write> spray_s: array<u32>;
@group(0) @binding(6) var<storage, read_write> field_s: array<vec4<f32>>;
@group(0) @binding(7) var<storage, read_write> surfels: array<Surfel>;
@group(0) @binding(8) var<storage, read_write> counter: array<atomic<u32>>;
@group(0) @binding(9) var<storage, read_write> indirect: array<u32>;

@compute @workgroup_size(WG)
fn main(@builtin(workgroup_id) wid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>,
        @builtin(local_invocation_index) l: u32) {
    let i = flat_group(wid, nwg) * WG + l;
    if i >= sim.n {
        return;
    }
    let p = pos_s[i].xyz;
    let rows = rows_of(sim, p, cell_coords(sim, p));
    var count = 0u;
    for (var z = rows.lo.z; z <= rows.hi.z; z++) {
        for (var y = rows.lo.y; y <= rows.hi.y; y++) {
            let run = row_range(sim, rows, y, z);
            for (var j = run.x; j < run.y; j++) {
                let d = p - pos_s[j].xyz;
                if j != i && d.x * d.x + d.y * d.y + d.z * d.z < sim.support2 {
                    count++;
                }
            }
        }
    }
    let spray = count < surf.spray;
    spray_s[i] = select(select(0u, RIM, count < surf.rim), SPRAY, spray);
    field_s[i] = vec4<f32>(p, select(sim.mass / rho_s[i], 0.0, spray));
    if spray {
        append(Surfel(p, surf.droplet_radius, vec3<f32>(0.0), f32(count)));
    }
}
