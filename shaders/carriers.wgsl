// Stage `carriers` (src/surface/carriers.rs): one thread per sorted particle. A
// particle that is not spray carries a template when it is on the rim or within the
// template radius of a rim particle (the spray stage's flags); the carriers are listed
// for marching spheres, and `finish` writes its indirect dispatch: one thread per
// (carrier, template point).

@group(0) @binding(0) var<uniform> sim: Sim;
@group(0) @binding(1) var<uniform> surf: Surf;
@group(0) @binding(2) var<storage, read> start: array<u32>;
@group(0) @binding(3) var<storage, read> spray_s: array<u32>;
// The sorted positions (and the fields' volumes, not read here).
@group(0) @binding(4) var<storage, read> field_s: array<vec4<f32>>;
@group(0) @binding(5) var<storage, read_write> carriers: array<u32>;
// [0..3]: the spheres' workgroups; [3]: the carriers listed.
@group(0) @binding(6) var<storage, read_write> dispatch: array<atomic<u32>>;

@compute @workgroup_size(WG)
fn main(@builtin(workgroup_id) wid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>,
        @builtin(local_invocation_index) l: u32) {
    let i = flat_group(wid, nwg) * WG + l;
    if i >= sim.n || spray_s[i] == SPRAY {
        return;
    }
    var carries = spray_s[i] == RIM;
    let p = field_s[i].xyz;
    let rows = rows_of(sim, p, cell_coords(sim, p));
    for (var z = rows.lo.z; z <= rows.hi.z && !carries; z++) {
        for (var y = rows.lo.y; y <= rows.hi.y && !carries; y++) {
            let run = row_range(sim, rows, y, z);
            for (var j = run.x; j < run.y && !carries; j++) {
                let d = p - field_s[j].xyz;
                carries = spray_s[j] == RIM && d.x * d.x + d.y * d.y + d.z * d.z < surf.reach2;
            }
        }
    }
    if carries {
        carriers[atomicAdd(&dispatch[3], 1u)] = i;
    }
}

// The workgroups of marching spheres over the carriers' template points, split over y
// beyond 65 535 as pipeline::groups does.
@compute @workgroup_size(1)
fn finish() {
    let groups = (atomicLoad(&dispatch[3]) * surf.k + WG - 1u) / WG;
    let x = min(groups, 65535u);
    atomicStore(&dispatch[0], x);
    atomicStore(&dispatch[1], select(1u, (groups + x - 1u) / x, x > 0u));
    atomicStore(&dispatch[2], 1u);
}
