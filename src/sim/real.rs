//! Floating-point precision and the small 3-vector the CPU reference is written in.
//!
//! The solver is generic over `f32` (what the GPU computes in) and `f64` (the reference
//! used to measure GPU error). 2D scenes use the same vector with `z = 0`: every force
//! has a zero z component in 2D, so z stays exactly zero.

use std::fmt::{Debug, Display};
use std::iter::Sum;
use std::ops::{Add, AddAssign, Div, Mul, Neg, Sub, SubAssign};

/// A floating-point type the reference solver can run in.
pub trait Real:
    num_traits::Float + num_traits::FloatConst + Default + Debug + Display + Sum + Send + Sync + 'static
{
    /// Converts an `f64` constant or parameter to this precision.
    fn c(x: f64) -> Self;
    /// Widens to `f64` for reports and comparisons.
    fn f64(self) -> f64;
    /// Name shown in reports (`"f32"` or `"f64"`).
    const NAME: &'static str;
}

impl Real for f32 {
    fn c(x: f64) -> Self {
        x as f32
    }
    fn f64(self) -> f64 {
        self as f64
    }
    const NAME: &'static str = "f32";
}

impl Real for f64 {
    fn c(x: f64) -> Self {
        x
    }
    fn f64(self) -> f64 {
        self
    }
    const NAME: &'static str = "f64";
}

/// A 3-vector in precision `R`.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[repr(C)]
pub struct Vec3<R> {
    pub x: R,
    pub y: R,
    pub z: R,
}

impl<R: Real> Vec3<R> {
    pub const fn new(x: R, y: R, z: R) -> Self {
        Self { x, y, z }
    }
    pub fn zero() -> Self {
        Self::splat(R::zero())
    }
    pub fn splat(v: R) -> Self {
        Self::new(v, v, v)
    }
    pub fn from_f64(v: [f64; 3]) -> Self {
        Self::new(R::c(v[0]), R::c(v[1]), R::c(v[2]))
    }
    pub fn to_f64(self) -> [f64; 3] {
        [self.x.f64(), self.y.f64(), self.z.f64()]
    }
    pub fn to_array(self) -> [R; 3] {
        [self.x, self.y, self.z]
    }
    pub fn from_array(a: [R; 3]) -> Self {
        Self::new(a[0], a[1], a[2])
    }
    pub fn dot(self, o: Self) -> R {
        self.x * o.x + self.y * o.y + self.z * o.z
    }
    pub fn norm2(self) -> R {
        self.dot(self)
    }
    pub fn norm(self) -> R {
        self.norm2().sqrt()
    }
    /// Component-wise map.
    pub fn map(self, f: impl Fn(R) -> R) -> Self {
        Self::new(f(self.x), f(self.y), f(self.z))
    }
    /// Component-wise combination with another vector.
    pub fn zip(self, o: Self, f: impl Fn(R, R) -> R) -> Self {
        Self::new(f(self.x, o.x), f(self.y, o.y), f(self.z, o.z))
    }
    pub fn abs(self) -> Self {
        self.map(R::abs)
    }
    pub fn max_elem(self) -> R {
        self.x.max(self.y).max(self.z)
    }
    pub fn is_finite(self) -> bool {
        self.x.is_finite() && self.y.is_finite() && self.z.is_finite()
    }
    /// Converts to another precision.
    pub fn cast<S: Real>(self) -> Vec3<S> {
        Vec3::new(S::c(self.x.f64()), S::c(self.y.f64()), S::c(self.z.f64()))
    }
}

impl<R: Real> Add for Vec3<R> {
    type Output = Self;
    fn add(self, o: Self) -> Self {
        Self::new(self.x + o.x, self.y + o.y, self.z + o.z)
    }
}
impl<R: Real> Sub for Vec3<R> {
    type Output = Self;
    fn sub(self, o: Self) -> Self {
        Self::new(self.x - o.x, self.y - o.y, self.z - o.z)
    }
}
impl<R: Real> Mul<R> for Vec3<R> {
    type Output = Self;
    fn mul(self, s: R) -> Self {
        Self::new(self.x * s, self.y * s, self.z * s)
    }
}
impl<R: Real> Div<R> for Vec3<R> {
    type Output = Self;
    fn div(self, s: R) -> Self {
        Self::new(self.x / s, self.y / s, self.z / s)
    }
}
impl<R: Real> Neg for Vec3<R> {
    type Output = Self;
    fn neg(self) -> Self {
        Self::new(-self.x, -self.y, -self.z)
    }
}
impl<R: Real> AddAssign for Vec3<R> {
    fn add_assign(&mut self, o: Self) {
        *self = *self + o;
    }
}
impl<R: Real> SubAssign for Vec3<R> {
    fn sub_assign(&mut self, o: Self) {
        *self = *self - o;
    }
}
