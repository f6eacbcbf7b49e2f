// The smoothing kernels (src/sim/kernels.rs), for the set chosen by KERNEL.

fn poly6(sim: Sim, r2: f32) -> f32 {
    if r2 >= sim.support2 {
        return 0.0;
    }
    let d = sim.support2 - r2;
    return sim.poly6_c * d * d * d;
}

fn bspline(sim: Sim, r: f32) -> f32 {
    let q = r / sim.h;
    let c = sim.bspline_c;
    if q < 1.0 {
        return c * (1.0 - 1.5 * q * q + 0.75 * q * q * q);
    } else if q < 2.0 {
        let t = 2.0 - q;
        return c * 0.25 * t * t * t;
    }
    return 0.0;
}

fn density_kernel(sim: Sim, r2: f32) -> f32 {
    if KERNEL == 0u {
        return poly6(sim, r2);
    }
    return bspline(sim, sqrt(r2));
}

fn spiky_grad(sim: Sim, d: vec3<f32>, r: f32) -> vec3<f32> {
    if r >= sim.support || r <= 0.0 {
        return vec3<f32>(0.0);
    }
    let w = sim.support - r;
    return d * (-3.0 * sim.spiky_c * w * w / r);
}

fn bspline_grad(sim: Sim, d: vec3<f32>, r: f32) -> vec3<f32> {
    if r <= 0.0 {
        return vec3<f32>(0.0);
    }
    let q = r / sim.h;
    let c = sim.bspline_c;
    var dwdq: f32;
    if q < 1.0 {
        dwdq = c * (-3.0 * q + 2.25 * q * q);
    } else if q < 2.0 {
        let t = 2.0 - q;
        dwdq = c * -0.75 * t * t;
    } else {
        return vec3<f32>(0.0);
    }
    return d * (dwdq / (sim.h * r));
}

fn grad_kernel(sim: Sim, d: vec3<f32>, r: f32) -> vec3<f32> {
    if KERNEL == 0u {
        return spiky_grad(sim, d, r);
    }
    return bspline_grad(sim, d, r);
}

fn visc_laplacian(sim: Sim, r: f32) -> f32 {
    if r >= sim.support {
        return 0.0;
    }
    return sim.visc_lap_c * (sim.support - r);
}

// Where distance d inside the wall falls in the wall tables Φ, Γ: (interval, fraction),
// interval −1 beyond the support; the caller interpolates its table entries k, k + 1
// linearly, as src/sim/wall.rs does.
fn wall_slot(sim: Sim, d: f32) -> vec2<f32> {
    let u = max(d, 0.0) / sim.support * f32(WALL_N);
    if u >= f32(WALL_N) {
        return vec2<f32>(-1.0, 0.0);
    }
    let i = floor(u);
    return vec2<f32>(i, u - i);
}
