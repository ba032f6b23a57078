//! Irradiance `E = integral L max(0, n.w) dw` from a constant rectangle light
//! on a Lambertian surface: the paper's constant-distance model (docs/math.md
//! section 1) and the exact polygon formula (docs/math.md section 2).
//!
//! All functions return the *mean kernel* `g` (see [`super::light`]):
//! `E = intensity * g`. The `f64` entry points in [`super`] apply the
//! intensity; these generic cores also run in `f32`.

use super::area_planar::light_height;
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

/// The rounding error `(a + b) - s` of `s = fl(a + b)`, exactly (Knuth's
/// TwoSum: six operations, no branch). Twin of the shader's `two_sum_err`.
pub fn two_sum_err<T: Real>(a: T, b: T, s: T) -> T {
    let bb = s - a;
    (a - (s - bb)) + (b - bb)
}

/// The light's centre relative to `p`, `c = P0 + (e1 + e2)/2 - p`, to the
/// working precision relative to `|c|` however close `p` is to the centre:
/// the three sums of exact inputs carry their rounding errors (TwoSum) into
/// one final sum (docs/math.md section 1). Plain arithmetic loses
/// `eps |P0 - p| / |c|` relative, which the constant-distance model's
/// `1/d^4` turned into 2e-3 at a distance of 1e-5 in f32. Twin of the
/// shader's `centre_from`.
pub fn centre_from<T: Real>(g: &LightGeom<T>, p: V3<T>) -> V3<T> {
    let half = T::c(0.5);
    let axis = |corner: T, e1: T, e2: T, p: T| {
        let a = corner - p;
        let ea = two_sum_err(corner, -p, a);
        let b = e1 * half + e2 * half;
        let eb = two_sum_err(e1 * half, e2 * half, b);
        let s = a + b;
        let es = two_sum_err(a, b, s);
        s + (ea + eb + es)
    };
    V3::new(
        axis(g.corner.x, g.edge1.x, g.edge2.x, p.x),
        axis(g.corner.y, g.edge1.y, g.edge2.y, p.y),
        axis(g.corner.z, g.edge1.z, g.edge2.z, p.z),
    )
}

/// The paper's squared distance `d^2`, from the centre relative to the
/// point (`c`, [`centre_from`]).
pub fn distance_sq<T: Real>(g: &LightGeom<T>, c: V3<T>, model: DistanceModel) -> T {
    let dc = c.length_squared();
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
/// place of the paper's 16 cases of Table I; exact in exact arithmetic. The
/// one copy of this integral, in the shader's operation order (the sum of
/// double areas times vertex sums, over 6 at the end); `E`'s paper model,
/// the textured DCT's `J_00` and their twins all call it.
pub fn square_linear_integral<T: Real>(z0: T, z1: T, z2: T) -> T {
    let poly = clip_unit_square([[z0, z1, z2]]);
    let sum = poly
        .fan()
        .map(|t| uv_double_area(&t) * (t[0].vals[0] + t[1].vals[0] + t[2].vals[0]))
        .fold(T::zero(), |a, b| a + b);
    sum / T::c(6.0)
}

/// The paper's model (section 1): `E ~= I h / d^4 * integral_[0,1]^2 max(0, z) du dv`,
/// `z = n.(P0 - p) + n.e1 u + n.e2 v`, `h = nl.(p - P0)`; zero behind the light.
///
/// Source: Alnasser and Foroosh, "A Closed-Form Model for Image-Based Distant
/// Lighting", section 3 (the distance `|q - p|` replaced by a constant `d`).
pub fn lambert_paper<T: Real>(g: &LightGeom<T>, p: V3<T>, n: V3<T>, model: DistanceModel) -> T {
    // Everything from the centre's offset, accurate near the light: the
    // height `h = nl.(p - c)` (nl is orthogonal to the edges) and `z` at
    // the corner as `n.c - (n.e1 + n.e2)/2` (docs/math.md section 1).
    let c = centre_from(g, p);
    let h = light_height(g, p);
    if !(h > T::zero()) {
        return T::zero();
    }
    lambert_paper_at(g, c, h, n, model)
}

/// [`lambert_paper`] from the centre's offset `c` ([`centre_from`]) and the
/// height `h > 0`, which `lambert-auto` has already computed. Twin of the
/// shader's `lambert_paper_at`.
pub fn lambert_paper_at<T: Real>(
    g: &LightGeom<T>,
    c: V3<T>,
    h: T,
    n: V3<T>,
    model: DistanceModel,
) -> T {
    let d2 = distance_sq(g, c, model);
    let (z1, z2) = (n.dot(g.edge1), n.dot(g.edge2));
    let i = square_linear_integral(n.dot(c) - (z1 + z2) * T::c(0.5), z1, z2);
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
    quad_tau1_centred_axis(h1, h2, c, lc, n, n)
}

/// [`quad_tau1_centred`] with the moment's axis `u` apart from the
/// horizon's normal `n` (`lambert_planar` takes the in-plane part of `n`).
/// Twin of the shader's `quad_tau1_centred_axis`.
pub fn quad_tau1_centred_axis<T: Real>(
    h1: V3<T>,
    h2: V3<T>,
    c: V3<T>,
    lc: T,
    n: V3<T>,
    u: V3<T>,
) -> T {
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
            u,
        )
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::shading::Emitter;
    use glam::DVec3;

    /// A turned light whose centre is 1e-5 in front of a point with
    /// coordinates near 1, given exactly in f32 (what the shader reads).
    fn near_light() -> (Emitter, DVec3, DVec3) {
        let f = |v: DVec3| v.as_vec3().as_dvec3();
        let nl = DVec3::new(0.3, -0.5, 0.81).normalize();
        let t = nl.cross(DVec3::X).normalize();
        let (e1, e2) = (f(t * 0.9), f(nl.cross(t) * 1.3));
        let p = f(DVec3::new(0.71, -1.37, 0.93));
        let corner = f(p - nl * 1e-5 - (e1 + e2) * 0.5);
        let l = Emitter::new(corner, e1, e2, [1.0; 3]).unwrap();
        (l, p, f(-nl))
    }

    #[test]
    fn the_compensated_centre_offset_is_right_to_f32_precision_of_itself() {
        let (l, p, _) = near_light();
        let exact = l.corner() + (l.edge1() + l.edge2()) * 0.5 - p;
        let g32 = l.geom::<f32>();
        let p32 = V3::<f32>::from_d(p);
        let c = centre_from(&g32, p32).to_d();
        // f32's unit roundoff (6e-8) of |c|, against the same inputs in f64.
        assert!(
            (c - exact).length() <= 1.2e-7 * exact.length(),
            "{c:?} {exact:?}"
        );
        // Plain arithmetic loses eps |P0 - p| / |c|: orders of magnitude more.
        let plain = (g32.corner + (g32.edge1 + g32.edge2) * 0.5 - p32).to_d();
        assert!(
            (plain - exact).length() > 1e-4 * exact.length(),
            "{plain:?}"
        );
    }

    #[test]
    fn the_papers_model_in_f32_matches_f64_over_a_nearly_touching_light() {
        // 2e-3 off with the plain offset (d^4 of a 5e-4 error in d); the
        // rest of the evaluation loses a few units of f32's roundoff.
        let (l, p, n) = near_light();
        for model in [DistanceModel::Centre, DistanceModel::Mean] {
            let want = lambert_paper(&l.geom::<f64>(), V3::from_d(p), V3::from_d(n), model);
            let got = lambert_paper(
                &l.geom::<f32>(),
                V3::<f32>::from_d(p),
                V3::<f32>::from_d(n),
                model,
            ) as f64;
            assert!(want > 0.0);
            assert!(
                (got - want).abs() <= 2e-6 * want,
                "{model:?}: {got} vs {want}"
            );
        }
    }
}
