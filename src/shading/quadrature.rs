//! Numerical quadrature: adaptive Gauss-Kronrod in 1D, an adaptive collapsed
//! Gauss rule on triangles, and a nested 2D reference integrator over the unit
//! square with known break lines.
//!
//! The triangle rule is what the exact methods fall back to where their closed
//! forms lose precision (see `area_lambert` and `area_phong`); the nested
//! integrator is the brute-force oracle the tests and the report compare
//! against. They share no code beyond the Gauss-Legendre node tables.

use super::real::{Real, V3};

/// 7-point Gauss / 15-point Kronrod nodes on `[-1, 1]` (non-negative half,
/// descending) and weights (QUADPACK's `qk15`).
const XGK: [f64; 8] = [
    0.991_455_371_120_812_6,
    0.949_107_912_342_758_5,
    0.864_864_423_359_769_1,
    0.741_531_185_599_394_4,
    0.586_087_235_467_691_1,
    0.405_845_151_377_397_2,
    0.207_784_955_007_898_5,
    0.0,
];
const WGK: [f64; 8] = [
    0.022_935_322_010_529_22,
    0.063_092_092_629_978_55,
    0.104_790_010_322_250_2,
    0.140_653_259_715_525_9,
    0.169_004_726_639_267_9,
    0.190_350_578_064_785_4,
    0.204_432_940_075_298_9,
    0.209_482_141_084_727_8,
];
/// Gauss weights for `XGK[1], XGK[3], XGK[5], XGK[7]`.
const WG: [f64; 4] = [
    0.129_484_966_168_869_7,
    0.279_705_391_489_276_7,
    0.381_830_050_505_118_9,
    0.417_959_183_673_469_4,
];

/// 4-point Gauss-Legendre on `[0, 1]`: nodes and weights (exact to degree 7).
const GL4_X: [f64; 4] = [
    0.069_431_844_202_973_71,
    0.330_009_478_207_571_9,
    0.669_990_521_792_428_1,
    0.930_568_155_797_026_3,
];
const GL4_W: [f64; 4] = [
    0.173_927_422_568_726_9,
    0.326_072_577_431_273_1,
    0.326_072_577_431_273_1,
    0.173_927_422_568_726_9,
];

/// One Gauss-Kronrod 15 step on `[a, b]`: `(kronrod, |kronrod - gauss|)`.
fn gk15<T: Real>(f: &impl Fn(T) -> T, a: T, b: T) -> (T, T) {
    let half = (b - a) * T::c(0.5);
    let mid = a + half;
    let fc = f(mid);
    let mut k = fc * T::c(WGK[7]);
    let mut g = fc * T::c(WG[3]);
    for i in 0..7 {
        let dx = half * T::c(XGK[i]);
        let s = f(mid - dx) + f(mid + dx);
        k += s * T::c(WGK[i]);
        if i % 2 == 1 {
            g += s * T::c(WG[i / 2]);
        }
    }
    (k * half, ((k - g) * half).abs())
}

/// Adaptive Gauss-Kronrod integral of `f` over `[a, b]` to absolute error
/// `tol` (bisection, at most `max_depth` levels).
pub fn integrate_1d<T: Real>(f: &impl Fn(T) -> T, a: T, b: T, tol: T, max_depth: u32) -> T {
    let (k, err) = gk15(f, a, b);
    // Also stop once the estimate is at the integrand's rounding level (values
    // formed by cancellation, like R.(q - p) near its zero, carry ~1e4 eps of
    // noise): no bisection can beat it, and chasing it never terminates.
    let noise = T::epsilon() * T::c(1e4) * k.abs();
    if err <= tol || err <= noise || max_depth == 0 || !(err.is_finite()) {
        return k;
    }
    let m = (a + b) * T::c(0.5);
    let t = tol * T::c(0.5);
    integrate_1d(f, a, m, t, max_depth - 1) + integrate_1d(f, m, b, t, max_depth - 1)
}

/// 16-point collapsed Gauss rule on the triangle `(a, b, c)` in 3D; exact for
/// polynomials of degree 6 in the triangle's affine coordinates.
fn triangle_rule<T: Real>(f: &impl Fn(V3<T>) -> T, a: V3<T>, b: V3<T>, c: V3<T>) -> T {
    let double_area = (b - a).cross(c - a).length();
    let mut s = T::zero();
    for i in 0..4 {
        let xi = T::c(GL4_X[i]);
        let row = a + (b - a) * xi;
        let step = (c - b) * xi;
        let mut inner = T::zero();
        for j in 0..4 {
            inner += f(row + step * T::c(GL4_X[j])) * T::c(GL4_W[j]);
        }
        s += inner * T::c(GL4_W[i]) * xi;
    }
    s * double_area
}

fn triangle_adaptive<T: Real>(
    f: &impl Fn(V3<T>) -> T,
    t: [V3<T>; 3],
    coarse: T,
    tol: T,
    depth: u32,
) -> T {
    let [a, b, c] = t;
    let h = T::c(0.5);
    let (ab, bc, ca) = ((a + b) * h, (b + c) * h, (c + a) * h);
    let kids = [[a, ab, ca], [ab, b, bc], [ca, bc, c], [ab, bc, ca]];
    let vals = kids.map(|k| triangle_rule(f, k[0], k[1], k[2]));
    let fine = vals[0] + vals[1] + vals[2] + vals[3];
    let noise = T::epsilon() * T::c(50.0) * fine.abs();
    if (fine - coarse).abs() <= tol.max(noise) || depth == 0 || !fine.is_finite() {
        return fine;
    }
    let t4 = tol * T::c(0.25);
    (0..4)
        .map(|i| triangle_adaptive(f, kids[i], vals[i], t4, depth - 1))
        .fold(T::zero(), |x, y| x + y)
}

/// Integral of `f` (per unit area) over a triangle fan, adaptive to relative
/// error `rel` of the total.
pub fn integrate_triangles<T: Real>(f: &impl Fn(V3<T>) -> T, tris: &[[V3<T>; 3]], rel: T) -> T {
    let coarse: Vec<T> = tris
        .iter()
        .map(|t| triangle_rule(f, t[0], t[1], t[2]))
        .collect();
    let total = coarse.iter().fold(T::zero(), |x, &y| x + y.abs());
    if total == T::zero() || !total.is_finite() {
        return total;
    }
    let tol = total * rel / T::c(tris.len() as f64);
    tris.iter()
        .zip(&coarse)
        .map(|(t, &c)| triangle_adaptive(f, *t, c, tol, 9))
        .fold(T::zero(), |x, y| x + y)
}

/// The zero of `c0 + c1 x` strictly inside `(0, 1)`, if any.
fn root_in_unit(c0: f64, c1: f64) -> Option<f64> {
    if c1 == 0.0 {
        return None;
    }
    let x = -c0 / c1;
    (x > 0.0 && x < 1.0).then_some(x)
}

/// Brute-force reference: integral over `[0,1]^2` of `f(u, v)` where `f` is
/// smooth except across the lines `c0 + c1 u + c2 v = 0` listed in `lines`.
///
/// Nested adaptive Gauss-Kronrod: the inner integral over `v` is split at the
/// lines' crossings, the outer over `u` at the `u` where a line meets `v = 0`
/// or `v = 1` (where the inner integral's breakpoints enter or leave). Between
/// breaks the integrands are smooth, so the error estimate is reliable; `tol`
/// is relative to the integral of `|f|`, but never below `abs_floor` (the
/// integrand's own rounding noise can exceed any relative target).
pub fn integrate_unit_square(
    f: &impl Fn(f64, f64) -> f64,
    lines: &[[f64; 3]],
    tol: f64,
    abs_floor: f64,
) -> f64 {
    let inner = |u: f64, tol_abs: f64| -> f64 {
        let mut cuts = vec![0.0, 1.0];
        for l in lines {
            if let Some(v) = root_in_unit(l[0] + l[1] * u, l[2]) {
                cuts.push(v);
            }
        }
        cuts.sort_by(f64::total_cmp);
        cuts.windows(2)
            .map(|w| integrate_1d(&|v| f(u, v), w[0], w[1], tol_abs, 24))
            .sum()
    };
    let mut ucuts = vec![0.0, 1.0];
    for l in lines {
        for v in [0.0, 1.0] {
            if let Some(u) = root_in_unit(l[0] + l[2] * v, l[1]) {
                ucuts.push(u);
            }
        }
    }
    ucuts.sort_by(f64::total_cmp);
    // A coarse pass sets the absolute tolerance from the magnitude.
    let scale = integrate_square_coarse(f);
    let tol_abs = (tol * scale).max(abs_floor).max(1e-300);
    ucuts
        .windows(2)
        .map(|w| integrate_1d(&|u| inner(u, tol_abs * 1e-1), w[0], w[1], tol_abs, 24))
        .sum()
}

fn integrate_square_coarse(f: &impl Fn(f64, f64) -> f64) -> f64 {
    let n = 24;
    let mut s = 0.0;
    for i in 0..n {
        for j in 0..n {
            let (u, v) = ((i as f64 + 0.5) / n as f64, (j as f64 + 0.5) / n as f64);
            s += f(u, v).abs();
        }
    }
    s / (n * n) as f64
}

/// Gauss-Legendre nodes and weights on [-1, 1] (Newton on P_n).
pub fn gauss_legendre(n: usize) -> Vec<(f64, f64)> {
    (0..n)
        .map(|i| {
            let mut x = (std::f64::consts::PI * (i as f64 + 0.75) / (n as f64 + 0.5)).cos();
            for _ in 0..100 {
                let (mut p0, mut p1) = (1.0, x);
                for k in 2..=n {
                    let p2 = ((2 * k - 1) as f64 * x * p1 - (k - 1) as f64 * p0) / k as f64;
                    p0 = p1;
                    p1 = p2;
                }
                let dp = n as f64 * (x * p1 - p0) / (x * x - 1.0);
                let dx = p1 / dp;
                x -= dx;
                if dx.abs() < 1e-16 {
                    let w = 2.0 / ((1.0 - x * x) * dp * dp);
                    return (x, w);
                }
            }
            panic!("Gauss-Legendre did not converge");
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gauss_kronrod_integrates_smooth_functions() {
        let v = integrate_1d(&|x: f64| x.exp(), 0.0, 1.0, 1e-14, 20);
        assert!((v - (1f64.exp() - 1.0)).abs() < 1e-14);
        let v = integrate_1d(&|x: f64| (x * 30.0).sin(), 0.0, 2.0, 1e-13, 30);
        assert!((v - (1.0 - 60f64.cos()) / 30.0).abs() < 1e-12);
    }

    #[test]
    fn triangle_rule_is_exact_for_cubics_and_adaptive_converges() {
        let t = [
            V3::new(0.0, 0.0, 0.0),
            V3::new(1.0, 0.0, 0.0),
            V3::new(0.0, 1.0, 0.0),
        ];
        // Integral of x^2 y over the unit triangle = 2!1!/5! = 1/60.
        let v = integrate_triangles(&|q: V3<f64>| q.x * q.x * q.y, &[t], 1e-14);
        assert!((v - 1.0 / 60.0).abs() < 1e-15);
        // A sharp peak (sigma = 0.05) 10 sigma from every edge of a larger
        // triangle: pi/200 up to tails below 1e-20.
        let big = [t[0], t[1] * 2.0, t[2] * 2.0];
        let v = integrate_triangles(
            &|q: V3<f64>| (-200.0 * ((q.x - 0.5).powi(2) + (q.y - 0.5).powi(2))).exp(),
            &[big],
            1e-12,
        );
        assert!((v - std::f64::consts::PI / 200.0).abs() < 1e-10, "{v}");
    }

    #[test]
    fn nested_square_integrator_handles_kinks() {
        // max(0, u + v - 1) over the square = 1/6.
        let v = integrate_unit_square(
            &|u, v| (u + v - 1.0).max(0.0),
            &[[-1.0, 1.0, 1.0]],
            1e-13,
            0.0,
        );
        assert!((v - 1.0 / 6.0).abs() < 1e-14, "{v}");
    }
}
