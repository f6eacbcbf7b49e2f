// Stage `curve` (src/surface/curve.rs): one thread per corner of the N_res × N_res
// grid; a corner inside the container whose value is in the window becomes a segment
// (a surfel with z = 0) two cells long, perpendicular to the gradient; Zhu–Bridson's
// corners are first refined onto φ = 0.

@group(0) @binding(0) var<uniform> sim: Sim;
@group(0) @binding(1) var<uniform> surf: Surf;
@group(0) @binding(2) var<storage, read> start: array<u32>;
@group(0) @binding(3) var<storage, read> pos_s: array<vec4<f32>>;
@group(0) @binding(4) var<storage, read> rho_s: array<f32>;
@group(0) @binding(5) var<storage, read> field_s: array<vec4<f32>>;
@group(0) @binding(6) var<storage, read_write> surfels: array<Surfel>;
@group(0) @binding(7) var<storage, read_write> counter: array<atomic<u32>>;
@group(0) @binding(8) var<storage, read_write> indirect: array<u32>;

@compute @workgroup_size(WG)
fn main(@builtin(workgroup_id) wid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>,
        @builtin(local_invocation_index) l: u32) {
    let t = flat_group(wid, nwg) * WG + l;
    let side = surf.res + 1u;
    if t >= side * side {
        return;
    }
    let q = vec3<f32>(surf.grid.x + surf.grid.z * f32(t % side), surf.grid.y + surf.grid.w * f32(t / side), 0.0);
    if sdf(sim, q) > 0.0 {
        return;
    }
    if !accepts(field_value(q)) {
        return;
    }
    let s = field(q);
    // Zhu–Bridson's corners are refined onto φ = 0; the thesis's curve is the band.
    var r = Refined(q, s);
    if surf.field == 1u {
        r = refine(q, s);
    }
    if sdf(sim, r.q) > 0.0 {
        return;
    }
    let n = outward(r.s);
    if all(n == vec3<f32>(0.0)) {
        return;
    }
    append(Surfel(r.q, surf.radius, n, r.s.value));
}
