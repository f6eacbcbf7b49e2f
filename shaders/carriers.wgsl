// Stage `carriers` (src/surface/carriers.rs): one thread per sorted particle. A
// particle on the rim (the spray stage's flags: fewer than `surf.rim` neighbours, not
// spray) carries a template. It is listed with its lean: its offset from the centre of
// its neighbours and of the mirror images of itself and its neighbours across the
// faces of the container's box within its support (a wall is not where the fluid
// leans out),
// weighted by (1 − r²/s²)³, where that is longer than `surf.lean2`'s root (else zero:
// its whole template is tested). `finish` writes the indirect dispatch of marching
// spheres: one thread per (carrier, template point).

@group(0) @binding(0) var<uniform> sim: Sim;
@group(0) @binding(1) var<uniform> surf: Surf;
@group(0) @binding(2) var<storage, read> start: array<u32>;
@group(0) @binding(3) var<storage, read> spray_s: array<u32>;
// The sorted positions (and the fields' volumes, not read here).
@group(0) @binding(4) var<storage, read> field_s: array<vec4<f32>>;
@group(0) @binding(5) var<storage, read_write> carriers: array<Carrier>;
// [0..3]: the spheres' workgroups; [3]: the carriers listed.
@group(0) @binding(6) var<storage, read_write> dispatch: array<atomic<u32>>;

// Σ w and Σ w d, in the CPU twin's order.
struct Lean {
    w: f32,
    wd: vec3<f32>,
}

fn add(l: ptr<function, Lean>, d: vec3<f32>) {
    let r2 = d.x * d.x + d.y * d.y + d.z * d.z;
    if r2 < sim.support2 {
        let u = 1.0 - r2 / sim.support2;
        (*l).w += u * u * u;
        (*l).wd += d * (u * u * u);
    }
}

// Mirrors x across the face of axis a at coordinate `at`.
fn mirror(x: vec3<f32>, a: u32, at: f32) -> vec3<f32> {
    var m = x;
    m[a] = at + at - x[a];
    return m;
}

// Adds the particles of i's rows other than i, mirrored across face (a, at) when
// `mirrored`, else as they are.
fn add_rows(l: ptr<function, Lean>, i: u32, p: vec3<f32>, mirrored: bool, a: u32, at: f32) {
    let rows = rows_of(sim, p, cell_coords(sim, p));
    for (var z = rows.lo.z; z <= rows.hi.z; z++) {
        for (var y = rows.lo.y; y <= rows.hi.y; y++) {
            let run = row_range(sim, rows, y, z);
            for (var j = run.x; j < run.y; j++) {
                if j != i {
                    let xj = field_s[j].xyz;
                    add(l, p - select(xj, mirror(xj, a, at), mirrored));
                }
            }
        }
    }
}

@compute @workgroup_size(WG)
fn main(@builtin(workgroup_id) wid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>,
        @builtin(local_invocation_index) l: u32) {
    let i = flat_group(wid, nwg) * WG + l;
    if i >= sim.n || spray_s[i] != RIM {
        return;
    }
    let p = field_s[i].xyz;
    var lean = Lean(0.0, vec3<f32>(0.0));
    add_rows(&lean, i, p, false, 0u, 0.0);
    for (var a = 0u; a < DIM; a++) {
        for (var side = 0u; side < 2u; side++) {
            let at = select(surf.lo[a], surf.hi[a], side == 1u);
            if select(p[a] - at, at - p[a], side == 1u) < sim.support {
                add(&lean, p - mirror(p, a, at));
                add_rows(&lean, i, p, true, a, at);
            }
        }
    }
    var off = vec3<f32>(0.0);
    if lean.w > 0.0 {
        off = lean.wd / lean.w;
    }
    if dot(off, off) <= surf.lean2 {
        off = vec3<f32>(0.0);
    }
    carriers[atomicAdd(&dispatch[3], 1u)] = Carrier(off, i);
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
