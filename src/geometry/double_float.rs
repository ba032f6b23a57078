//! Double-float arithmetic: a value as an unevaluated sum `hi + lo` of two
//! floats, about twice the working precision, by Knuth's TwoSum and
//! Dekker's product with Veltkamp's split (Dekker 1971, "A floating-point
//! technique for extending the available precision"). No fused multiply-add
//! is needed (llvmpipe does not fuse), and a fused one changes nothing: every
//! partial product of the split halves is exact. The shaders use it on the
//! ill-conditioned path only, for the triple products that place a point
//! against a light's plane and edges (docs/math.md section 2.1). Twins of
//! the shader's `df_*` functions (`shaders/inc/common.glsl`).

use super::real::{Real, V3};

/// `hi + lo`, `|lo|` at most about an ulp of `hi`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Df<T> {
    pub hi: T,
    pub lo: T,
}

/// A 3-vector of double-floats.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DfV3<T> {
    pub hi: V3<T>,
    pub lo: V3<T>,
}

impl<T: Real> Df<T> {
    /// The value, rounded to the working precision.
    pub fn value(self) -> T {
        self.hi + self.lo
    }
}

/// `a + b` exactly (Knuth's TwoSum).
pub fn df_two_sum<T: Real>(a: T, b: T) -> Df<T> {
    let s = a + b;
    let bb = s - a;
    Df {
        hi: s,
        lo: (a - (s - bb)) + (b - bb),
    }
}

/// Veltkamp's split of `a` into two halves of half the mantissa each, so
/// that their products are exact: `2^12 + 1` in f32, `2^27 + 1` in f64.
pub fn df_split<T: Real>(a: T) -> (T, T) {
    let factor = if T::epsilon().to_f64() > 1e-10 {
        4097.0
    } else {
        134_217_729.0
    };
    let c = T::c(factor) * a;
    let hi = c - (c - a);
    (hi, a - hi)
}

/// `a * b` exactly (Dekker's product).
pub fn df_two_prod<T: Real>(a: T, b: T) -> Df<T> {
    let p = a * b;
    let (ah, al) = df_split(a);
    let (bh, bl) = df_split(b);
    Df {
        hi: p,
        lo: ((ah * bh - p) + ah * bl + al * bh) + al * bl,
    }
}

/// `a + b`, to about twice the working precision.
pub fn df_add<T: Real>(a: Df<T>, b: Df<T>) -> Df<T> {
    let s = df_two_sum(a.hi, b.hi);
    Df {
        hi: s.hi,
        lo: s.lo + (a.lo + b.lo),
    }
}

/// `a * b` of a double-float and a float.
pub fn df_mul_f<T: Real>(a: Df<T>, b: T) -> Df<T> {
    let p = df_two_prod(a.hi, b);
    Df {
        hi: p.hi,
        lo: p.lo + a.lo * b,
    }
}

/// `a * b` of two double-floats.
pub fn df_mul<T: Real>(a: Df<T>, b: Df<T>) -> Df<T> {
    let p = df_two_prod(a.hi, b.hi);
    Df {
        hi: p.hi,
        lo: p.lo + (a.hi * b.lo + a.lo * b.hi),
    }
}

fn neg<T: Real>(a: Df<T>) -> Df<T> {
    Df {
        hi: -a.hi,
        lo: -a.lo,
    }
}

/// `a + b` of two float vectors, exactly.
pub fn df_vec_sum<T: Real>(a: V3<T>, b: V3<T>) -> DfV3<T> {
    let (x, y, z) = (
        df_two_sum(a.x, b.x),
        df_two_sum(a.y, b.y),
        df_two_sum(a.z, b.z),
    );
    DfV3 {
        hi: V3::new(x.hi, y.hi, z.hi),
        lo: V3::new(x.lo, y.lo, z.lo),
    }
}

/// `a + b` of a double-float vector and a float vector.
pub fn df_vec_add<T: Real>(a: DfV3<T>, b: V3<T>) -> DfV3<T> {
    let s = df_vec_sum(a.hi, b);
    DfV3 {
        hi: s.hi,
        lo: s.lo + a.lo,
    }
}

/// `v + e k` of a double-float vector, a float vector and a float, the
/// products exact.
pub fn df_vec_mul_add<T: Real>(v: DfV3<T>, e: V3<T>, k: T) -> DfV3<T> {
    let c = |i: usize, ei: T| df_add(at(v, i), df_two_prod(ei, k));
    from3([c(0, e.x), c(1, e.y), c(2, e.z)])
}

fn at<T: Real>(v: DfV3<T>, i: usize) -> Df<T> {
    let pick = |w: V3<T>| [w.x, w.y, w.z][i];
    Df {
        hi: pick(v.hi),
        lo: pick(v.lo),
    }
}

fn from3<T: Real>(c: [Df<T>; 3]) -> DfV3<T> {
    DfV3 {
        hi: V3::new(c[0].hi, c[1].hi, c[2].hi),
        lo: V3::new(c[0].lo, c[1].lo, c[2].lo),
    }
}

/// `a x b` of two float vectors, to about twice the working precision.
pub fn df_cross<T: Real>(a: V3<T>, b: V3<T>) -> DfV3<T> {
    let m = |p: T, q: T, r: T, s: T| df_add(df_two_prod(p, q), neg(df_two_prod(r, s)));
    from3([
        m(a.y, b.z, a.z, b.y),
        m(a.z, b.x, a.x, b.z),
        m(a.x, b.y, a.y, b.x),
    ])
}

/// `a x b` of a double-float vector and a float vector.
pub fn df_cross_f<T: Real>(a: DfV3<T>, b: V3<T>) -> DfV3<T> {
    let (ax, ay, az) = (at(a, 0), at(a, 1), at(a, 2));
    let m = |p: Df<T>, q: T, r: Df<T>, s: T| df_add(df_mul_f(p, q), neg(df_mul_f(r, s)));
    from3([
        m(ay, b.z, az, b.y),
        m(az, b.x, ax, b.z),
        m(ax, b.y, ay, b.x),
    ])
}

/// `a . b` of two double-float vectors.
pub fn df_dot<T: Real>(a: DfV3<T>, b: DfV3<T>) -> Df<T> {
    let t = |i: usize| df_mul(at(a, i), at(b, i));
    df_add(df_add(t(0), t(1)), t(2))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn products_and_sums_are_exact_in_f32() {
        // The exact value of each f32 operation fits in f64.
        let xs = [1.0f32 / 3.0, -7.123_456_7e3, 2.5e-6, 1.0 + f32::EPSILON];
        for &a in &xs {
            for &b in &xs {
                let p = df_two_prod(a, b);
                assert_eq!(p.hi as f64 + p.lo as f64, a as f64 * b as f64);
                let s = df_two_sum(a, b);
                assert_eq!(s.hi as f64 + s.lo as f64, a as f64 + b as f64);
            }
        }
    }

    #[test]
    fn a_triple_product_that_cancels_keeps_f32_precision_of_itself() {
        // det(e1, e2, v) for v nearly in the plane of e1 and e2: plain f32
        // loses eps |v| |e1 x e2| absolutely; the double-float one is right
        // to f32 precision of the (1e-6 smaller) result.
        let e1 = V3::new(0.9f32, 0.31, -0.2);
        let e2 = V3::new(-0.17f32, 1.3, 0.45);
        let d = df_cross(e1, e2);
        let v0 = e1 * 0.77 + e2 * -1.9;
        let n = d.hi * (1.0 / d.hi.length());
        let v = v0 + n * 1e-6;
        let vd = df_vec_sum(v, V3::zero());
        let got = df_dot(vd, d).value() as f64;
        let (e1d, e2d, vdd) = (e1.to_d(), e2.to_d(), v.to_d());
        let want = e1d.cross(e2d).dot(vdd);
        assert!((got - want).abs() <= 2e-7 * want.abs(), "{got} {want}");
        let plain = v.dot(e1.cross(e2)) as f64;
        assert!((plain - want).abs() > 1e-3 * want.abs(), "{plain} {want}");
    }
}
