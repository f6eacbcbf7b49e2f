//! GPU kernels against the CPU, beyond the solver's own tests:
//! - the container code (shaders/container.wgsl: `intersect`, `respond`, `advance`, as
//!   the `integrate` stage runs it) on 4 900 random segments per dimension in one
//!   dispatch (gpu::collide), against `RoundedBox<f32>` and `RoundedBox<f64>`;
//! - the multi-level prefix sum, exactly, at sizes around the block boundaries (with
//!   and without subgroups) and at 10 000 000 entries;
//! - a dispatch of more than 65 535 workgroups, split over y (the scan of 16 777 217
//!   entries: 65 537 workgroups at its first level, four levels).
//!
//! Everything is drawn from fixed seeds, so every run sees the same batch.
//!
//! Collision bounds, with s = max(1, largest |coordinate| of the box) — f32 resolves
//! positions to ~6e-8 s, so bounds relative to the box's size would ask for less than
//! an ulp of small boxes far from the origin — and what lavapipe measures (2D / 3D):
//! - contact on the surface, |sdf_f64| ≤ 1e-6 s (measured 1.0e-7 s / 1.1e-7 s);
//! - contact within 1e-5 s of the CPU's (f32: 2.2e-6 s / 3.7e-6 s, f64: 1.4e-6 s /
//!   4.2e-6 s; the largest are grazing face hits, where the exit moves along the face
//!   by the face's rounding over the sine of the angle), unless the exit is
//!   ill-conditioned (the segment between the two points hugs the surface within 2e-6 s:
//!   0 / 1 cases) or a starts on the surface (then rounding decides whether a counts as
//!   inside, and the contact is either the exit or the surface point nearest to b, as
//!   `RoundedBox::intersect` documents: checked to 1e-5 s, measured 8e-8 s);
//! - the normal within 1e-5 + 1e-6 s/r + 2 |Δp|/r rad of the CPU's (r the corner radius:
//!   16 ulps of position over r; measured ≤ 0.43 of that bound), and within
//!   1e-5 + 1e-6 s/r of the f64 sdf gradient at the GPU's own point (≤ 0.05 of it);
//! - the same hit decision except where |sdf_f64(b)| ≤ 1e-6 s (measured ≤ 5e-8 s);
//! - after the advance, f32 sdf ≤ 0 by the CPU f32 code (measured max 0, strictly: the
//!   pushback covers the rounding), never NaN, and the speed never grows beyond 4 ulps
//!   (measured: never grows); the advance's position within 1e-5 s and its velocity
//!   within 2 |v| (1e-5 + 1e-6 s/r + 2 |Δp|/r) of the CPU f32 advance (≤ 0.37 of that).
//!
//! This test found that the textbook corner/edge discriminant (m·u)² − |u|²(|m|² − r²)
//! cancels in f32 when a is far from a small corner radius (|m| ≫ r), putting contacts
//! up to 7e-5 off the surface and advanced particles outside the box; the GPU and the
//! CPU code now both solve about the line's point nearest the centre, and every CPU
//! contact, f32 or f64, is required to lie on the surface.

use crate::support;
use rand::{Rng, SeedableRng};
use rand_pcg::Pcg64;
use sphview::gpu::Context;
use sphview::gpu::collide::{Segment, collide};
use sphview::gpu::pipeline::{MAX_GROUPS, WORKGROUP, groups};
use sphview::gpu::prefix_sum::PrefixSum;
use sphview::gpu::shareable::Vec4;
use sphview::sim::container::{RoundedBox, WallResponse, restitution};
use sphview::sim::real::Vec3;
use wgpu::util::DeviceExt;

type V32 = Vec3<f32>;
type V64 = Vec3<f64>;

/// A random box as in tests/cpu/container.rs: lower corner in [−5, 5)³, sides in
/// [0.05, 4), corner radius a fraction in [0.01, 1) of half the shortest side.
struct Case {
    dim: u32,
    min: [f64; 3],
    max: [f64; 3],
    radius: f64,
}

impl Case {
    fn random(rng: &mut Pcg64, dim: u32) -> Self {
        let lo: [f64; 3] = std::array::from_fn(|_| rng.random_range(-5.0..5.0));
        let size: [f64; 3] = std::array::from_fn(|_| rng.random_range(0.05..4.0));
        let frac = rng.random_range(0.01..1.0);
        let shortest = size[..dim as usize].iter().copied().fold(f64::INFINITY, f64::min);
        Case { dim, min: lo, max: std::array::from_fn(|k| lo[k] + size[k]), radius: 0.5 * shortest * frac }
    }
    fn f64box(&self) -> RoundedBox<f64> {
        RoundedBox::new(self.dim, self.min, self.max, self.radius)
    }
    /// The box the GPU gets, as `gpu::params::Sim::new` rounds it.
    fn f32box(&self) -> RoundedBox<f32> {
        self.f64box().cast()
    }
    fn size(&self) -> f64 {
        (0..self.dim as usize).map(|k| self.max[k] - self.min[k]).fold(0.0, f64::max)
    }
    /// The largest coordinate magnitude of the box (the scale of f32 rounding).
    fn scale(&self) -> f64 {
        self.min.iter().chain(&self.max).map(|v| v.abs()).fold(1.0, f64::max)
    }
    /// Unit-cube coordinates u ∈ [0, 1]³ scaled by `spread` about the centre.
    fn at(&self, u: [f64; 3], spread: f64) -> V64 {
        let c = |k: usize| {
            let mid = 0.5 * (self.min[k] + self.max[k]);
            mid + (u[k] - 0.5) * (self.max[k] - self.min[k]) * spread
        };
        Vec3::new(c(0), c(1), if self.dim == 3 { c(2) } else { 0.0 })
    }
    /// A point inside in both precisions: shrunk towards the centre until it is.
    fn inside(&self, u: [f64; 3]) -> V32 {
        let (b64, b32) = (self.f64box(), self.f32box());
        let centre = self.at([0.5; 3], 1.0);
        let mut p = self.at(u, 1.0);
        while b64.sdf(p) > 0.0 || b32.sdf(p.cast()) > 0.0 {
            p = centre + (p - centre) * 0.9;
        }
        p.cast()
    }
}

/// One move a → a + v dt against one box.
struct Move {
    case: Case,
    a: V32,
    v: V32,
    dt: f32,
    xi: f64,
}

fn unit3(rng: &mut Pcg64) -> [f64; 3] {
    std::array::from_fn(|_| rng.random_range(0.0..1.0))
}

/// A tangent of the surface at `s` with normal `n` (in the plane in 2D).
fn tangent(dim: u32, n: V32, rng: &mut Pcg64) -> V32 {
    let mut r = V32::new(rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0));
    if dim == 2 {
        r.z = 0.0;
    }
    let t = r - n * r.dot(n);
    if t.norm() < 1e-3 { V32::new(-n.y, n.x, 0.0) } else { t / t.norm() }
}

/// The kinds of tests/cpu/container.rs, in turn: a inside and b anywhere (up to 2000 box
/// lengths away), centre to corner or edge, b = a, a on the surface with b = a, a
/// tangent move from the surface, b exactly on the surface, and 0.01 s steps at up to
/// 50 m/s.
fn random_move(rng: &mut Pcg64, dim: u32, kind: usize) -> Move {
    let case = Case::random(rng, dim);
    let xi = rng.random_range(0.0..0.99);
    let size = case.size() as f32;
    let a_in = case.inside(unit3(rng));
    // The exit from inside towards a far point, exact (f64) and rounded to f32: a
    // surface point within rounding.
    let surface = |rng: &mut Pcg64| {
        let far = case.at(unit3(rng), 3.0);
        case.f64box().intersect(a_in.cast(), far).map(|c| (c.point.cast(), c.normal.cast()))
    };
    let seg = |a: V32, b: V32| (a, b - a, 1.0f32);
    let (a, v, dt) = match kind {
        0 => {
            let spread = [1.2, 3.0, 2000.0][rng.random_range(0..3)];
            seg(a_in, case.at(unit3(rng), spread).cast())
        }
        1 => {
            let mask = rng.random_range(1usize..8);
            let u: [f64; 3] =
                std::array::from_fn(
                    |k| {
                        if mask >> k & 1 == 1 { f64::from(u8::from(rng.random_bool(0.5))) } else { 0.5 }
                    },
                );
            seg(case.at([0.5; 3], 1.0).cast(), case.at(u, 1.5).cast())
        }
        2 => seg(a_in, a_in),
        3 => match surface(rng) {
            Some((s, _)) => seg(s, s),
            None => seg(a_in, a_in),
        },
        4 => match surface(rng) {
            Some((s, n)) => seg(s, s + tangent(dim, n, rng) * (rng.random_range(0.01..0.3) * size)),
            None => seg(a_in, a_in),
        },
        5 => match surface(rng) {
            Some((s, _)) => seg(a_in, s),
            None => seg(a_in, a_in),
        },
        _ => {
            let mut v =
                V32::new(rng.random_range(-50.0..50.0), rng.random_range(-50.0..50.0), rng.random_range(-50.0..50.0));
            if dim == 2 {
                v.z = 0.0;
            }
            (a_in, v, 0.01)
        }
    };
    Move { case, a, v, dt, xi }
}

const KINDS: usize = 7;

fn segment(m: &Move) -> Segment {
    let b = m.case.f32box();
    let inner = b.half.map(|v| (v - b.radius).max(0.0));
    // The CPU's f32 pushback (RoundedBox::new), as gpu::params::Sim::new sets it.
    let pushback = f32::EPSILON * 16.0 * (b.centre.abs() + b.half).max_elem().max(1.0);
    Segment {
        centre: Vec4([b.centre.x, b.centre.y, b.centre.z, b.radius]),
        inner: Vec4([inner.x, inner.y, inner.z, pushback]),
        a: Vec4([m.a.x, m.a.y, m.a.z, restitution(m.xi) as f32]),
        v: Vec4([m.v.x, m.v.y, m.v.z, m.dt]),
    }
}

fn v3(Vec4(x): Vec4<f32>) -> V32 {
    V32::new(x[0], x[1], x[2])
}

fn angle(x: V64, y: V64) -> f64 {
    (x.dot(y) / (x.norm() * y.norm())).clamp(-1.0, 1.0).acos()
}

/// Largest |sdf| over the segment p → q (sampled), in f64.
fn hugs_surface(b: &RoundedBox<f64>, p: V64, q: V64) -> f64 {
    (0..=32).map(|i| b.sdf(p + (q - p) * (f64::from(i) / 32.0)).abs()).fold(0.0, f64::max)
}

/// Distance from p to the segment a → b.
fn off_segment(p: V64, a: V64, b: V64) -> f64 {
    let d = b - a;
    let t = if d.norm2() > 0.0 { ((p - a).dot(d) / d.norm2()).clamp(0.0, 1.0) } else { 0.0 };
    (a + d * t - p).norm()
}

/// Worst measured values, to state in the test's bounds.
#[derive(Debug, Default)]
struct Worst {
    point32: f64,
    point64: f64,
    normal32: f64,
    normal64: f64,
    ill_conditioned: usize,
    normal_own: f64,
    from_surface: usize,
    from_surface_point: f64,
    surface: f64,
    decision: f64,
    decisions_differ: usize,
    sdf_after: f64,
    speed_gain: f64,
    advance_pos: f64,
    advance_vel: f64,
    hits: usize,
}

fn collision_parity(dim: u32) {
    let Some(ctx) = support::gpu::context() else { return };
    let mut rng = Pcg64::seed_from_u64(0x5eed_0000 + u64::from(dim));
    let moves: Vec<Move> = (0..KINDS * 700).map(|i| random_move(&mut rng, dim, i % KINDS)).collect();
    let segments: Vec<Segment> = moves.iter().map(segment).collect();
    let out = collide(&ctx, dim, &segments).expect("collide dispatch");
    let mut w = Worst::default();
    for (i, (m, o)) in moves.iter().zip(&out).enumerate() {
        let (b32, b64) = (m.case.f32box(), m.case.f64box());
        let scale = m.case.scale();
        // f32's resolution of a position (16 ulps of the coordinates) over the corner
        // radius: how far a normal on the rounded part may turn from rounding alone.
        let fuzz = 1e-6 * scale / m.case.radius;
        let wall = WallResponse::<f32>::new(m.xi);
        let b = m.a + m.v * m.dt;
        let (a64, bb64) = (m.a.cast::<f64>(), b.cast::<f64>());
        let c32 = b32.intersect(m.a, b);
        let c64 = b64.intersect(a64, bb64);
        let (point, normal, pos, vel) = (v3(o.point), v3(o.normal), v3(o.pos), v3(o.vel));
        let ctx_msg = || {
            format!(
                "segment {i} (kind {}): a {:?} v {:?} dt {} box {:?}; GPU {o:?}; CPU f32 {c32:?} (sdf {:?}), f64 {c64:?} (sdf {:?})",
                i % KINDS,
                m.a,
                m.v,
                m.dt,
                b32,
                c32.map(|c| b64.sdf(c.point.cast())),
                c64.map(|c| b64.sdf(c.point))
            )
        };
        assert!(pos.is_finite() && vel.is_finite(), "NaN advance {o:?}, {}", ctx_msg());
        let gpu_hit = o.point.0[3] == 1.0;
        // The decision: where the CPU f32 code and the GPU disagree, b is within
        // rounding of the surface.
        let sdf_b = b64.sdf(bb64).abs();
        for cpu_hit in [c32.is_some(), c64.is_some()] {
            if gpu_hit != cpu_hit {
                w.decisions_differ += 1;
                w.decision = w.decision.max(sdf_b / scale);
                assert!(sdf_b <= 1e-6 * scale, "hit {gpu_hit} vs CPU {cpu_hit}, sdf(b) {sdf_b}, {}", ctx_msg());
            }
        }
        if gpu_hit {
            w.hits += 1;
            assert!(point.is_finite() && normal.is_finite(), "NaN contact {o:?}, {}", ctx_msg());
            let (p, n) = (point.cast::<f64>(), normal.cast::<f64>());
            assert!((n.norm() - 1.0).abs() < 1e-6, "normal not unit {n:?}, {}", ctx_msg());
            let on = b64.sdf(p).abs();
            w.surface = w.surface.max(on / scale);
            assert!(on <= 1e-6 * scale, "contact off the surface: sdf {on}, {}", ctx_msg());
            // Its normal is the sdf gradient at its point.
            let da = angle(n, b64.normal(p));
            let bound = 1e-5 + fuzz;
            w.normal_own = w.normal_own.max(da / bound);
            assert!(da <= bound, "normal {n:?} at {p:?}: {da} rad off, {}", ctx_msg());
            // From a surface point (a move along the surface), rounding decides whether
            // a counts as inside: if not, the code takes the surface point nearest to
            // b instead of the exit (RoundedBox::intersect). Either is right.
            if b64.sdf(a64).abs() <= 1e-6 * scale {
                let nearest = bb64 - b64.normal(bb64) * b64.sdf(bb64);
                let dist = (p - nearest).norm().min(off_segment(p, a64, bb64));
                w.from_surface += 1;
                w.from_surface_point = w.from_surface_point.max(dist / scale);
                assert!(dist <= 1e-5 * scale, "contact {p:?} neither the exit nor nearest b, {}", ctx_msg());
                continue;
            }
            for (c, worst_p, worst_n) in [
                (c32.map(|c| (c.point.cast::<f64>(), c.normal.cast::<f64>())), &mut w.point32, &mut w.normal32),
                (c64.map(|c| (c.point, c.normal)), &mut w.point64, &mut w.normal64),
            ] {
                let Some((cp, cn)) = c else { continue };
                // The CPU contact, f32 or f64, lies on the surface too (both use the
                // same non-cancelling corner roots as container.wgsl).
                assert!(b64.sdf(cp).abs() <= 1e-6 * scale, "CPU contact {cp:?} off the surface, {}", ctx_msg());
                let dp = (p - cp).norm();
                // A segment that runs along the surface has its exit anywhere along it
                // within rounding: then the GPU and CPU points may differ, both on the
                // surface, with the segment between them hugging it.
                if dp > 1e-5 * scale && hugs_surface(&b64, p, cp) <= 2e-6 * scale {
                    w.ill_conditioned += 1;
                    continue;
                }
                *worst_p = worst_p.max(dp / scale);
                assert!(dp <= 1e-5 * scale, "contact {p:?} vs CPU {cp:?}, {}", ctx_msg());
                // The normal turns by the point error over the corner radius.
                let da = angle(n, cn);
                let bound = 1e-5 + fuzz + 2.0 * dp / m.case.radius;
                *worst_n = worst_n.max(da / bound);
                assert!(da <= bound, "normal {n:?} vs CPU {cn:?}: {da} rad, {}", ctx_msg());
            }
        }
        // The advance: inside in f32, never faster, as the CPU f32 advance.
        let after = b32.sdf(pos);
        w.sdf_after = w.sdf_after.max(f64::from(after));
        assert!(after <= 0.0, "left the box: f32 sdf {after}, {}", ctx_msg());
        let speed = f64::from(m.v.norm());
        let gain = f64::from(vel.norm()) - speed;
        w.speed_gain = w.speed_gain.max(gain / speed.max(f64::MIN_POSITIVE));
        assert!(gain <= 4.0 * f64::from(f32::EPSILON) * speed, "speed grew by {gain}, {}", ctx_msg());
        if b64.sdf(a64).abs() <= 1e-6 * scale {
            continue;
        }
        if c32.is_some_and(|c| b64.sdf(c.point.cast()).abs() > 1e-6 * scale) {
            continue;
        }
        let (cpos, cvel) = b32.advance(&wall, m.a, m.v, m.dt);
        let dpos = (pos - cpos).cast::<f64>().norm();
        if dpos > 1e-5 * scale && hugs_surface(&b64, pos.cast(), cpos.cast()) <= 2e-6 * scale {
            continue;
        }
        w.advance_pos = w.advance_pos.max(dpos / scale);
        assert!(dpos <= 1e-5 * scale, "advance to {pos:?} vs CPU {cpos:?}, {}", ctx_msg());
        let dvel = (vel - cvel).cast::<f64>().norm();
        let vbound = 2.0 * speed * (1e-5 + fuzz + 2.0 * dpos / m.case.radius);
        w.advance_vel = w.advance_vel.max(dvel / vbound.max(f64::MIN_POSITIVE));
        assert!(dvel <= vbound, "advance velocity {vel:?} vs CPU {cvel:?}, {}", ctx_msg());
    }
    eprintln!("{dim}D: {} segments, {w:?}", moves.len());
    assert!(w.hits > moves.len() / 3, "too few contacts: {}", w.hits);
}

#[test]
fn collision_parity_on_random_segments_2d() {
    collision_parity(2);
}

#[test]
fn collision_parity_on_random_segments_3d() {
    collision_parity(3);
}

/// The scan on the GPU (in place).
fn gpu_scan(ctx: &Context, data: &[u32]) -> Vec<u32> {
    let buf = ctx.device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
        label: Some("scan data"),
        contents: bytemuck::cast_slice(data),
        usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC,
    });
    let scan = PrefixSum::new(ctx, &buf, data.len() as u32);
    let mut enc = ctx.device.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("scan") });
    {
        let mut pass =
            enc.begin_compute_pass(&wgpu::ComputePassDescriptor { label: Some("scan"), timestamp_writes: None });
        scan.encode(&mut pass);
    }
    ctx.queue.submit([enc.finish()]);
    let raw = ctx.read(&buf, 0, 4 * data.len() as u64).expect("readback");
    bytemuck::cast_slice(&raw).to_vec()
}

/// Random cell counts in 0..=max, scanned on the GPU and on the CPU: exactly equal.
fn check_scan(ctx: &Context, n: usize, max: u32, seed: u64) {
    let mut rng = Pcg64::seed_from_u64(seed);
    let data: Vec<u32> = (0..n).map(|_| rng.random_range(0..=max)).collect();
    let got = gpu_scan(ctx, &data);
    let mut sum = 0u32;
    for (i, (&x, &g)) in data.iter().zip(&got).enumerate() {
        assert_eq!(g, sum, "n = {n}: entry {i}");
        sum = sum.wrapping_add(x);
    }
}

#[test]
fn prefix_sum_is_exact_around_block_boundaries_and_at_10m() {
    let Some(ctx) = support::gpu::context() else { return };
    let b = WORKGROUP as usize;
    // The block scan without subgroups too, where the adapter has them (shaders/prefix_sum_sg.wgsl).
    let mut plain = sphview::gpu::Context::new().expect("second context");
    let both = plain.subgroups;
    plain.subgroups = false;
    let plain = std::sync::Arc::new(plain);
    // One level up to 256, two up to 65 536, three up to 16 777 216.
    for n in [1, 2, b - 1, b, b + 1, 2 * b - 1, 2 * b + 1, b * b - 1, b * b, b * b + 1, b * b + b + 1, 3 * b * b + 7] {
        check_scan(&ctx, n, 7, n as u64);
        if both {
            check_scan(&plain, n, 7, n as u64);
        }
    }
    check_scan(&ctx, 10_000_000, 15, 10);
}

#[test]
fn dispatches_beyond_65535_workgroups_are_split_over_y() {
    let Some(ctx) = support::gpu::context() else { return };
    let b = WORKGROUP;
    assert_eq!(groups(MAX_GROUPS * b), (MAX_GROUPS, 1));
    assert_eq!(groups(MAX_GROUPS * b + 1), (MAX_GROUPS, 2));
    // 65 537 workgroups at the first level (two rows of 65 535), 257 at the second:
    // every entry, in either row, is exact.
    let n = b * b * b + 1;
    assert_eq!(groups(n), (MAX_GROUPS, 2));
    check_scan(&ctx, n as usize, 3, 17);
}
