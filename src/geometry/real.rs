//! The float type the shading functions are written over, and a small 3-vector.
//!
//! Every closed form in [`crate::shading`] is generic over [`Real`], so the same
//! code runs in `f64` (the oracle) and in `f32` (what the GPU shaders compute).
//! Running a method in `f32` on the CPU tells its single-precision error before
//! the method reaches a shader. The public `f64` API takes `glam::DVec3`; the
//! generic core uses [`V3`], which converts from `DVec3` and `Vec3`.

use glam::{DVec3, Vec3};
use num_traits::{Float, FloatConst};
use std::fmt::Debug;
use std::ops::{Add, AddAssign, Mul, Neg, Sub};

/// A floating-point type the shading code can run in: `f32` or `f64`.
pub trait Real: Float + FloatConst + Debug + AddAssign + Send + Sync + 'static {
    /// Converts an `f64` constant (rounding to nearest).
    fn c(x: f64) -> Self;
    /// Widens to `f64` (exact for both implementors).
    fn to_f64(self) -> f64;
}

impl Real for f32 {
    #[inline]
    fn c(x: f64) -> Self {
        x as f32
    }
    #[inline]
    fn to_f64(self) -> f64 {
        self as f64
    }
}

impl Real for f64 {
    #[inline]
    fn c(x: f64) -> Self {
        x
    }
    #[inline]
    fn to_f64(self) -> f64 {
        self
    }
}

/// A 3-vector over [`Real`], the generic twin of GLSL's `vec3`.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct V3<T> {
    pub x: T,
    pub y: T,
    pub z: T,
}

impl<T: Real> V3<T> {
    #[inline]
    pub fn new(x: T, y: T, z: T) -> Self {
        V3 { x, y, z }
    }
    #[inline]
    pub fn zero() -> Self {
        V3::new(T::zero(), T::zero(), T::zero())
    }
    /// Rounds an `f64` vector to this precision.
    #[inline]
    pub fn from_d(v: DVec3) -> Self {
        V3::new(T::c(v.x), T::c(v.y), T::c(v.z))
    }
    #[inline]
    pub fn to_d(self) -> DVec3 {
        DVec3::new(self.x.to_f64(), self.y.to_f64(), self.z.to_f64())
    }
    #[inline]
    pub fn dot(self, o: Self) -> T {
        self.x * o.x + self.y * o.y + self.z * o.z
    }
    #[inline]
    pub fn cross(self, o: Self) -> Self {
        V3::new(
            self.y * o.z - self.z * o.y,
            self.z * o.x - self.x * o.z,
            self.x * o.y - self.y * o.x,
        )
    }
    #[inline]
    pub fn length(self) -> T {
        self.dot(self).sqrt()
    }
    #[inline]
    pub fn length_squared(self) -> T {
        self.dot(self)
    }
    /// Unit vector; the zero vector stays zero (callers guard degenerate input).
    #[inline]
    pub fn normalize_or_zero(self) -> Self {
        let l = self.length();
        if l > T::zero() {
            self * (T::one() / l)
        } else {
            V3::zero()
        }
    }
    #[inline]
    pub fn is_finite(self) -> bool {
        self.x.is_finite() && self.y.is_finite() && self.z.is_finite()
    }
}

impl From<Vec3> for V3<f32> {
    fn from(v: Vec3) -> Self {
        V3::new(v.x, v.y, v.z)
    }
}

impl From<DVec3> for V3<f64> {
    fn from(v: DVec3) -> Self {
        V3::new(v.x, v.y, v.z)
    }
}

impl<T: Real> Add for V3<T> {
    type Output = Self;
    #[inline]
    fn add(self, o: Self) -> Self {
        V3::new(self.x + o.x, self.y + o.y, self.z + o.z)
    }
}

impl<T: Real> Sub for V3<T> {
    type Output = Self;
    #[inline]
    fn sub(self, o: Self) -> Self {
        V3::new(self.x - o.x, self.y - o.y, self.z - o.z)
    }
}

impl<T: Real> Mul<T> for V3<T> {
    type Output = Self;
    #[inline]
    fn mul(self, k: T) -> Self {
        V3::new(self.x * k, self.y * k, self.z * k)
    }
}

impl<T: Real> Neg for V3<T> {
    type Output = Self;
    #[inline]
    fn neg(self) -> Self {
        V3::new(-self.x, -self.y, -self.z)
    }
}
