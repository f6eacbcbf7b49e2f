// Stage `spheres` (src/surface/spheres.rs): one thread per (carrier, template point),
// dispatched indirectly by the carriers stage; a point within its carrier's cap, inside
// the container, whose field value is in the window is refined and appended as a surfel.

@group(0) @binding(0) var<uniform> sim: Sim;
@group(0) @binding(1) var<uniform> surf: Surf;
@group(0) @binding(2) var<storage, read> start: array<u32>;
@group(0) @binding(3) var<storage, read> pos_s: array<vec4<f32>>;
@group(0) @binding(4) var<storage, read> rho_s: array<f32>;
@group(0) @binding(5) var<storage, read> points: array<vec4<f32>>;
@group(0) @binding(6) var<storage, read> field_s: array<vec4<f32>>;
@group(0) @binding(7) var<storage, read> carriers: array<Carrier>;
// [3]: the carriers listed (the carriers stage).
@group(0) @binding(8) var<storage, read> dispatch: array<u32>;
@group(0) @binding(9) var<storage, read_write> surfels: array<Surfel>;
@group(0) @binding(10) var<storage, read_write> counter: array<atomic<u32>>;
@group(0) @binding(11) var<storage, read_write> indirect: array<u32>;

@compute @workgroup_size(WG)
fn main(@builtin(workgroup_id) wid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>,
        @builtin(local_invocation_index) l: u32) {
    let t = flat_group(wid, nwg) * WG + l;
    if t >= dispatch[3] * surf.k {
        return;
    }
    let c = carriers[t / surf.k];
    let e = points[t % surf.k].xyz;
    let n2 = dot(c.lean, c.lean);
    if n2 > 0.0 && dot(e, c.lean) < surf.cap * sqrt(n2 * dot(e, e)) {
        return;
    }
    let q = pos_s[c.index].xyz + e;
    if sdf(sim, q) > 0.0 {
        return;
    }
    // Exact early rejection (the CPU uses the particle's neighbours instead).
    if surf.field == 0u && colour_own_cell(q) > surf.window.y {
        return;
    }
    // Most points fail the window: their gradient is not summed.
    if !accepts(field_value(q)) {
        return;
    }
    let r = refine(q, field(q));
    // Refinement may carry a point through a wall, where the fluid meets the container.
    if sdf(sim, r.q) > 0.0 {
        return;
    }
    let n = outward(r.s);
    if all(n == vec3<f32>(0.0)) {
        return;
    }
    append(Surfel(r.q, surf.radius, n, r.s.value));
}
