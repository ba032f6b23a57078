//! A priori bounds on the relative error of the cheap irradiance forms
//! against the exact `E` (docs/math.md section 15): the paper's
//! constant-distance model (section 1) and the point baseline (section 8).
//! What a per-pixel error budget selects by; computed from the light's
//! geometry and the shading point and normal alone, never from the exact
//! value. f64.

use super::area_lambert::{DistanceModel, centre_from, lambert_exact, lambert_paper_at};
use super::area_phong::phong_exact;
use super::light::LightGeom;
use super::real::{Real, V3};
use glam::DVec3;

/// "No bound": the cheap form may be anything off.
fn unbounded<T: Real>() -> T {
    T::c(1e30)
}

/// Half the light's longer diagonal: the largest `|q - c|` over it.
fn rho<T: Real>(e1: V3<T>, e2: V3<T>) -> T {
    T::c(0.5) * (e1 + e2).length().max((e1 - e2).length())
}

/// A bound on `|E_paper - E| / E` for the constant-distance model `model`,
/// from the light's centre relative to the point (`c`, [`centre_from`])
/// and the point's height `h > 0` over the light's plane. Both forms
/// integrate the same `max(0, z)` over the light, one against `1/|q - p|^4`,
/// the other against `1/dbar^4`, so `E / E_paper` is a weighted mean of
/// `(dbar/|q - p|)^4` and lies between its extremes; the normal does not
/// enter. First order in `rho/d` against an error of second order: loose
/// (docs/math.md section 15 gives the measured factor). Twin of the
/// shader's `lambert_paper_bound` (the mean model).
pub fn lambert_paper_bound<T: Real>(
    c: V3<T>,
    h: T,
    e1: V3<T>,
    e2: V3<T>,
    model: DistanceModel,
) -> T {
    let one = T::one();
    let d = c.length();
    let rho = rho(e1, e2);
    let (r_min, r_max) = (h.max(d - rho), d + rho);
    let dbar2 = match model {
        DistanceModel::Centre => d * d,
        DistanceModel::Mean => {
            d * d + (e1.length_squared() + e2.length_squared()) * T::c(1.0 / 12.0)
        }
    };
    let (a, b) = (r_max * r_max / dbar2, r_min * r_min / dbar2);
    (a * a - one).max(one - b * b)
}

/// A bound on `|E_point - E| / E` for the point baseline (the light as a
/// point of intensity `L A` at its centre), from `c`, `h > 0` and the
/// normal `n`: unbounded where the horizon may cut the light (the point
/// form cannot see that), 0 wholly below the horizon (both 0). Second
/// order in the light's angular size `rho/d` but for a term `4 t rho/d`,
/// `t` the normal's variation over the light relative to its value at the
/// centre (docs/math.md section 15). Twin of the shader's `point_bound`.
pub fn point_bound<T: Real>(c: V3<T>, h: T, e1: V3<T>, e2: V3<T>, n: V3<T>) -> T {
    let one = T::one();
    let rho = rho(e1, e2);
    let d = c.length();
    let (r_min, r_max) = (h.max(d - rho), d + rho);
    // z = n.(q - p) over the light: n.c at the centre, +- spread at corners.
    let zc = n.dot(c);
    let spread = T::c(0.5) * (n.dot(e1).abs() + n.dot(e2).abs());
    if zc + spread <= T::zero() {
        return T::zero();
    }
    if !(zc > spread) || !(r_min > T::zero()) {
        return unbounded();
    }
    let t = spread / zc;
    let d2 = d * d;
    // Second moments over the light (exact for a parallelogram):
    // mean |q - c|^2 and mean (w.(q - c))^2, w the unit direction to c.
    let twelfth = T::c(1.0 / 12.0);
    let m2 = (e1.length_squared() + e2.length_squared()) * twelfth;
    let w = c * (one / d);
    let q2 = (w.dot(e1) * w.dot(e1) + w.dot(e2) * w.dot(e2)) * twelfth;
    // g = (d/|q - p|)^4 = (1 + u)^-2, u = (2 c.(q - c) + |q - c|^2)/d^2:
    // g - 1 = -2u + R, 0 <= R <= 3 u^2 (r_min/d)^-8; the means of u's
    // linear part and of n.(q - c) vanish.
    let (lo, hi) = (r_min / d, r_max / d);
    let big_g = (one / (lo * lo * lo * lo) - one).max(one - one / (hi * hi * hi * hi));
    let mean_u2 = T::c(8.0) * q2 / d2 + T::c(2.0) * rho * rho * m2 / (d2 * d2);
    let lo8 = lo * lo * lo * lo * lo * lo * lo * lo;
    let r = T::c(3.0) * mean_u2 / lo8;
    let x = (T::c(2.0) * m2 / d2 + t * big_g).max(r - T::c(2.0) * m2 / d2 + t * big_g);
    if x < one { x / (one - x) } else { unbounded() }
}

/// A bound on `|S_point - S| / S` for the lobe integral's point form
/// `S_point = A h / d^3 max(0, R.w)^s` (the light's solid angle at its
/// centre's direction `w` times the lobe there): unbounded where the
/// horizon may cut the light or the lobe's edge `R.w = 0` may cross it.
/// Every direction to the light lies within `alpha = asin(rho/d)` of `w`,
/// so the lobe over it lies between `cos(theta +- alpha)^s`, and the solid
/// angle's density `h/|q - p|^3` between its values at `r_max` and `r_min`
/// (docs/math.md section 15). First order in `alpha` but for `theta = 0`.
/// Twin of the shader's `phong_point_bound`.
pub fn phong_point_bound<T: Real>(
    c: V3<T>,
    h: T,
    e1: V3<T>,
    e2: V3<T>,
    n: V3<T>,
    r: V3<T>,
    s: u32,
) -> T {
    let one = T::one();
    let rho = rho(e1, e2);
    let d = c.length();
    let (r_min, r_max) = (h.max(d - rho), d + rho);
    let spread = T::c(0.5) * (n.dot(e1).abs() + n.dot(e2).abs());
    if !(n.dot(c) > spread) || !(r_min > T::zero()) || !(rho < d) {
        return unbounded();
    }
    let half_pi = T::c(std::f64::consts::FRAC_PI_2);
    let theta = (r.dot(c) / d).max(-one).min(one).acos();
    let alpha = (rho / d).asin();
    if !(theta + alpha < half_pi) {
        return unbounded();
    }
    let cos_t = theta.cos();
    let si = s as i32;
    let lower = ((theta + alpha).cos() / cos_t).powi(si) * (d / r_max).powi(3);
    let upper = ((theta - alpha).max(T::zero()).cos() / cos_t).powi(si) * (d / r_min).powi(3);
    if !(lower > T::zero()) || !upper.is_finite() {
        return unbounded();
    }
    (one / lower - one).max(one - one / upper)
}

/// The error budget `1e-P` of an auto method's parameter `P`.
pub fn budget(p: usize) -> f64 {
    10f64.powi(-(p as i32))
}

/// The light's centre relative to `p` and `p`'s height over its plane.
fn centre_and_height<T: Real>(g: &LightGeom<T>, p: V3<T>) -> (V3<T>, T) {
    let c = centre_from(g, p);
    (c, super::area_planar::light_height(g, p))
}

/// `lambert-auto:EPS`: the mean kernel `E / I` by the cheapest form whose
/// a priori bound is at most `eps`: the point form ([`point_bound`]), the
/// paper's mean-distance model ([`lambert_paper_bound`]), else the exact
/// form (docs/math.md section 15). Twin of the shader's `lambert_auto`.
pub fn lambert_auto<T: Real>(g: &LightGeom<T>, p: V3<T>, n: V3<T>, eps: T) -> T {
    let (c, h) = centre_and_height(g, p);
    if !(h > T::zero()) {
        return T::zero();
    }
    if point_bound(c, h, g.edge1, g.edge2, n) <= eps {
        let d2 = c.length_squared();
        return h * n.dot(c).max(T::zero()) / (d2 * d2);
    }
    if lambert_paper_bound(c, h, g.edge1, g.edge2, DistanceModel::Mean) <= eps {
        return lambert_paper_at(g, c, h, n, DistanceModel::Mean);
    }
    lambert_exact(g, p, n)
}

/// `phong-auto:EPS`: the mean kernel `S / I` by the point form where
/// [`phong_point_bound`] is at most `eps`, else `phong-exact` (docs/math.md
/// section 15). Twin of the shader's `phong_auto`.
pub fn phong_auto<T: Real>(g: &LightGeom<T>, p: V3<T>, n: V3<T>, r: V3<T>, s: u32, eps: T) -> T {
    let (c, h) = centre_and_height(g, p);
    if !(h > T::zero()) {
        return T::zero();
    }
    if phong_point_bound(c, h, g.edge1, g.edge2, n, r, s) <= eps {
        let d = c.length();
        let lobe = (r.dot(c) / d).max(T::zero()).powi(s as i32);
        return h / (d * d * d) * lobe;
    }
    phong_exact(g, p, n, r, s)
}

/// Where a light may reach a set of points: over the points of some
/// boxes in front of its plane (`h > 0`), the range of the distance `d`
/// to its centre and the least height. What an auto method's per-light,
/// per-frame choice bounds the per-point bounds by (docs/math.md section
/// 15.1).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Reach {
    pub d_min: f64,
    pub d_max: f64,
    pub h_min: f64,
}

/// The reach of the light `(corner, e1, e2)` (one-sided, emitting along
/// `e1 x e2`) over the box `lo..hi`, or `None` where no point of it is in
/// front. Conservative: `d_min` is the whole box's distance to the
/// centre, `d_max` its farthest corner's and `h_min` its lowest corner's
/// height (0 where the box meets the plane).
pub fn box_reach(corner: DVec3, e1: DVec3, e2: DVec3, lo: DVec3, hi: DVec3) -> Option<Reach> {
    let nl = e1.cross(e2).normalize();
    let centre = corner + 0.5 * (e1 + e2);
    let (mut h_lo, mut h_hi, mut d_max) = (f64::INFINITY, f64::NEG_INFINITY, 0f64);
    for k in 0..8 {
        let q = DVec3::new(
            if k & 1 == 0 { lo.x } else { hi.x },
            if k & 2 == 0 { lo.y } else { hi.y },
            if k & 4 == 0 { lo.z } else { hi.z },
        );
        let h = nl.dot(q - corner);
        (h_lo, h_hi, d_max) = (h_lo.min(h), h_hi.max(h), d_max.max((q - centre).length()));
    }
    (h_hi > 0.0).then(|| Reach {
        d_min: (centre.clamp(lo, hi) - centre).length(),
        d_max,
        h_min: h_lo.max(0.0),
    })
}

/// The light's `rho` (half its longer diagonal) and `m2 = (|e1|^2 +
/// |e2|^2)/12`, as the per-point bounds take them.
fn rho_m2(e1: DVec3, e2: DVec3) -> (f64, f64) {
    (
        0.5 * (e1 + e2).length().max((e1 - e2).length()),
        (e1.length_squared() + e2.length_squared()) / 12.0,
    )
}

/// The largest [`lambert_paper_bound`] (mean model) at any point of
/// `reach`: `(r_max/dbar)^2 = (d + rho)^2/(d^2 + m2)` rises to `d =
/// m2/rho` and falls after it, and `(r_min/dbar)^2` is at least the larger
/// of `h_min^2/(d_max^2 + m2)` and `(d_min - rho)^2/(d_min^2 + m2)` (the
/// second rises with `d` past `rho`).
pub fn paper_bound_over(e1: DVec3, e2: DVec3, r: &Reach) -> f64 {
    let (rho, m2) = rho_m2(e1, e2);
    let a = |d: f64| (d + rho).powi(2) / (d * d + m2);
    let a_max = a((m2 / rho).clamp(r.d_min, r.d_max));
    let b_min = (r.h_min * r.h_min / (r.d_max * r.d_max + m2))
        .max((r.d_min - rho).max(0.0).powi(2) / (r.d_min * r.d_min + m2));
    (a_max * a_max - 1.0).max(1.0 - b_min * b_min)
}

/// The least any cheap form of `E` may be bounded by at a point of
/// `reach` where the light is above the horizon: [`point_bound`] is at
/// least `2 m2/d^2` (its `X` is, and `X/(1 - X) >= X`), and
/// [`lambert_paper_bound`] at least `(r_max/dbar)^4 - 1`, least at an end
/// of the distances.
pub fn cheap_e_bound_least(e1: DVec3, e2: DVec3, r: &Reach) -> f64 {
    let (rho, m2) = rho_m2(e1, e2);
    let a = |d: f64| (d + rho).powi(2) / (d * d + m2);
    let a_min = a(r.d_min).min(a(r.d_max));
    (2.0 * m2 / (r.d_max * r.d_max)).min(a_min * a_min - 1.0)
}

/// The least [`phong_point_bound`] at a point of `reach`: its lower end
/// is at most `(d/r_max)^3`, so the bound is at least `(1 + rho/d)^3 - 1`.
pub fn lobe_point_bound_least(e1: DVec3, e2: DVec3, r: &Reach) -> f64 {
    let (rho, _) = rho_m2(e1, e2);
    (1.0 + rho / r.d_max).powi(3) - 1.0
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::Rng;
    use crate::shading::area_lambert::lambert_paper;
    use crate::shading::cases::{Case, cases_at, stiff_cases};
    use crate::shading::point_light::point_baseline_e;

    /// `c`, `h` and the edges of a case's light, in f64.
    fn seen(c: &Case) -> (V3<f64>, f64, V3<f64>, V3<f64>) {
        let g = c.light.geom::<f64>();
        let (cc, h) = centre_and_height(&g, V3::from_d(c.p));
        (cc, h, g.edge1, g.edge2)
    }

    fn rel(x: f64, exact: f64) -> f64 {
        if exact == 0.0 {
            if x == 0.0 { 0.0 } else { f64::INFINITY }
        } else {
            (x - exact).abs() / exact
        }
    }

    fn measured(c: &Case) -> (f64, f64, f64) {
        let g = c.light.geom::<f64>();
        let (p, n) = (V3::from_d(c.p), V3::from_d(c.n));
        let exact = lambert_exact(&g, p, n);
        let rel = |x: f64| rel(x, exact);
        let l = &c.light;
        (
            rel(lambert_paper(&g, p, n, DistanceModel::Centre)),
            rel(lambert_paper(&g, p, n, DistanceModel::Mean)),
            rel(point_baseline_e(l.corner(), l.edge1(), l.edge2(), c.p, c.n)),
        )
    }

    /// Random lights at d^2/A 0.25 .. 1024, normals toward them and at
    /// random, the named stiff cases and every case of `report
    /// gpu-stiff`'s area sweep.
    fn all_cases() -> Vec<Case> {
        let mut rng = Rng::new(1501);
        let mut out = stiff_cases();
        for (_, cases) in crate::shading::cases::area_regimes() {
            out.extend(cases);
        }
        for (i, q) in [0.25, 1.0, 4.0, 16.0, 64.0, 256.0, 1024.0]
            .into_iter()
            .enumerate()
        {
            for c in cases_at(q, 1, 300, 70 + i as u64) {
                let n = rng.unit_vector();
                let n = if n.dot(c.light.corner() - c.p) > 0.0 {
                    n
                } else {
                    -n
                };
                out.push(Case { n, ..c.clone() });
                out.push(c);
            }
        }
        out
    }

    #[test]
    fn no_bound_is_below_the_measured_error() {
        // Slack for the exact form's own error: 1.3e-11 on the 1e-12-area
        // light (its quadrature fallback, section 2), ~1e-14 elsewhere.
        let mut checked = [0usize; 3];
        let cases = all_cases();
        eprintln!("{} cases", cases.len());
        for c in cases {
            let (cc, h, e1, e2) = seen(&c);
            if !(h > 0.0) {
                continue; // behind the light: every form is 0
            }
            let (centre, mean, point) = measured(&c);
            let bounds = [
                lambert_paper_bound(cc, h, e1, e2, DistanceModel::Centre),
                lambert_paper_bound(cc, h, e1, e2, DistanceModel::Mean),
                point_bound(cc, h, e1, e2, V3::from_d(c.n)),
            ];
            for (k, (m, b)) in [centre, mean, point].into_iter().zip(bounds).enumerate() {
                assert!(
                    m <= b * (1.0 + 1e-9) + 1e-10,
                    "{} form {k}: measured {m:e} > bound {b:e}",
                    c.name
                );
                if b < unbounded() {
                    checked[k] += 1;
                }
            }
        }
        // Most cases have a finite bound to check (the point form's is
        // infinite where the horizon may cut the light).
        assert!(checked.iter().all(|&k| k > 2000), "{checked:?}");
    }

    #[test]
    fn the_bounds_are_tight_enough_to_pick_the_cheap_forms_far_away() {
        // Medians over random lights facing the normal, against the
        // measured median error at the same d^2/A. The point bound is
        // second order: within 30x of its error (measured 10x to 12x).
        // The paper's is first order against an error that falls faster
        // (measured 150x at d^2/A = 16, 970x at 1024): held to 2000x.
        for q in [16.0, 64.0, 256.0, 1024.0] {
            let cases = cases_at(q, 1, 300, 900);
            let mut rows: Vec<[f64; 4]> = cases
                .iter()
                .map(|c| {
                    let (cc, h, e1, e2) = seen(c);
                    let (_, mean, point) = measured(c);
                    [
                        lambert_paper_bound(cc, h, e1, e2, DistanceModel::Mean),
                        mean,
                        point_bound(cc, h, e1, e2, V3::from_d(c.n)),
                        point,
                    ]
                })
                .collect();
            let median = |k: usize, rows: &mut Vec<[f64; 4]>| {
                rows.sort_by(|a, b| a[k].total_cmp(&b[k]));
                rows[rows.len() / 2][k]
            };
            let (bm, mm, bp, mp) = (
                median(0, &mut rows),
                median(1, &mut rows),
                median(2, &mut rows),
                median(3, &mut rows),
            );
            assert!(
                bm <= 2000.0 * mm && bp <= 30.0 * mp,
                "d2/A {q}: mean {bm:e} vs {mm:e}, point {bp:e} vs {mp:e}"
            );
            eprintln!(
                "d2/A {q}: paper-mean bound {bm:.2e} (measured {mm:.2e}); point bound {bp:.2e} (measured {mp:.2e})"
            );
        }
    }

    #[test]
    fn the_lobes_point_bound_is_never_below_its_measured_error() {
        // S_point = A h/d^3 max(0, R.w)^s against phong-exact, at s = 1,
        // 24, 100, 1000 with R near the light and normals at random.
        let mut rng = Rng::new(77);
        let mut checked = 0;
        for s in [1u32, 24, 100, 1000] {
            for c in all_cases() {
                let (cc, h, e1, e2) = seen(&c);
                if !(h > 0.0) {
                    continue;
                }
                let r = if rng.range(0.0, 1.0) < 0.5 {
                    c.r
                } else {
                    (cc.to_d().normalize() + rng.unit_vector() * 0.05).normalize()
                };
                let (p, n, rr) = (V3::from_d(c.p), V3::from_d(c.n), V3::from_d(r));
                let g = c.light.geom::<f64>();
                let exact = phong_exact(&g, p, n, rr, s);
                let d = cc.length();
                let point = h / (d * d * d) * (rr.dot(cc) / d).max(0.0).powi(s as i32);
                let b = phong_point_bound(cc, h, e1, e2, n, rr, s);
                let m = rel(point, exact);
                if b >= unbounded() {
                    continue; // no claim
                }
                // The recurrence's own error (1e-9 relative at s = 1000).
                assert!(
                    m <= b * (1.0 + 1e-6) + 1e-8,
                    "{} s = {s}: {m:e} > {b:e}",
                    c.name
                );
                if b < 1.0 {
                    checked += 1;
                }
            }
        }
        // Bounds below 1 checked (few are small: the lobe's bound is first
        // order in alpha s tan(theta)).
        assert!(checked > 1000, "{checked}");
    }

    #[test]
    fn the_auto_forms_hold_their_budget_on_every_case() {
        // The rule picks by the bounds, so its error is at most EPS; in
        // f64 against the exact forms, every case, 1e-1 .. 1e-6.
        for p in 1..=6 {
            let eps = budget(p);
            let mut picked_cheap = 0;
            for c in all_cases() {
                let g = c.light.geom::<f64>();
                let (pp, n, r) = (V3::from_d(c.p), V3::from_d(c.n), V3::from_d(c.r));
                let e = lambert_auto(&g, pp, n, eps);
                let exact = lambert_exact(&g, pp, n);
                let m = rel(e, exact);
                assert!(
                    m <= eps * (1.0 + 1e-9) + 1e-10,
                    "{} eps {eps:e}: E {m:e}",
                    c.name
                );
                if e != exact {
                    picked_cheap += 1;
                }
                let sv = phong_auto(&g, pp, n, r, 24, eps);
                let se = phong_exact(&g, pp, n, r, 24);
                let m = rel(sv, se);
                assert!(
                    m <= eps * (1.0 + 1e-6) + 1e-8,
                    "{} eps {eps:e}: S {m:e}",
                    c.name
                );
            }
            eprintln!("eps {eps:e}: E by a cheap form on {picked_cheap} cases");
            if p <= 2 {
                assert!(
                    picked_cheap > 100,
                    "eps {eps:e}: {picked_cheap} cheap picks"
                );
            }
        }
    }

    #[test]
    fn a_reachs_bounds_hold_at_every_point_of_it() {
        // Random lights and boxes (some straddling the light's plane, some
        // near, some far): at random points of each box in front of the
        // light, with random normals and reflections, the paper's bound is
        // at most paper_bound_over and, where the light is above the
        // horizon, every cheap form's bound is at least the least bounds; so a frame's per-light form
        // never takes a cheap form a pixel's own rule would refuse, and
        // never refuses one it would take. The box's corners are sampled
        // too, where the extremes lie.
        let mut rng = Rng::new(1515);
        let (mut checked, mut tight) = (0, 0f64);
        for case in 0..400 {
            let side = 10f64.powf(rng.range(-3.0, 0.0));
            let corner = DVec3::new(
                rng.range(-1.0, 1.0),
                rng.range(2.0, 3.0),
                rng.range(-1.0, 1.0),
            );
            let e1 = rng.unit_vector() * side * rng.range(0.3, 1.0);
            let e2 = e1.cross(rng.unit_vector()).normalize() * side * rng.range(0.3, 1.0);
            let centre = DVec3::new(
                rng.range(-3.0, 3.0),
                rng.range(-3.0, 1.5),
                rng.range(-3.0, 3.0),
            );
            let half = DVec3::new(
                rng.range(0.05, 2.0),
                rng.range(0.05, 2.0),
                rng.range(0.05, 2.0),
            );
            let (lo, hi) = (centre - half, centre + half);
            let Some(reach) = box_reach(corner, e1, e2, lo, hi) else {
                continue;
            };
            let light = crate::shading::Emitter::new(corner, e1, e2, [1.0; 3]).unwrap();
            let g = light.geom::<f64>();
            let upper = paper_bound_over(e1, e2, &reach);
            let (least_e, least_s) = (
                cheap_e_bound_least(e1, e2, &reach),
                lobe_point_bound_least(e1, e2, &reach),
            );
            for k in 0..64 {
                let q = if k < 8 {
                    DVec3::new(
                        if k & 1 == 0 { lo.x } else { hi.x },
                        if k & 2 == 0 { lo.y } else { hi.y },
                        if k & 4 == 0 { lo.z } else { hi.z },
                    )
                } else {
                    lo + (hi - lo) * DVec3::new(rng.uniform(), rng.uniform(), rng.uniform())
                };
                let (c, h) = centre_and_height(&g, V3::from_d(q));
                if !(h > 0.0) {
                    continue;
                }
                let (n, r) = (V3::from_d(rng.unit_vector()), V3::from_d(rng.unit_vector()));
                let paper = lambert_paper_bound(c, h, g.edge1, g.edge2, DistanceModel::Mean);
                assert!(
                    paper <= upper * (1.0 + 1e-12),
                    "case {case}: {paper:e} > {upper:e}"
                );
                tight = tight.max(paper / upper);
                let point = point_bound(c, h, g.edge1, g.edge2, n);
                if point > 0.0 {
                    assert!(point.min(paper) >= least_e * (1.0 - 1e-12), "case {case}");
                }
                let lobe = phong_point_bound(c, h, g.edge1, g.edge2, n, r, 24);
                assert!(lobe >= least_s * (1.0 - 1e-12), "case {case}");
                checked += 1;
            }
        }
        assert!(checked > 5000, "{checked}");
        // The box's own points come near the bound it states.
        assert!(tight > 0.5, "{tight}");
    }
}
