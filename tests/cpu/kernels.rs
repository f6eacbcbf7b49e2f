//! Kernel properties (docs/model.md, kernels): normalisation, odd gradients that vanish at the
//! support edge, gradients and Laplacians against finite differences.

use sphview::scene::KernelSet;
use sphview::sim::kernels::Kernels;
use sphview::sim::real::Vec3;
use std::f64::consts::PI;

const H: f64 = 0.1;

/// ∫ f(r) dV over [0, s] in `dim` dimensions, by composite Simpson in r. The
/// integrands here are finite at r = 0 once multiplied by the shell measure.
fn radial_integral(dim: u32, s: f64, f: impl Fn(f64) -> f64) -> f64 {
    let n = 20_000;
    let shell = |r: f64| if dim == 2 { 2.0 * PI * r } else { 4.0 * PI * r * r };
    let g = |r: f64| if r == 0.0 { 0.0 } else { f(r) * shell(r) };
    let dr = s / n as f64;
    let mut sum = g(0.0) + g(s);
    for i in 1..n {
        sum += g(i as f64 * dr) * if i % 2 == 1 { 4.0 } else { 2.0 };
    }
    sum * dr / 3.0
}

fn kernels(set: KernelSet, dim: u32) -> Kernels<f64> {
    Kernels::new(set, dim, H)
}

#[test]
fn every_kernel_integrates_to_one_in_2d_and_3d() {
    for dim in [2, 3] {
        let m = kernels(KernelSet::Muller, dim);
        let b = kernels(KernelSet::Bspline, dim);
        type Radial<'a> = Box<dyn Fn(f64) -> f64 + 'a>;
        let cases: [(&str, f64, Radial); 4] = [
            ("poly6", m.support, Box::new(|r| m.poly6(r * r))),
            ("spiky", m.support, Box::new(|r| m.spiky(r))),
            ("viscosity", m.support, Box::new(|r| m.viscosity(r))),
            ("bspline", b.support, Box::new(|r| b.bspline(r))),
        ];
        for (name, s, f) in cases {
            let integral = radial_integral(dim, s, f);
            assert!((integral - 1.0).abs() < 1e-4, "{name} in {dim}D integrates to {integral}");
        }
    }
}

/// A few offsets inside the support, in the plane for 2D.
fn offsets(dim: u32, s: f64) -> Vec<Vec3<f64>> {
    let mut out = Vec::new();
    for i in 1..12 {
        let r = s * i as f64 / 12.0;
        let (th, ph) = (0.7 * i as f64, 0.3 + 0.4 * i as f64);
        let z = if dim == 3 { ph.cos() } else { 0.0 };
        let xy = if dim == 3 { ph.sin() } else { 1.0 };
        out.push(Vec3::new(r * xy * th.cos(), r * xy * th.sin(), r * z));
    }
    out
}

#[test]
fn gradients_are_odd_match_finite_differences_and_vanish_at_the_edge() {
    for dim in [2, 3] {
        for set in [KernelSet::Muller, KernelSet::Bspline] {
            let k = kernels(set, dim);
            let w = |p: Vec3<f64>| match set {
                KernelSet::Muller => k.spiky(p.norm()),
                KernelSet::Bspline => k.bspline(p.norm()),
            };
            for d in offsets(dim, k.support) {
                let g = k.grad(d, d.norm());
                let gm = k.grad(-d, d.norm());
                assert!((g + gm).norm() <= 1e-12 * g.norm().max(1.0), "{set:?} gradient not odd at {d:?}");
                let e = 1e-6 * k.support;
                let axes = [Vec3::new(e, 0.0, 0.0), Vec3::new(0.0, e, 0.0), Vec3::new(0.0, 0.0, e)];
                for (c, ax) in axes.iter().take(dim as usize).enumerate() {
                    let fd = (w(d + *ax) - w(d - *ax)) / (2.0 * e);
                    let an = g.to_array()[c];
                    let scale = g.norm().max(1e-3 * k.grad(d * 0.5, 0.5 * d.norm()).norm());
                    assert!((fd - an).abs() <= 1e-5 * scale, "{set:?} {dim}D d/dx{c} at {d:?}: fd {fd} vs {an}");
                }
            }
            let near = k.support * (1.0 - 1e-7);
            let edge = k.grad(Vec3::new(near, 0.0, 0.0), near).norm();
            let inner = k.grad(Vec3::new(0.5 * k.support, 0.0, 0.0), 0.5 * k.support).norm();
            assert!(edge <= 1e-10 * inner, "{set:?} {dim}D gradient at the edge {edge} (inside {inner})");
            let p6 = k.poly6_grad(Vec3::new(near, 0.0, 0.0), near * near).norm();
            assert!(
                p6 <= 1e-10 * k.poly6_grad(Vec3::new(0.5 * k.support, 0.0, 0.0), 0.25 * k.support * k.support).norm()
            );
        }
    }
}

/// The Laplacian of a radial function in `dim` dimensions by finite differences.
fn fd_laplacian(dim: u32, r: f64, f: impl Fn(f64) -> f64) -> f64 {
    let e = 1e-4 * r;
    let d2 = (f(r + e) - 2.0 * f(r) + f(r - e)) / (e * e);
    let d1 = (f(r + e) - f(r - e)) / (2.0 * e);
    d2 + (dim as f64 - 1.0) * d1 / r
}

#[test]
fn viscosity_laplacian_3d_is_the_exact_laplacian_of_the_kernel() {
    let k = kernels(KernelSet::Muller, 3);
    for i in 2..10 {
        let r = H * i as f64 / 10.0;
        let fd = fd_laplacian(3, r, |x| k.viscosity(x));
        let an = k.visc_laplacian(r);
        assert!((fd - an).abs() <= 1e-5 * an.abs().max(1.0), "r = {r}: fd {fd} vs {an}");
    }
}

#[test]
fn viscosity_laplacian_2d_exact_form_is_singular_so_the_chosen_form_is_used() {
    // The exact 2D Laplacian of the table's kernel: C (4/h² − 9r/(2h³) + h/(2r³)).
    let k = kernels(KernelSet::Muller, 2);
    let c = 10.0 / (3.0 * PI * H * H);
    let exact = |r: f64| c * (4.0 / (H * H) - 9.0 * r / (2.0 * H * H * H) + H / (2.0 * r * r * r));
    for i in 1..10 {
        let r = H * i as f64 / 10.0;
        let fd = fd_laplacian(2, r, |x| k.viscosity(x));
        assert!((fd - exact(r)).abs() <= 1e-5 * exact(r).abs(), "r = {r}: fd {fd} vs exact {}", exact(r));
    }
    // It grows without bound as r → 0; the chosen form stays bounded and positive.
    assert!(exact(1e-4 * H) > 1e6 * k.visc_laplacian(1e-4 * H));
    for i in 0..10 {
        let r = H * i as f64 / 10.0;
        assert!(k.visc_laplacian(r) > 0.0 && k.visc_laplacian(r) >= k.visc_laplacian(r + 0.05 * H));
    }
    assert_eq!(k.visc_laplacian(H), 0.0);
}

#[test]
fn viscosity_laplacians_satisfy_the_second_moment_condition() {
    // ∫ r² ∇²W dV = 2·dim: the SPH Laplacian is exact on quadratic fields.
    for dim in [2, 3] {
        let k = kernels(KernelSet::Muller, dim);
        let m = radial_integral(dim, k.support, |r| r * r * k.visc_laplacian(r));
        assert!((m - 2.0 * dim as f64).abs() < 1e-6, "{dim}D second moment {m}");
    }
}

#[test]
fn bspline_has_the_2d_constant_with_pi() {
    let k = kernels(KernelSet::Bspline, 2);
    assert!((k.bspline(0.0) - 10.0 / (7.0 * PI * H * H)).abs() < 1e-9);
}
