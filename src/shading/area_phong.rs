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
use super::clip::{UvPoint, clip_relative, clip_unit_square, uv_double_area};
use super::light::{LightGeom, LightShape};
use super::moments::exact_mean_kernel;
use super::real::{Real, V3};
use crate::geometry::double_float::DfV3;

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

/// [`phong_exact`] of the light with corner `v0` relative to `p` (a
/// double-float, as a texture block's corner is in the shader) and edges
/// `e1`, `e2`. Twin of the shader's `phong_exact_df`, whose dispatch (the
/// small-light quadrature, the planar form near the light's plane, the
/// recurrence) evaluates this one integral.
pub fn phong_exact_df<T: Real>(v0: DfV3<T>, e1: V3<T>, e2: V3<T>, n: V3<T>, r: V3<T>, s: u32) -> T {
    let nrm = e1.cross(e2);
    let area = nrm.length();
    let g = LightGeom {
        corner: v0.hi + v0.lo,
        edge1: e1,
        edge2: e2,
        normal: nrm * (T::one() / area),
        area,
        shape: LightShape::Area,
    };
    phong_exact(&g, V3::zero(), n, r, s)
}

/// Gauss-Legendre nodes on `[0, 1]` of the rules [`phong_small_light`]
/// takes, 3, 6 and 8 points, one after another (weights in
/// [`SMALL_LIGHT_WEIGHTS`]); the shader's `SMALL_LIGHT_NODES`.
pub const SMALL_LIGHT_NODES: [f64; 17] = [
    0.112_701_665_379_258_3,
    0.5,
    0.887_298_334_620_741_7,
    0.033_765_242_898_424_03,
    0.169_395_306_766_867_76,
    0.380_690_406_958_401_56,
    0.619_309_593_041_598_5,
    0.830_604_693_233_132_2,
    0.966_234_757_101_575_9,
    0.019_855_071_751_231_912,
    0.101_666_761_293_186_64,
    0.237_233_795_041_835_5,
    0.408_282_678_752_175_1,
    0.591_717_321_247_824_8,
    0.762_766_204_958_164_5,
    0.898_333_238_706_813_4,
    0.980_144_928_248_768_1,
];
/// The weights of [`SMALL_LIGHT_NODES`] (each rule's sum 1).
pub const SMALL_LIGHT_WEIGHTS: [f64; 17] = [
    0.277_777_777_777_777_85,
    0.444_444_444_444_444_4,
    0.277_777_777_777_777_85,
    0.085_662_246_189_585_14,
    0.180_380_786_524_069_36,
    0.233_956_967_286_345_52,
    0.233_956_967_286_345_52,
    0.180_380_786_524_069_36,
    0.085_662_246_189_585_14,
    0.050_614_268_145_188_53,
    0.111_190_517_226_687_21,
    0.156_853_322_938_943_44,
    0.181_341_891_689_180_83,
    0.181_341_891_689_180_83,
    0.156_853_322_938_943_44,
    0.111_190_517_226_687_21,
    0.050_614_268_145_188_53,
];

/// The largest angular radius `alpha` the small-light quadrature takes.
pub const SMALL_LIGHT_ALPHA: f64 = 0.25;

/// The f32 recurrence's predicted relative error on a light of angular
/// radius `alpha` at angle `phi` from `R`, `(s + 8) eps / (alpha cos^s
/// phi)` (its terms are of the light's angle, its value of the light's
/// solid angle times the lobe: docs/math.md section 4), above which the 6-
/// and 8-point rules take over from it.
pub const SMALL_LIGHT_TRUST: f64 = 1e-4;

/// The Gauss-Legendre rule (first node's index in [`SMALL_LIGHT_NODES`],
/// points per axis) for a light of angular radius `alpha` at angle `phi`
/// from `R` (`cos_phi`), over which the lobe's log varies by `v`, or `None`
/// where none of them is within 1e-6 or the recurrence is trusted
/// (docs/math.md section 4): 3 points below `alpha` 0.02 and `v` 0.25;
/// else, where the recurrence's predicted f32 error passes
/// [`SMALL_LIGHT_TRUST`], 6 up to `v` 4, 8 up to `v` 8.
pub fn small_light_rule(alpha: f64, v: f64, s: f64, cos_phi: f64) -> Option<(usize, usize)> {
    let eps = f32::EPSILON as f64;
    if alpha < 0.02 && v <= 0.25 {
        Some((0, 3))
    } else if !((s + 8.0) * eps > SMALL_LIGHT_TRUST * alpha * (s * cos_phi.ln()).exp()) {
        None
    } else if v <= 4.0 {
        Some((3, 6))
    } else if v <= 8.0 {
        Some((9, 8))
    } else {
        None
    }
}

/// The shader's small-light lobe integral (docs/math.md section 4): for a
/// light of angular radius below [`SMALL_LIGHT_ALPHA`], wholly above the
/// plane `R.x = 0` (and cut by the horizon `n.x = 0` or not), over which the lobe's log varies by `v
/// = s alpha (tan phi + alpha)` at most 8, the mean kernel by the
/// [`small_light_rule`] product Gauss-Legendre rule over its `(u, v)`, or
/// where the horizon cuts it, over each triangle of a fan from its centre;
/// `None` outside that regime. Twin of the shader's `phong_small_light`,
/// which `phong_exact` uses in place of the recurrence there (the f64
/// [`phong_exact`] keeps the recurrence and its fallback).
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
    if !(alpha < T::c(SMALL_LIGHT_ALPHA)) {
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
    if !(lowest(r) > zero) {
        return None;
    }
    let cos_phi = r.dot(c) / lc;
    let tan_phi = (T::one() - cos_phi * cos_phi).max(zero).sqrt() / cos_phi;
    let v = s * alpha * (tan_phi + alpha);
    let (first, count) =
        small_light_rule(alpha.to_f64(), v.to_f64(), s.to_f64(), cos_phi.to_f64())?;
    let rule = SmallLightRule { first, count, r, s };
    if lowest(n) > zero {
        let node = |i: usize| rule.node(i) - half;
        let mut sum = zero;
        for i in 0..count {
            for j in 0..count {
                let x = c + g.edge1 * node(i) + g.edge2 * node(j);
                sum += rule.weight(i) * rule.weight(j) * small_light_kernel(x, r, s);
            }
        }
        return Some(h * sum);
    }
    // Cut by the horizon: the clipped polygon as a fan of signed triangles
    // from the light's centre, each by the collapsed rule.
    let poly = clip_relative(&g.corners(), p, &[n]);
    let vs = poly.verts();
    let nrm = g.edge1.cross(g.edge2);
    let (area, nl) = (nrm.length(), nrm.normalize_or_zero());
    let sum = (0..vs.len()).fold(zero, |acc, k| {
        acc + small_light_triangle(c, vs[k], vs[(k + 1) % vs.len()], nl, &rule)
    });
    Some(h * sum / area)
}

/// A [`small_light_rule`] rule (its first node, its points per axis) and
/// the lobe (axis `r`, exponent `s`) it integrates.
pub struct SmallLightRule<T> {
    pub first: usize,
    pub count: usize,
    pub r: V3<T>,
    pub s: T,
}

impl<T: Real> SmallLightRule<T> {
    fn weight(&self, i: usize) -> T {
        T::c(SMALL_LIGHT_WEIGHTS[self.first + i])
    }
    fn node(&self, i: usize) -> T {
        T::c(SMALL_LIGHT_NODES[self.first + i])
    }
}

/// The lobe kernel `(R.w)^s / r^3` at `x` (relative to the point), `(R.w)^s`
/// as `exp(s log1p(-(1 - R.w)))` with `1 - R.w = |R x x|^2 / (|x| (|x| +
/// R.x))`: accurate where `R.w` is near 1. Twin of the shader's
/// `small_light_kernel`.
pub fn small_light_kernel<T: Real>(x: V3<T>, r: V3<T>, s: T) -> T {
    let r2 = x.length_squared();
    let lr = r2.sqrt();
    let lobe = if s == T::zero() {
        T::one()
    } else {
        let t = r.cross(x).length_squared() / (lr * (lr + r.dot(x)));
        (s * (-t).ln_1p()).exp()
    };
    lobe / (r2 * lr)
}

/// The triangle `(apex, a, b)` of the light's plane (unit normal `nl`, the
/// sign of its orientation about it) integrated by the collapsed product
/// rule `x = apex + u (a - apex + v (b - a))`, `dA = u D du dv`, `D` the
/// signed double area. Twin of the shader's `small_light_triangle`.
pub fn small_light_triangle<T: Real>(
    apex: V3<T>,
    a: V3<T>,
    b: V3<T>,
    nl: V3<T>,
    rule: &SmallLightRule<T>,
) -> T {
    let d = (a - apex).cross(b - apex).dot(nl);
    if d == T::zero() {
        return d;
    }
    let mut sum = T::zero();
    for i in 0..rule.count {
        let u = rule.node(i);
        for j in 0..rule.count {
            let x = apex + (a - apex + (b - a) * rule.node(j)) * u;
            sum += rule.weight(i) * rule.weight(j) * u * small_light_kernel(x, rule.r, rule.s);
        }
    }
    d * sum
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
