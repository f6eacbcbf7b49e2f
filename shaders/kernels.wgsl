// The smoothing kernels (src/sim/kernels.rs), for the set chosen by KERNEL.

// The kernels' constants, read from the uniform once per invocation and passed in:
// read inside a neighbour loop, llvmpipe loads them there again for every candidate,
// lane by lane (docs/gpu.md, uniforms in loops).
struct Kernel {
    h: f32,
    support: f32,
    support2: f32,
    poly6_c: f32,
    spiky_c: f32,
    visc_lap_c: f32,
    bspline_c: f32,
}

fn kernel_of(sim: Sim) -> Kernel {
    return Kernel(sim.h, sim.support, sim.support2, sim.poly6_c, sim.spiky_c, sim.visc_lap_c, sim.bspline_c);
}

fn poly6(k: Kernel, r2: f32) -> f32 {
    if r2 >= k.support2 {
        return 0.0;
    }
    let d = k.support2 - r2;
    return k.poly6_c * d * d * d;
}

fn bspline(k: Kernel, r: f32) -> f32 {
    let q = r / k.h;
    let c = k.bspline_c;
    if q < 1.0 {
        return c * (1.0 - 1.5 * q * q + 0.75 * q * q * q);
    } else if q < 2.0 {
        let t = 2.0 - q;
        return c * 0.25 * t * t * t;
    }
    return 0.0;
}

fn density_kernel(k: Kernel, r2: f32) -> f32 {
    if KERNEL == 0u {
        return poly6(k, r2);
    }
    return bspline(k, sqrt(r2));
}

fn spiky_grad(k: Kernel, d: vec3<f32>, r: f32) -> vec3<f32> {
    if r >= k.support || r <= 0.0 {
        return vec3<f32>(0.0);
    }
    let w = k.support - r;
    return d * (-3.0 * k.spiky_c * w * w / r);
}

fn bspline_grad(k: Kernel, d: vec3<f32>, r: f32) -> vec3<f32> {
    if r <= 0.0 {
        return vec3<f32>(0.0);
    }
    let q = r / k.h;
    let c = k.bspline_c;
    var dwdq: f32;
    if q < 1.0 {
        dwdq = c * (-3.0 * q + 2.25 * q * q);
    } else if q < 2.0 {
        let t = 2.0 - q;
        dwdq = c * -0.75 * t * t;
    } else {
        return vec3<f32>(0.0);
    }
    return d * (dwdq / (k.h * r));
}

fn grad_kernel(k: Kernel, d: vec3<f32>, r: f32) -> vec3<f32> {
    if KERNEL == 0u {
        return spiky_grad(k, d, r);
    }
    return bspline_grad(k, d, r);
}

fn visc_laplacian(k: Kernel, r: f32) -> f32 {
    if r >= k.support {
        return 0.0;
    }
    return k.visc_lap_c * (k.support - r);
}
