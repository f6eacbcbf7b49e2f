// The walls of the incompressible solver as the fluid's mirror images (twin:
// src/sim/cpu/ghosts.rs; docs/model.md, incompressible solver, walls): a particle within
// the support of a face of the sharp box sees the image of itself and of each neighbour
// across it, with the velocity's normal component reversed (free slip); near an edge or
// a corner also the images across two or three faces.

// The faces a particle sees: `near` has bit a when the face of axis a on its side is
// within the support; `faces` are those faces' coordinates. It sees the images across
// every non-empty subset of `near`.
struct Walls {
    faces: vec3<f32>,
    near: u32,
}

fn walls_of(sim: Sim, xi: vec3<f32>) -> Walls {
    let rel = xi - sim.box_centre.xyz;
    // The sharp box: the inner box grown by the corner radius.
    let half = sim.box_inner.xyz + vec3<f32>(sim.box_centre.w);
    var w = Walls(vec3<f32>(0.0), 0u);
    for (var a = 0u; a < DIM; a++) {
        let side = select(half[a], -half[a], rel[a] < 0.0);
        w.faces[a] = sim.box_centre[a] + side;
        if half[a] - abs(rel[a]) < sim.support {
            w.near |= 1u << a;
        }
    }
    return w;
}

// x mirrored across the faces in `mask`.
fn reflect_across(x: vec3<f32>, mask: u32, faces: vec3<f32>) -> vec3<f32> {
    var y = x;
    for (var a = 0u; a < 3u; a++) {
        if (mask & (1u << a)) != 0u {
            y[a] = faces[a] + faces[a] - x[a];
        }
    }
    return y;
}

// An image's velocity: the normal components across the faces in `mask` reversed.
fn reflect_velocity(v: vec3<f32>, mask: u32) -> vec3<f32> {
    var u = v;
    for (var a = 0u; a < 3u; a++) {
        if (mask & (1u << a)) != 0u {
            u[a] = -v[a];
        }
    }
    return u;
}
