//! The Phong-like lobe integral `S = integral L max(0, R.w)^s dw` (over the
//! upper hemisphere of `n`) from a constant rectangle light: the paper's
//! constant-distance model, evaluated two ways (docs/math.md section 3), and the
//! exact value by Arvo's recurrence (docs/math.md section 4).
//!
//! As in [`super::area_lambert`], every function returns the mean kernel `g`,
//! `S = intensity * g`.
//!
//! The paper's model, `S ~= I h / d^(s+3) integral_Q z^s du dv` with
//! `z = R.(P0 - p) + R.e1 u + R.e2 v` and `Q` the part of the unit square where
//! `z >= 0`. We also clip `Q` to the surface's horizon `n.(q - p) >= 0`, since
//! `S` is defined over the upper hemisphere (a light below the horizon lights
//! nothing); the paper's text is silent on it. Both evaluations below integrate
//! this same function over the same `Q` (fan triangles of the clipped square),
//! with `z` normalised by `d` so that `S ~= I h/d^3 integral_Q (z/d)^s`.

use super::area_lambert::{DistanceModel, centre_from, distance_sq};
use super::clip::{UvPoint, clip_unit_square, uv_double_area};
use super::light::LightGeom;
use super::moments::exact_mean_kernel;
use super::real::{Real, V3};

/// Largest shininess the trinomial expansion accepts: its binomial
/// coefficients `C(s+2, k)` pass `f64::MAX` near `s = 1020`.
pub const TRINOMIAL_MAX_SHININESS: u32 = 1000;

/// The clipped unit square `Q` (values: `z_R / d`, `z_n`) and the prefactor `h/d^3`.
fn paper_setup<T: Real>(
    g: &LightGeom<T>,
    p: V3<T>,
    n: V3<T>,
    r: V3<T>,
    model: DistanceModel,
) -> Option<(super::clip::Poly<UvPoint<T, 2>>, T)> {
    // As lambert_paper: h, d and the corner's values from the centre's
    // offset (docs/math.md section 1).
    let c = centre_from(g, p);
    let h = super::area_planar::light_height(g, p);
    if !(h > T::zero()) {
        return None;
    }
    let d2 = distance_sq(g, c, model);
    let d = d2.sqrt();
    let inv_d = T::one() / d;
    let half = T::c(0.5);
    let (r1, r2) = (r.dot(g.edge1), r.dot(g.edge2));
    let (n1, n2) = (n.dot(g.edge1), n.dot(g.edge2));
    let poly = clip_unit_square([
        [
            (r.dot(c) - (r1 + r2) * half) * inv_d,
            r1 * inv_d,
            r2 * inv_d,
        ],
        [n.dot(c) - (n1 + n2) * half, n1, n2],
    ]);
    if poly.is_empty() {
        return None;
    }
    Some((poly, h / (d2 * d)))
}

/// The paper's model by its own method: the trinomial expansion of
/// `(z0 + z1 u + z2 v)^s` (integer `s`). Applied per fan triangle in the
/// triangle's affine coordinates `l = la + (lb - la) xi + (lc - la) eta`:
///
/// `integral_T l^s dA = 2|T| / ((s+1)(s+2)) * sum_a C(s+2, a) la^a sum_(b+c = s-a) (lb-la)^b (lc-la)^c`
///
/// from `integral_simplex xi^b eta^c = b! c! / (b+c+2)!`. O(s^2) monomials with
/// alternating signs: it cancels catastrophically as `s` grows (in f32 it
/// passes 1% median error at the shininess that `tests/area_known.rs` pins).
/// Kept as the reference of what the paper computes; use
/// [`phong_paper_stable`] for the same integral.
pub fn phong_paper_trinomial<T: Real>(
    g: &LightGeom<T>,
    p: V3<T>,
    n: V3<T>,
    r: V3<T>,
    s: u32,
    model: DistanceModel,
) -> T {
    let Some((poly, pre)) = paper_setup(g, p, n, r, model) else {
        return T::zero();
    };
    let sf = T::c(s as f64);
    let mut total = T::zero();
    for t in poly.fan() {
        let area2 = uv_double_area(&t).abs();
        let (la, lb, lc) = (t[0].vals[0], t[1].vals[0], t[2].vals[0]);
        let (db, dc) = (lb - la, lc - la);
        let mut sum = T::zero();
        let mut binom = T::one(); // C(s+2, a)
        let mut la_pow = T::one(); // la^a
        for a in 0..=s {
            let j = s - a;
            // sum over b + c = j of db^b dc^c
            let mut inner = T::zero();
            let mut db_pow = T::one();
            for b in 0..=j {
                inner += db_pow * dc.powi((j - b) as i32);
                db_pow = db_pow * db;
            }
            sum += binom * la_pow * inner;
            binom = binom * T::c((s + 2 - a) as f64) / T::c((a + 1) as f64);
            la_pow = la_pow * la;
        }
        total += area2 * sum / ((sf + T::one()) * (sf + T::c(2.0)));
    }
    (pre * total).max(T::zero())
}

/// `q(delta) = (1 - (1-delta)^m) / delta` = the divided difference
/// `f[1, 1-delta]` of `f(x) = x^m`, via `expm1`/`ln_1p`: no cancellation as
/// `delta -> 0` (limit `m`), and `q(1) = 1`.
fn first_dd_unit<T: Real>(m: T, delta: T) -> T {
    if delta == T::zero() {
        return m;
    }
    -(m * (-delta).ln_1p()).exp_m1() / delta
}

/// `f[1, beta, gamma]` for `f(x) = x^m`, `1 >= beta >= gamma >= 0`, from the
/// gaps `d_ab = 1 - beta`, `sigma = 1 - gamma`, `d_bc = (beta - gamma)/beta`.
///
/// Where the nodes nearly coincide (`m sigma <= 1`) the difference quotient
/// cancels; there the Taylor series about the mean node `xm` is used:
/// `f[x1,x2,x3] = sum_k C(m, k+2) xm^(m-k-2) h_k(x1-xm, x2-xm, x3-xm)`, whose
/// terms shrink like `(m sigma)^k / k!`. Elsewhere
/// `(f[1,beta] - f[beta,gamma]) / sigma` loses at most a few bits.
fn second_dd_unit<T: Real>(m: T, beta: T, d_ab: T, sigma: T, d_bc: T) -> T {
    let one = T::one();
    if m * sigma <= one {
        let third = T::c(1.0 / 3.0);
        let shift = (d_ab + sigma) * third; // 1 - xm
        let xm = one - shift;
        let dv = [shift, shift - d_ab, shift - sigma];
        let mut coef = m * (m - one) * T::c(0.5) * xm.powf(m - T::c(2.0));
        let (mut h3, mut h2, mut p3) = (one, one, one); // h_k(all), h_k(d2,d3), d3^k
        let mut sum = coef;
        // |h_k| <= C(k+2, 2) dmax^k bounds every later term; h_1 = 0 exactly
        // (deviations from the mean), so a small term alone proves nothing.
        let dmax = dv[0].abs().max(dv[1].abs()).max(dv[2].abs());
        let mut dpow = one;
        for k in 0..80u32 {
            // advance to k + 1
            p3 = p3 * dv[2];
            h2 = dv[1] * h2 + p3;
            h3 = dv[0] * h3 + h2;
            let kf = T::c(k as f64);
            coef = coef * (m - kf - T::c(2.0)) / ((kf + T::c(3.0)) * xm);
            sum += coef * h3;
            dpow = dpow * dmax;
            let next_bound =
                (coef * dpow * dmax).abs() * (kf + T::c(4.0)) * (kf + T::c(5.0)) * T::c(0.5);
            if next_bound <= T::epsilon() * sum.abs() * T::c(0.01) || coef == T::zero() {
                break;
            }
        }
        return sum;
    }
    let f1b = first_dd_unit(m, d_ab);
    let fbg = if beta == T::zero() {
        T::zero()
    } else {
        beta.powf(m - one) * first_dd_unit(m, d_bc)
    };
    (f1b - fbg) / sigma
}

/// `ln( integral_T l^s dA )` for a triangle of double area `area2` and vertex
/// values `l >= 0`, by Hermite-Genocchi: `2|T| f[la,lb,lc] / ((s+1)(s+2))`,
/// `f(x) = x^(s+2)`, scaled by the largest value `a`:
/// `f[la,lb,lc] = a^s f[1, lb/a, lc/a]`. `None` when the integral is 0.
fn ln_triangle_power_integral<T: Real>(area2: T, vals: [T; 3], s: T) -> Option<T> {
    let mut v = vals.map(|x| x.max(T::zero()));
    v.sort_by(|x, y| y.partial_cmp(x).unwrap_or(std::cmp::Ordering::Equal));
    let [a, b, c] = v;
    if s == T::zero() {
        return (area2 > T::zero()).then(|| (area2 * T::c(0.5)).ln());
    }
    if !(a > T::zero()) {
        return None;
    }
    let m = s + T::c(2.0);
    let d_ab = (a - b) / a;
    let sigma = (a - c) / a;
    let d_bc = if b > T::zero() { (b - c) / b } else { T::one() };
    let dd = second_dd_unit(m, b / a, d_ab, sigma, d_bc);
    let rest = area2 * dd / ((s + T::one()) * m);
    (rest > T::zero()).then(|| s * a.ln() + rest.ln())
}

/// The paper's model evaluated stably, for real `s >= 0`: per fan triangle the
/// exact integral of `l^s` as a second divided difference of `x^(s+2)` (every
/// contribution positive), each triangle's value and the prefactor `h/d^3` kept
/// as logarithms and combined as `exp(L_max) * sum exp(L_T - L_max)`, so neither
/// `(z/d)^s` nor `d^-(s+3)` overflows or underflows at `s = 1e4` unless the
/// final value itself does.
pub fn phong_paper_stable<T: Real>(
    g: &LightGeom<T>,
    p: V3<T>,
    n: V3<T>,
    r: V3<T>,
    s: T,
    model: DistanceModel,
) -> T {
    phong_paper_stable_ln(g, p, n, r, s, model).map_or(T::zero(), T::exp)
}

/// `ln` of [`phong_paper_stable`] (`None` for 0): finite even where the model's
/// value itself leaves the float range (with the centre distance and `s = 1e4`,
/// points of the light farther than `d` make `(z/d)^s` exceed `f64::MAX`).
pub fn phong_paper_stable_ln<T: Real>(
    g: &LightGeom<T>,
    p: V3<T>,
    n: V3<T>,
    r: V3<T>,
    s: T,
    model: DistanceModel,
) -> Option<T> {
    let (poly, pre) = paper_setup(g, p, n, r, model)?;
    let mut logs = [T::neg_infinity(); 8];
    let mut count = 0;
    for t in poly.fan() {
        let area2 = uv_double_area(&t).abs();
        let vals = [t[0].vals[0], t[1].vals[0], t[2].vals[0]];
        if let Some(l) = ln_triangle_power_integral(area2, vals, s) {
            logs[count] = l;
            count += 1;
        }
    }
    if count == 0 {
        return None;
    }
    let lmax = logs[..count]
        .iter()
        .fold(T::neg_infinity(), |a, &b| a.max(b));
    let sum = logs[..count]
        .iter()
        .fold(T::zero(), |acc, &l| acc + (l - lmax).exp());
    Some(pre.ln() + lmax + sum.ln())
}

/// Complete homogeneous symmetric polynomial `h_k(a, b, c)` by the positive
/// O(k) recurrence `h_k(c) = c^k`, `h_k(b,c) = b h_(k-1)(b,c) + c^k`,
/// `h_k(a,b,c) = a h_(k-1)(a,b,c) + h_k(b,c)`; `integral_T l^s dA =
/// 2|T| h_s(la,lb,lc)/((s+1)(s+2))` for integer `s` (an independent check of
/// the divided-difference evaluation).
pub fn complete_homogeneous(k: u32, a: f64, b: f64, c: f64) -> f64 {
    let (mut h3, mut h2, mut p3) = (1.0, 1.0, 1.0);
    for _ in 0..k {
        p3 *= c;
        h2 = b * h2 + p3;
        h3 = a * h3 + h2;
    }
    h3
}

/// Exact lobe integral (section 4): the light clipped to `n.w >= 0` and
/// `R.w >= 0`, then Arvo's recurrence for `tau_s` (integer `s`, O(s) per edge),
/// with the quadrature fallback where its running error bound says the
/// recurrence has cancelled (see [`super::moments`] for the criterion).
///
/// Source: J. Arvo, "Applications of Irradiance Tensors to the Simulation of
/// Non-Lambertian Phenomena", SIGGRAPH 1995, section 5 (the double-axis
/// moment reduces to this single-axis one for a Phong lobe about `R`).
pub fn phong_exact<T: Real>(g: &LightGeom<T>, p: V3<T>, n: V3<T>, r: V3<T>, s: u32) -> T {
    exact_mean_kernel(g, p, n, r, s)
}

/// The shader's small-light lobe integral (docs/math.md section 4): for a
/// light of angular radius below 0.02, wholly above both planes `n.x = 0`
/// and `R.x = 0`, over which the lobe's log varies by at most 0.5, the mean
/// kernel by 3x3 Gauss-Legendre over its `(u, v)`; `None` outside that
/// regime. Twin of the shader's `phong_small_light`, which `phong_exact`
/// uses in place of the recurrence there (the f64 [`phong_exact`] keeps
/// the recurrence and its fallback).
pub fn phong_small_light<T: Real>(
    g: &LightGeom<T>,
    p: V3<T>,
    n: V3<T>,
    r: V3<T>,
    s: T,
) -> Option<T> {
    let zero = T::zero();
    let h = super::area_planar::light_height(g, p);
    if !(h > zero) {
        return None;
    }
    let half = T::c(0.5);
    let c = g.centre() - p;
    let lc = c.length();
    let alpha = half
        * (g.edge1 + g.edge2)
            .length()
            .max((g.edge1 - g.edge2).length())
        / lc;
    if !(alpha < T::c(0.02)) {
        return None;
    }
    let rel = g.corner - p;
    let corners = [rel, rel + g.edge1, rel + g.edge1 + g.edge2, rel + g.edge2];
    let lowest = |m: V3<T>| {
        corners
            .iter()
            .map(|&q| m.dot(q))
            .fold(T::infinity(), T::min)
    };
    if !(lowest(n) > zero) || !(lowest(r) > zero) {
        return None;
    }
    let cos_phi = r.dot(c) / lc;
    let tan_phi = (T::one() - cos_phi * cos_phi).max(zero).sqrt() / cos_phi;
    if !(s * alpha * (tan_phi + alpha) <= half) {
        return None;
    }
    let node = [
        T::c(0.112_701_665_379_258_31),
        half,
        T::c(0.887_298_334_620_741_7),
    ];
    let weight = [T::c(5.0 / 18.0), T::c(8.0 / 18.0), T::c(5.0 / 18.0)];
    let mut sum = zero;
    for i in 0..3 {
        for j in 0..3 {
            let x = c + g.edge1 * (node[i] - half) + g.edge2 * (node[j] - half);
            let r2 = x.length_squared();
            let lr = r2.sqrt();
            let cl = r.dot(x) / lr;
            let lobe = if s == zero { T::one() } else { cl.powf(s) };
            sum += weight[i] * weight[j] * lobe / (r2 * lr);
        }
    }
    Some(h * sum)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn divided_difference_matches_complete_homogeneous() {
        // Integer s: 2|T| f[a,b,c]/((s+1)(s+2)) must equal 2|T| h_s/((s+1)(s+2)).
        for &(a, b, c) in &[
            (1.0, 0.5, 0.25),
            (1.0, 1.0, 1.0),
            (1.0, 1.0 - 1e-9, 0.3),
            (1.0, 0.999, 0.998),
            (0.7, 0.0, 0.0),
            (1.0, 1.0, 0.0),
        ] {
            for s in [0u32, 1, 2, 5, 12, 40] {
                let sf = s as f64;
                let got = ln_triangle_power_integral(2.0, [a, b, c], sf).map_or(0.0, f64::exp);
                let want = 2.0 * complete_homogeneous(s, a, b, c) / ((sf + 1.0) * (sf + 2.0));
                let err = (got - want).abs() / want.max(1e-300);
                assert!(err < 1e-12, "s={s} ({a},{b},{c}): {got} vs {want}");
            }
        }
    }

    #[test]
    fn divided_difference_is_continuous_across_the_series_switch() {
        // m sigma = 1 is the switch; both sides must agree to rounding.
        let s = 98.0; // m = 100
        let lo: f64 =
            ln_triangle_power_integral(2.0, [1.0, 0.995, 1.0 - 0.01 * (1.0 - 1e-12)], s).unwrap();
        let hi =
            ln_triangle_power_integral(2.0, [1.0, 0.995, 1.0 - 0.01 * (1.0 + 1e-12)], s).unwrap();
        assert!((lo - hi).abs() < 1e-12, "{lo} {hi}");
    }
}
