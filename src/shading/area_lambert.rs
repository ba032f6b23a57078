//! Irradiance `E = integral L max(0, n.w) dw` from a constant rectangle light
//! on a Lambertian surface: the paper's constant-distance model (docs/math.md
//! section 1) and the exact polygon formula (docs/math.md section 2).
//!
//! All functions return the *mean kernel* `g` (see [`super::light`]):
//! `E = intensity * g`. The `f64` entry points in [`super`] apply the
//! intensity; these generic cores also run in `f32`.

use super::clip::{clip_unit_square, uv_double_area};
use super::light::LightGeom;
use super::moments::exact_mean_kernel;
use super::real::{Real, V3};

/// Which constant replaces the distance `|q - p|` in the paper's model.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DistanceModel {
    /// `d^2 = |c - p|^2`, `c` the light's centre.
    Centre,
    /// `d^2` = mean of `|q - p|^2` over the light `= |c - p|^2 + (|e1|^2 + |e2|^2)/12`
    /// (exact for a parallelogram: the cross term `e1.e2 (u-1/2)(v-1/2)` averages to 0).
    Mean,
}

/// The paper's squared distance `d^2` for `p`.
pub fn distance_sq<T: Real>(g: &LightGeom<T>, p: V3<T>, model: DistanceModel) -> T {
    let dc = (g.centre() - p).length_squared();
    match model {
        DistanceModel::Centre => dc,
        DistanceModel::Mean => {
            dc + (g.edge1.length_squared() + g.edge2.length_squared()) * T::c(1.0 / 12.0)
        }
    }
}

/// Integral over the unit square of `max(0, z0 + z1 u + z2 v)`: clip to the
/// half-plane, fan-triangulate, and sum `area * (za + zb + zc)/3` (the linear
/// function's mean over a triangle is its vertex mean). One general clip in
/// place of the paper's 16 cases of Table I; exact in exact arithmetic.
pub fn square_linear_integral<T: Real>(z0: T, z1: T, z2: T) -> T {
    let poly = clip_unit_square([[z0, z1, z2]]);
    let third = T::c(1.0 / 6.0); // (1/2 of double area) * (1/3 of the vertex sum)
    poly.fan()
        .map(|t| uv_double_area(&t) * (t[0].vals[0] + t[1].vals[0] + t[2].vals[0]) * third)
        .fold(T::zero(), |a, b| a + b)
}

/// The paper's model (section 1): `E ~= I h / d^4 * integral_[0,1]^2 max(0, z) du dv`,
/// `z = n.(P0 - p) + n.e1 u + n.e2 v`, `h = nl.(p - P0)`; zero behind the light.
///
/// Source: Alnasser and Foroosh, "A Closed-Form Model for Image-Based Distant
/// Lighting", section 3 (the distance `|q - p|` replaced by a constant `d`).
pub fn lambert_paper<T: Real>(g: &LightGeom<T>, p: V3<T>, n: V3<T>, model: DistanceModel) -> T {
    let h = g.height(p);
    if !(h > T::zero()) {
        return T::zero();
    }
    let d2 = distance_sq(g, p, model);
    let i = square_linear_integral(n.dot(g.corner - p), n.dot(g.edge1), n.dot(g.edge2));
    h / (d2 * d2) * i.max(T::zero())
}

/// Exact irradiance (section 2): the light clipped to the horizon `n.(x - p) >= 0`,
/// then Lambert's polygon formula `E = -L/2 sum_k theta_k n.nu_k`, with
/// `theta_k = atan2(|a x b|, a.b)` and `nu_k` the outward conormal.
///
/// Source: Lambert (1760); Arvo (1995) for the irradiance-tensor form. Where
/// the closed form's running error bound is too large (tiny or thin lights:
/// the sum cancels like `eps * r / size`), adaptive quadrature of the exact
/// integrand takes over (see [`super::moments`]).
pub fn lambert_exact<T: Real>(g: &LightGeom<T>, p: V3<T>, n: V3<T>) -> T {
    exact_mean_kernel(g, p, n, n, 1)
}

/// Corner `i` of a light as its offset from the centre (`h1`, `h2`: half
/// edges), in the order of [`LightGeom::corners`]. Twin of the shader's
/// `centre_offset`.
pub fn centre_offset<T: Real>(i: usize, h1: V3<T>, h2: V3<T>) -> V3<T> {
    match i & 3 {
        0 => V3::zero() - h1 - h2,
        1 => h1 - h2,
        2 => h1 + h2,
        _ => h2 - h1,
    }
}

/// `w(c + d) - w(c)` (`w` the unit vector, `lc = |c|`) from the offset `d`,
/// without subtracting two unit vectors (docs/math.md section 2). Twin of
/// the shader's `centred_direction`.
pub fn centred_direction<T: Real>(c: V3<T>, lc: T, d: V3<T>) -> V3<T> {
    let q = c + d;
    let lq = q.length();
    d * (T::one() / lq)
        - c * (T::one() / lc) * ((T::c(2.0) * c.dot(d) + d.dot(d)) / (lq * (lc + lq)))
}

/// Edge `a -> b`'s Lambert term `-1/2 n.(theta/sin theta)(w_a x w_b)` from
/// `u_a = w_a - wc`, `u_b = w_b - wc`, less its part `wc x (u_b - u_a)`
/// that sums to zero around a closed polygon (docs/math.md section 2).
/// Twin of the shader's `edge_tau1_centred`.
pub fn edge_tau1_centred<T: Real>(ua: V3<T>, ub: V3<T>, wc: V3<T>, n: V3<T>) -> T {
    let w = ua.cross(ub);
    let du = ub - ua;
    let x = wc.cross(du) + w;
    let s = x.length();
    let th = s.atan2(T::one() - T::c(0.5) * du.dot(du));
    let t2 = th * th;
    let g = if th < T::c(0.03) {
        t2 * (T::c(1.0 / 6.0) + t2 * T::c(7.0 / 360.0))
    } else {
        th / s - T::one()
    };
    T::c(-0.5) * n.dot(w + x * g)
}

/// `tau_1` of a light (half edges `h1`, `h2`, centre `c` relative to the
/// eye, `lc = |c|`) clipped to `n.(c + d) >= 0`, in centred form
/// (docs/math.md section 2): what the shader's `lambert_exact` sums for a
/// light narrower than its `LAMBERT_PLAIN_ALPHA`. Twin of the shader's
/// `quad_tau1_centred`; in f32 it is the shader's arithmetic.
pub fn quad_tau1_centred<T: Real>(h1: V3<T>, h2: V3<T>, c: V3<T>, lc: T, n: V3<T>) -> T {
    let zero = T::zero();
    let wc = c * (T::one() / lc);
    let nc = n.dot(c);
    // Sutherland-Hodgman on the four offsets against n.(c + d) >= 0.
    let mut poly: Vec<V3<T>> = Vec::with_capacity(5);
    for i in 0..4 {
        let (a, b) = (centre_offset(i, h1, h2), centre_offset(i + 1, h1, h2));
        let (fa, fb) = (nc + n.dot(a), nc + n.dot(b));
        if fa >= zero {
            poly.push(a);
        }
        if (fa >= zero) != (fb >= zero) && fa != zero && fb != zero {
            poly.push(a + (b - a) * (fa / (fa - fb)));
        }
    }
    let k = poly.len();
    (0..k).fold(zero, |tau, i| {
        let (a, b) = (poly[i], poly[(i + 1) % k]);
        tau + edge_tau1_centred(
            centred_direction(c, lc, a),
            centred_direction(c, lc, b),
            wc,
            n,
        )
    })
}
