//! The rounded-box container and the damped-spring wall response (docs/model.md, walls).
//!
//! The box is analytic, not made of particles. It is the set where
//! `sdf(p) = ‖max(q, 0)‖ + min(max_k q_k, 0) − r ≤ 0`, `q = |p − c| − (half − r)`.
//! Equivalently it is the union of simple convex pieces: the inner box grown by `r`
//! along each axis (slabs), the edge cylinders and the corner spheres. Because the
//! whole shape is convex and the segment start `a` is inside, the segment's exit point
//! is the largest exit parameter over the pieces — an exact intersection with no
//! region codes (the thesis's version of this has sign bugs).

use super::real::{Real, Vec3};

/// An axis-aligned box with rounded edges and corners, in 2D (x, y) or 3D.
#[derive(Clone, Copy, Debug)]
pub struct RoundedBox<R> {
    pub dim: u32,
    pub centre: Vec3<R>,
    /// Half extents of the outer box.
    pub half: Vec3<R>,
    /// Corner and edge radius, 0 ≤ r ≤ min(half).
    pub radius: R,
    /// Half extents of the inner (sharp) box, half − r.
    inner: Vec3<R>,
    /// How far a particle is put back inside the surface after a contact: a few ulps of
    /// the largest coordinate, so that the stored position has sdf ≤ 0 in precision R.
    pushback: R,
}

/// Where a step segment leaves the container.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Contact<R> {
    /// The exit point, on the surface.
    pub point: Vec3<R>,
    /// The unit outward normal there (the normalised sdf gradient).
    pub normal: Vec3<R>,
}

impl<R: Real> RoundedBox<R> {
    pub fn new(dim: u32, min: [f64; 3], max: [f64; 3], radius: f64) -> Self {
        let c = |k: usize| 0.5 * (min[k] + max[k]);
        let hh = |k: usize| 0.5 * (max[k] - min[k]);
        let centre = Vec3::from_f64([c(0), c(1), if dim == 2 { 0.0 } else { c(2) }]);
        let half = Vec3::from_f64([hh(0), hh(1), if dim == 2 { 0.0 } else { hh(2) }]);
        let r = R::c(radius);
        let inner = half.map(|v: R| (v - r).max(R::zero()));
        let scale = (centre.abs() + half).max_elem().max(R::one());
        Self { dim, centre, half, radius: r, inner, pushback: R::epsilon() * R::c(16.0) * scale }
    }

    /// Same box in another precision.
    pub fn cast<S: Real>(&self) -> RoundedBox<S> {
        let (lo, hi) = self.bounds();
        RoundedBox::new(self.dim, lo, hi, self.radius.f64())
    }

    /// The outer box's lower and upper corners.
    pub fn bounds(&self) -> ([f64; 3], [f64; 3]) {
        ((self.centre - self.half).to_f64(), (self.centre + self.half).to_f64())
    }

    /// Half extents of the inner (sharp) box, half − r.
    pub fn inner(&self) -> Vec3<R> {
        self.inner
    }

    /// How far a particle is put back inside after a contact.
    pub fn pushback(&self) -> R {
        self.pushback
    }

    fn axes(&self) -> usize {
        self.dim as usize
    }

    /// q = |p − c| − (half − r), per axis (z = −∞-like 0 in 2D is never used).
    fn q(&self, p: Vec3<R>) -> [R; 3] {
        let d = (p - self.centre).abs().to_array();
        let e = self.inner.to_array();
        [d[0] - e[0], d[1] - e[1], d[2] - e[2]]
    }

    /// Signed distance: negative inside, zero on the surface.
    pub fn sdf(&self, p: Vec3<R>) -> R {
        let q = self.q(p);
        let mut outside = R::zero();
        let mut max_q = R::neg_infinity();
        for &qk in &q[..self.axes()] {
            let o = qk.max(R::zero());
            outside = outside + o * o;
            max_q = max_q.max(qk);
        }
        outside.sqrt() + max_q.min(R::zero()) - self.radius
    }

    /// True when `p` is inside or on the surface.
    pub fn contains(&self, p: Vec3<R>) -> bool {
        self.sdf(p) <= R::zero()
    }

    /// The unit gradient of the sdf (the outward normal on the surface). Defined
    /// everywhere: inside the inner box it is the normal of the nearest face.
    pub fn normal(&self, p: Vec3<R>) -> Vec3<R> {
        let q = self.q(p);
        let rel = (p - self.centre).to_array();
        let sign = |k: usize| {
            if rel[k] < R::zero() { -R::one() } else { R::one() }
        };
        let mut g = [R::zero(); 3];
        let mut len2 = R::zero();
        for k in 0..self.axes() {
            g[k] = q[k].max(R::zero()) * sign(k);
            len2 = len2 + g[k] * g[k];
        }
        if len2 > R::zero() {
            let inv = R::one() / len2.sqrt();
            return Vec3::new(g[0] * inv, g[1] * inv, g[2] * inv);
        }
        let k = (0..self.axes()).fold(0, |best, k| if q[k] > q[best] { k } else { best });
        let mut n = [R::zero(); 3];
        n[k] = sign(k);
        Vec3::from_array(n)
    }

    /// The point where the segment `a → b` leaves the container, or `None` when `b` is
    /// inside (by convexity the whole segment then is). `a` must be inside or on the
    /// surface; should rounding have left it a hair outside, the contact is the surface
    /// point nearest to `b`.
    pub fn intersect(&self, a: Vec3<R>, b: Vec3<R>) -> Option<Contact<R>> {
        if self.sdf(b) <= R::zero() {
            return None;
        }
        let d = b - a;
        let point = match self.exit_parameter(a, d) {
            Some(t) => a + d * t.max(R::zero()).min(R::one()),
            None => b - self.normal(b) * self.sdf(b),
        };
        Some(Contact { point, normal: self.normal(point) })
    }

    /// The largest t at which the line a + t d is inside one of the convex pieces.
    fn exit_parameter(&self, a: Vec3<R>, d: Vec3<R>) -> Option<R> {
        let n = self.axes();
        let (a, d) = ((a - self.centre).to_array(), d.to_array());
        let (e, r) = (self.inner.to_array(), self.radius);
        let mut best: Option<R> = None;
        let mut take = |iv: Option<(R, R)>| {
            if let Some((lo, hi)) = iv
                && lo <= hi
            {
                best = Some(best.map_or(hi, |b: R| b.max(hi)));
            }
        };
        // Slabs: the inner box grown by r along one axis.
        for k in 0..n {
            let mut ext = e;
            ext[k] = e[k] + r;
            take(box_interval(n, &a, &d, &ext, &[true; 3]));
        }
        // Corner spheres (3D) or circles (2D), at the inner box's corners.
        for corner in 0..(1usize << n) {
            let s = |k: usize| if corner >> k & 1 == 1 { e[k] } else { -e[k] };
            let m = [a[0] - s(0), a[1] - s(1), a[2] - s(2)];
            take(round_interval(&m[..n], &d[..n], r));
        }
        // Edge cylinders (3D only): along axis k, at the corners of the other two axes.
        if n == 3 {
            for k in 0..3 {
                let (i, j) = ((k + 1) % 3, (k + 2) % 3);
                for corner in 0..4usize {
                    let si = if corner & 1 == 1 { e[i] } else { -e[i] };
                    let sj = if corner & 2 == 2 { e[j] } else { -e[j] };
                    let m = [a[i] - si, a[j] - sj];
                    let disc = round_interval(&m, &[d[i], d[j]], r);
                    let mut only_k = [false; 3];
                    only_k[k] = true;
                    let along = box_interval(3, &a, &d, &e, &only_k);
                    take(intersect_intervals(disc, along));
                }
            }
        }
        best
    }
}

/// The parameter interval where a + t d lies in the centred box |x_k| ≤ ext_k, over the
/// axes selected by `use_axis`. `None` when empty.
fn box_interval<R: Real>(n: usize, a: &[R; 3], d: &[R; 3], ext: &[R; 3], use_axis: &[bool; 3]) -> Option<(R, R)> {
    let (mut lo, mut hi) = (R::neg_infinity(), R::infinity());
    for k in (0..n).filter(|&k| use_axis[k]) {
        if d[k] == R::zero() {
            if a[k].abs() > ext[k] {
                return None;
            }
            continue;
        }
        let t1 = (-ext[k] - a[k]) / d[k];
        let t2 = (ext[k] - a[k]) / d[k];
        lo = lo.max(t1.min(t2));
        hi = hi.min(t1.max(t2));
    }
    (lo <= hi).then_some((lo, hi))
}

/// The parameter interval where |m + t u| ≤ r (a disc, ball or cylinder cross-section).
fn round_interval<R: Real>(m: &[R], u: &[R], r: R) -> Option<(R, R)> {
    let dot = |x: &[R], y: &[R]| x.iter().zip(y).fold(R::zero(), |s, (&p, &q)| s + p * q);
    let qa = dot(u, u);
    if qa == R::zero() {
        return (dot(m, m) <= r * r).then_some((R::neg_infinity(), R::infinity()));
    }
    // The roots of |u|² t² + 2 (m·u) t + |m|² − r² = 0 about the line's point nearest the
    // centre, m + tc u with tc = −m·u/|u|²: tc ± √((r² − |f|²)/|u|²), f = m + tc u. The
    // textbook discriminant (m·u)² − |u|²(|m|² − r²) (which the thesis also writes
    // wrongly) cancels |m|² against (m·u)²/|u|² and, in f32, loses r² when |m| ≫ r: a
    // contact with a small corner then lands outside. The shader does the same.
    let tc = -dot(m, u) / qa;
    let mut f2 = R::zero();
    for (&mk, &uk) in m.iter().zip(u) {
        let fk = mk + uk * tc;
        f2 = f2 + fk * fk;
    }
    let h = r * r - f2;
    if h < R::zero() {
        return None;
    }
    let s = (h / qa).sqrt();
    Some((tc - s, tc + s))
}

fn intersect_intervals<R: Real>(x: Option<(R, R)>, y: Option<(R, R)>) -> Option<(R, R)> {
    let ((a, b), (c, d)) = (x?, y?);
    let (lo, hi) = (a.max(c), b.min(d));
    (lo <= hi).then_some((lo, hi))
}

/// The wall as a damped spring: how much of the normal velocity survives one contact.
#[derive(Clone, Copy, Debug)]
pub struct WallResponse<R> {
    /// e^(−πξ/√(1−ξ²)), precomputed once (docs/model.md, walls).
    pub factor: R,
}

impl<R: Real> WallResponse<R> {
    /// From the damping ratio ξ ∈ [0, 1).
    pub fn new(damping_ratio: f64) -> Self {
        Self { factor: R::c(restitution(damping_ratio)) }
    }

    /// The velocity after the contact: the tangential part is kept, the outward normal
    /// part is reversed and scaled by the factor. An inward velocity is left alone.
    #[inline]
    pub fn respond(&self, v: Vec3<R>, n: Vec3<R>) -> Vec3<R> {
        let vn = v.dot(n);
        if vn <= R::zero() {
            return v;
        }
        v - n * (vn * (R::one() + self.factor))
    }
}

/// e^(−rπ/ω) for the damped spring m x'' + b x' + K x = 0 with b = 2ξ√(mK); m and K
/// cancel: it is e^(−πξ/√(1−ξ²)).
pub fn restitution(damping_ratio: f64) -> f64 {
    let xi = damping_ratio;
    (-std::f64::consts::PI * xi / (1.0 - xi * xi).sqrt()).exp()
}

impl<R: Real> RoundedBox<R> {
    /// Moves a particle from `a` by the step velocity `v` over `dt`, colliding with the
    /// wall: returns the new position and velocity.
    #[inline]
    pub fn advance(&self, wall: &WallResponse<R>, a: Vec3<R>, v: Vec3<R>, dt: R) -> (Vec3<R>, Vec3<R>) {
        let b = a + v * dt;
        match self.intersect(a, b) {
            None => (b, v),
            Some(c) => (c.point - c.normal * self.pushback, wall.respond(v, c.normal)),
        }
    }
}
