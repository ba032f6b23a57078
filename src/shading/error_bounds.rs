//! A priori bounds on the relative error of the cheap irradiance forms
//! against the exact `E` (docs/math.md section 15): the paper's
//! constant-distance model (section 1) and the point baseline (section 8).
//! What a per-pixel error budget selects by; computed from the light's
//! geometry and the shading point and normal alone, never from the exact
//! value. f64.

use super::area_lambert::{DistanceModel, distance_sq};
use super::light::LightGeom;
use super::real::V3;
use glam::DVec3;

/// What the bounds read of a light seen from `p`.
struct Shape {
    /// The centre relative to `p`, its length, and `p`'s height over the
    /// light's plane.
    c: DVec3,
    d: f64,
    h: f64,
    /// The largest `|q - c|` over the light (half its longer diagonal).
    rho: f64,
    /// The smallest and largest `|q - p|` over the light, bounded:
    /// `max(h, d - rho)` and `d + rho`.
    r_min: f64,
    r_max: f64,
}

fn shape(g: &LightGeom<f64>, p: DVec3) -> Shape {
    let (e1, e2) = (g.edge1.to_d(), g.edge2.to_d());
    let c = g.corner.to_d() + (e1 + e2) * 0.5 - p;
    let d = c.length();
    let h = -g.normal.to_d().dot(c);
    let rho = 0.5 * (e1 + e2).length().max((e1 - e2).length());
    Shape {
        c,
        d,
        h,
        rho,
        r_min: h.max(d - rho),
        r_max: d + rho,
    }
}

/// A bound on `|E_paper - E| / E` for the constant-distance model `model`
/// at `p` (0 behind the light, where both are 0). Both integrate the same
/// `max(0, z)` over the light, one against `1/|q - p|^4`, the other against
/// `1/dbar^4`, so `E / E_paper` is a weighted mean of `(dbar/|q - p|)^4`
/// and lies between its extremes; the normal does not enter. First order
/// in `rho/d` against an error of second order: loose (docs/math.md
/// section 15 gives the measured factor).
pub fn lambert_paper_bound(g: &LightGeom<f64>, p: DVec3, model: DistanceModel) -> f64 {
    let s = shape(g, p);
    if !(s.h > 0.0) {
        return 0.0;
    }
    let dbar = distance_sq(g, V3::from_d(s.c), model).sqrt();
    ((s.r_max / dbar).powi(4) - 1.0).max(1.0 - (s.r_min / dbar).powi(4))
}

/// A bound on `|E_point - E| / E` for the point baseline (the light as a
/// point of intensity `L A` at its centre) at `p` with normal `n`: infinite
/// where the horizon may cut the light (the point form cannot see that),
/// 0 behind the light or wholly below the horizon (both 0). Second order
/// in the light's angular size `rho/d` but for a term `4 t rho/d`, `t` the
/// normal's variation over the light relative to its value at the centre.
pub fn point_bound(g: &LightGeom<f64>, p: DVec3, n: DVec3) -> f64 {
    let s = shape(g, p);
    let (e1, e2) = (g.edge1.to_d(), g.edge2.to_d());
    // z = n.(q - p) over the light: n.c at the centre, +- spread at corners.
    let zc = n.dot(s.c);
    let spread = 0.5 * (n.dot(e1).abs() + n.dot(e2).abs());
    if !(s.h > 0.0) || zc + spread <= 0.0 {
        return 0.0;
    }
    if !(zc > spread) {
        return f64::INFINITY;
    }
    let t = spread / zc;
    let (d, d2) = (s.d, s.d * s.d);
    // Second moments over the light (exact for a parallelogram):
    // mean |q - c|^2 and mean (w.(q - c))^2, w the unit direction to c.
    let m2 = (e1.length_squared() + e2.length_squared()) / 12.0;
    let w = s.c / d;
    let q2 = (w.dot(e1).powi(2) + w.dot(e2).powi(2)) / 12.0;
    // g = (d/|q - p|)^4 = (1 + u)^-2, u = (2 c.(q - c) + |q - c|^2)/d^2:
    // g - 1 = -2u + R, 0 <= R <= 3 u^2 (r_min/d)^-8; the means of u's
    // linear part and of n.(q - c) vanish.
    let big_g = ((d / s.r_min).powi(4) - 1.0).max(1.0 - (d / s.r_max).powi(4));
    let mean_u2 = 8.0 * q2 / d2 + 2.0 * s.rho * s.rho * m2 / (d2 * d2);
    let r_max = 3.0 * mean_u2 / (s.r_min / d).powi(8);
    let lower = -2.0 * m2 / d2 - t * big_g;
    let upper = -2.0 * m2 / d2 + r_max + t * big_g;
    let x = lower.abs().max(upper.abs());
    if x < 1.0 {
        x / (1.0 - x)
    } else {
        f64::INFINITY
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::Rng;
    use crate::shading::area_lambert::{lambert_exact, lambert_paper};
    use crate::shading::point_light::point_baseline_e;
    use crate::technique::{Case, cases_at, stiff_cases};

    fn measured(c: &Case) -> (f64, f64, f64) {
        let g = c.light.geom::<f64>();
        let (p, n) = (V3::from_d(c.p), V3::from_d(c.n));
        let exact = lambert_exact(&g, p, n);
        let rel = |x: f64| {
            if exact == 0.0 {
                if x == 0.0 { 0.0 } else { f64::INFINITY }
            } else {
                (x - exact).abs() / exact
            }
        };
        let l = &c.light;
        (
            rel(lambert_paper(&g, p, n, DistanceModel::Centre)),
            rel(lambert_paper(&g, p, n, DistanceModel::Mean)),
            rel(point_baseline_e(l.corner(), l.edge1(), l.edge2(), c.p, c.n)),
        )
    }

    /// Random lights at d^2/A 0.25 .. 1024, normals toward them and at
    /// random, and the named stiff cases.
    fn all_cases() -> Vec<Case> {
        let mut rng = Rng::new(1501);
        let mut out = stiff_cases();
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
        for c in all_cases() {
            let g = c.light.geom::<f64>();
            let (centre, mean, point) = measured(&c);
            let bounds = [
                lambert_paper_bound(&g, c.p, DistanceModel::Centre),
                lambert_paper_bound(&g, c.p, DistanceModel::Mean),
                point_bound(&g, c.p, c.n),
            ];
            for (k, (m, b)) in [centre, mean, point].into_iter().zip(bounds).enumerate() {
                assert!(
                    m <= b * (1.0 + 1e-9) + 1e-10,
                    "{} form {k}: measured {m:e} > bound {b:e}",
                    c.name
                );
                if b.is_finite() {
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
                    let g = c.light.geom::<f64>();
                    let (_, mean, point) = measured(c);
                    [
                        lambert_paper_bound(&g, c.p, DistanceModel::Mean),
                        mean,
                        point_bound(&g, c.p, c.n),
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
}
