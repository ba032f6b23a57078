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

/// `atan2(y, x)` for `y >= 0`, in `[0, pi]`, as the shaders compute it
/// (their `atan_pos`: llvmpipe's own `atan` is off by up to ~1e-6 relative,
/// which the closed forms' edge sums amplify where they cancel): range
/// reduction to `|u| <= tan(pi/12)`, then the Taylor series to `u^11`.
pub fn atan_pos<T: Real>(y: T, x: T) -> T {
    let ax = x.abs();
    if !(y > T::zero()) {
        return if x < T::zero() { T::PI() } else { T::zero() };
    }
    let swap = y > ax;
    let t = if swap { ax / y } else { y / ax };
    let reduced = t > T::c(0.267_949_192_431_122_7);
    let s3 = T::c(3f64.sqrt());
    let u = if reduced {
        (t * s3 - T::one()) / (t + s3)
    } else {
        t
    };
    let u2 = u * u;
    let c = |x: f64| T::c(x);
    let mut r = u
        * (T::one()
            + u2 * (c(-1.0 / 3.0)
                + u2 * (c(0.2) + u2 * (c(-1.0 / 7.0) + u2 * (c(1.0 / 9.0) - u2 / c(11.0))))));
    if reduced {
        r += T::PI() / c(6.0);
    }
    if swap {
        r = T::FRAC_PI_2() - r;
    }
    if x < T::zero() {
        r = T::PI() - r;
    }
    r
}

/// `atan2(y, x)` in `[-pi, pi]` by [`atan_pos`] (the shaders' `atan2_`).
pub fn atan2_<T: Real>(y: T, x: T) -> T {
    let r = atan_pos(y.abs(), x);
    if y < T::zero() { -r } else { r }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn atan_pos_is_within_a_few_ulp_of_atan2() {
        // Over angles 1e-30 .. pi in f32, against f64 atan2 of the same f32
        // inputs: the shaders' atan_pos within 2.5e-7 relative.
        let mut worst = 0.0f64;
        for i in 0..20000 {
            let th = std::f64::consts::PI * (i as f64 + 0.5) / 20000.0;
            for scale in [1e-30f64, 1e-3, 1.0, 1e20] {
                let (y, x) = ((th.sin() * scale) as f32, (th.cos() * scale) as f32);
                let want = (y as f64).atan2(x as f64);
                let got = atan_pos(y, x) as f64;
                worst = worst.max((got - want).abs() / want);
                assert_eq!(atan2_(-y, x), -atan_pos(y, x));
            }
            let small = 1e-7 * (i as f64 + 1.0);
            let got = atan_pos(small as f32, 1.0f32) as f64;
            worst = worst.max((got - (small as f32 as f64).atan()).abs() / small);
        }
        assert!(worst < 2.5e-7, "worst relative error {worst:e}");
    }
}
