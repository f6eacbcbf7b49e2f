// Test hook (src/gpu/collide.rs, tests/gpu/kernels.rs): the container code of
// container.wgsl on a batch of segments, each with its own box, in one dispatch — the
// contact of a → a + v dt and the advance, for the parity test with the CPU.

struct Segment {
    // xyz: box centre; w: corner radius.
    centre: vec4<f32>,
    // xyz: inner box half extents (half − r); w: pushback after a contact.
    inner: vec4<f32>,
    // xyz: start a; w: the wall factor.
    a: vec4<f32>,
    // xyz: velocity v; w: dt.
    v: vec4<f32>,
}

struct Collision {
    // xyz: contact point; w: 1 on a contact, else 0.
    point: vec4<f32>,
    normal: vec4<f32>,
    // The advance: new position and velocity.
    pos: vec4<f32>,
    vel: vec4<f32>,
}

@group(0) @binding(0) var<storage, read> segments: array<Segment>;
@group(0) @binding(1) var<storage, read_write> outcomes: array<Collision>;

@compute @workgroup_size(WG)
fn main(@builtin(workgroup_id) wid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>,
        @builtin(local_invocation_index) l: u32) {
    let i = flat_group(wid, nwg) * WG + l;
    if i >= arrayLength(&segments) {
        return;
    }
    let g = segments[i];
    var sim: Sim;
    sim.box_centre = g.centre;
    sim.box_inner = g.inner;
    sim.wall_factor = g.a.w;
    sim.dt = g.v.w;
    let c = intersect(sim, g.a.xyz, g.a.xyz + g.v.xyz * sim.dt);
    let m = advance(sim, g.a.xyz, g.v.xyz, sim.dt);
    outcomes[i] = Collision(vec4<f32>(c.point, select(0.0, 1.0, c.hit)), vec4<f32>(c.normal, 0.0),
                          vec4<f32>(m.pos, 0.0), vec4<f32>(m.vel, 0.0));
}
