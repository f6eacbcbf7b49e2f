//! The CPU twins of the compute splats (shaders/view/footprint.wgsl and the passes that
//! use it), line for line: the water view's nearest view distance per pixel (inverted
//! f32 bits, 0 = no fluid) and thickness weights on the grid of half the picture's
//! resolution, in fixed point; the particles view's nearest distance and owner.

use crate::view::render::Globals;
use glam::{Mat4, Vec2, Vec3, Vec4, Vec4Swizzles};

/// `DEPTH_RADII` and `THICK_RADII` in water_splats.wgsl.
const DEPTH_RADII: f32 = 1.5;
const THICK_RADII: f32 = 3.0;
/// `THICK_UNIT` in water_uniform.wgsl.
pub const THICK_UNIT: f32 = 4096.0;

/// What the splats read: the globals' matrices and particle radius, the picture's size.
pub struct SplatView {
    view: Mat4,
    proj: Mat4,
    model: Mat4,
    radius: f32,
    size: [u32; 2],
}

impl SplatView {
    /// The view of a frame drawn with `g` at `size` pixels.
    pub fn new(g: &Globals, size: [u32; 2]) -> Self {
        let m = |m: &crate::gpu::shareable::Mat4x4| Mat4::from_cols_array_2d(&m.0);
        Self { view: m(&g.view), proj: m(&g.proj), model: m(&g.model), radius: g.ramp.0[3], size }
    }

    fn pixels(&self) -> Vec<u32> {
        vec![0; self.size[0] as usize * self.size[1] as usize]
    }
}

struct Footprint {
    centre: Vec2,
    half: f32,
    seen: bool,
}

fn footprint(v: &SplatView, c: Vec3, r: f32, front: f32, size: Vec2) -> Footprint {
    let q = v.proj * Vec4::new(c.x, c.y, c.z + front, 1.0);
    let e = v.proj * Vec4::new(c.x + r, c.y, c.z + front, 1.0);
    let px = Vec2::new(0.5 * (q.x / q.w + 1.0) * size.x, 0.5 * (1.0 - q.y / q.w) * size.y);
    let half = (0.5 * (e.x / e.w + 1.0) * size.x) - px.x;
    let z = q.z / q.w;
    Footprint { centre: px, half, seen: q.w > 0.0 && (0.0..=1.0).contains(&z) && half > 0.0 }
}

/// `span_lo`, `span_hi`: the grid's pixels a footprint covers, as ranges.
fn span(f: &Footprint, scale: f32, size: [i32; 2]) -> (std::ops::RangeInclusive<i32>, std::ops::RangeInclusive<i32>) {
    let lo = (f.centre - f.half) / scale - 0.5;
    let hi = (f.centre + f.half) / scale - 0.5;
    let x = (lo.x.ceil() as i32).max(0)..=(hi.x.floor() as i32).min(size[0] - 1);
    let y = (lo.y.ceil() as i32).max(0)..=(hi.y.floor() as i32).min(size[1] - 1);
    (x, y)
}

fn disc_uv(f: &Footprint, x: i32, y: i32, scale: f32) -> Vec2 {
    let at = scale * (Vec2::new(x as f32, y as f32) + 0.5);
    Vec2::new(at.x - f.centre.x, f.centre.y - at.y) / f.half
}

fn view_centre(v: &SplatView, p: [f32; 3]) -> Vec3 {
    (v.view * (v.model * Vec4::new(p[0], p[1], p[2], 1.0))).xyz()
}

fn sphere_distance(c: Vec3, r: f32, uv: Vec2) -> f32 {
    -(c.z + r * (1.0 - uv.dot(uv)).sqrt())
}

/// Calls `pixel(k, distance)` for each pixel of the picture (index `k`) that the sphere
/// of radius `r` about particle `p` covers with a positive view distance; returns the
/// pixels its square spans (`[x0, y0, x1, y1]`, inclusive), if any.
fn sphere_pixels(v: &SplatView, p: [f32; 3], r: f32, mut pixel: impl FnMut(usize, f32)) -> Option<[i32; 4]> {
    let size = v.size.map(|s| s as i32);
    let c = view_centre(v, p);
    let f = footprint(v, c, r, r, Vec2::new(v.size[0] as f32, v.size[1] as f32));
    if !f.seen {
        return None;
    }
    let (xs, ys) = span(&f, 1.0, size);
    let spanned = [*xs.start(), *ys.start(), *xs.end(), *ys.end()];
    for y in ys {
        for x in xs.clone() {
            let uv = disc_uv(&f, x, y, 1.0);
            if uv.dot(uv) <= 1.0 {
                let d = sphere_distance(c, r, uv);
                if d > 0.0 {
                    pixel((y * size[0] + x) as usize, d);
                }
            }
        }
    }
    (spanned[0] <= spanned[2] && spanned[1] <= spanned[3]).then_some(spanned)
}

/// `depth_splats` (water_splats.wgsl): per pixel of the picture, the largest `!bits` of
/// a sphere's view distance there.
pub fn depth_splats(v: &SplatView, pos: &[[f32; 3]]) -> Vec<u32> {
    let mut out = v.pixels();
    for &p in pos {
        sphere_pixels(v, p, DEPTH_RADII * v.radius, |k, d| out[k] = out[k].max(!d.to_bits()));
    }
    out
}

/// `thickness_splats` (water_splats.wgsl): per pixel of the half-resolution grid, the
/// sum of the particles' Gaussian weights (σ one radius, at least one grid pixel) in
/// units of 1/[`THICK_UNIT`].
pub fn thickness_splats(v: &SplatView, pos: &[[f32; 3]]) -> Vec<u32> {
    let size = super::water::thickness_size(v.size).map(|s| s as i32);
    let mut out = vec![0u32; (size[0] * size[1]) as usize];
    for &p in pos {
        let c = view_centre(v, p);
        let mut f = footprint(v, c, THICK_RADII * v.radius, 0.0, Vec2::new(v.size[0] as f32, v.size[1] as f32));
        if !f.seen {
            continue;
        }
        let sigma = (f.half / THICK_RADII).max(2.0);
        let peak = (f.half / (THICK_RADII * sigma)).powf(2.0);
        f.half = THICK_RADII * sigma;
        let (xs, ys) = span(&f, 2.0, size);
        for y in ys {
            for x in xs.clone() {
                let uv = disc_uv(&f, x, y, 2.0);
                let d2 = uv.dot(uv);
                if d2 <= 1.0 {
                    let k = (y * size[0] + x) as usize;
                    out[k] = out[k].wrapping_add((peak * (-4.5 * d2).exp() * THICK_UNIT + 0.5) as u32);
                }
            }
        }
    }
    out
}

/// What the particles view's splats find: per pixel the largest `!bits` of a particle's
/// sphere's view distance there and the last particle (in index order) whose distance
/// that is (`u32::MAX` where none is); the bounds of the pixels the spheres' squares span
/// as `[!x0, !y0, x1, y1]` (all 0 when none).
pub struct ImpostorSplats {
    pub bits: Vec<u32>,
    pub owner: Vec<u32>,
    pub bounds: [u32; 4],
}

/// `impostor_depth` then `impostor_owner` (impostor_splats.wgsl).
pub fn impostor_splats(v: &SplatView, pos: &[[f32; 3]]) -> ImpostorSplats {
    let mut bits = v.pixels();
    let mut bounds = [0u32; 4];
    for &p in pos {
        if let Some(s) = sphere_pixels(v, p, v.radius, |k, d| bits[k] = bits[k].max(!d.to_bits())) {
            let b = [!(s[0] as u32), !(s[1] as u32), s[2] as u32, s[3] as u32];
            bounds.iter_mut().zip(b).for_each(|(m, b)| *m = (*m).max(b));
        }
    }
    let mut owner = vec![u32::MAX; bits.len()];
    for (i, &p) in pos.iter().enumerate() {
        sphere_pixels(v, p, v.radius, |k, d| {
            if bits[k] == !d.to_bits() {
                owner[k] = i as u32;
            }
        });
    }
    ImpostorSplats { bits, owner, bounds }
}
