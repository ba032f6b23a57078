//! The named stiff cases (`closedlight::technique::stiff_cases`, also tabulated by
//! `closedlight report stiff`): every method finite and non-negative, and
//! within tolerance of brute-force quadrature of its own integrand, or of an
//! exact or asymptotic formula where quadrature cannot resolve the integrand
//! (the reason is given at each such case).
//!
//! Tolerances as in tests/area_quadrature.rs: exact methods 1e-7 relative,
//! the paper's models 1e-9, plus a floor of 1e-12 x the light's unclipped
//! solid angle per area.

mod common;

use closedlight::shading::area_phong::{TRINOMIAL_MAX_SHININESS, phong_paper_stable_ln};
use closedlight::shading::quadrature::integrate_unit_square;
use closedlight::shading::{DistanceModel, V3};
use closedlight::technique::{AreaMethod, closed_form_methods};
use closedlight::technique::{Case, mean_kernel, stiff_cases};
use common::*;
use std::f64::consts::PI;

fn config(c: &Case) -> Config {
    Config {
        light: c.light.clone(),
        p: c.p,
        n: c.n,
        r: c.r,
        s: c.s,
        category: Category::Generic,
    }
}

fn case(name: &str) -> Case {
    stiff_cases()
        .into_iter()
        .find(|c| c.name.starts_with(name))
        .unwrap_or_else(|| panic!("no stiff case {name:?}"))
}

/// What a method must reproduce for a case, by quadrature of its own integrand.
fn quadrature_reference(m: AreaMethod, c: &Config) -> f64 {
    match m {
        AreaMethod::LambertExact => ref_lambert_exact(c),
        AreaMethod::LambertPaper(d) => ref_lambert_paper(c, d == DistanceModel::Mean),
        AreaMethod::PhongExact => ref_phong_exact(c),
        AreaMethod::PhongLtc => ref_phong_ltc(c),
        AreaMethod::PhongPaperTrinomial(d) | AreaMethod::PhongPaperStable(d) => {
            ref_phong_paper(c, d == DistanceModel::Mean)
        }
        _ => unreachable!(),
    }
}

fn tolerance(m: AreaMethod) -> f64 {
    match m {
        AreaMethod::LambertExact | AreaMethod::PhongExact | AreaMethod::PhongLtc => 1e-7,
        _ => 1e-9,
    }
}

fn assert_close(name: &str, m: AreaMethod, got: f64, want: f64, rel: f64, floor: f64) {
    assert!(
        got.is_finite() && got >= 0.0,
        "{name} / {m}: {got} is not finite and >= 0"
    );
    assert!(
        (got - want).abs() <= rel * want.abs() + floor,
        "{name} / {m}: {got:e} vs {want:e} (rel {:e}, tol {rel:e})",
        (got - want).abs() / want.abs()
    );
}

/// Every closed form against quadrature of its own integrand on a case,
/// skipping the methods listed in `except` (checked by the caller instead).
fn check_case_by_quadrature(name: &str, except: &[AreaMethod]) {
    let c = case(name);
    let cfg = config(&c);
    let floor = 1e-12 * ref_scale(&cfg);
    for m in closed_form_methods() {
        if except.contains(&m) {
            continue;
        }
        if matches!(m, AreaMethod::PhongPaperTrinomial(_)) && c.s > 24 {
            continue; // f64 cancellation beyond s = 24: see area_known.rs
        }
        let got = mean_kernel::<f64>(m, &c);
        assert_close(
            name,
            m,
            got,
            quadrature_reference(m, &cfg),
            tolerance(m),
            floor,
        );
    }
}

#[test]
fn corner_exactly_on_the_horizon() {
    check_case_by_quadrature("corner exactly on the horizon", &[]);
}

#[test]
fn edge_parallel_to_the_horizon_exactly() {
    check_case_by_quadrature("edge parallel to the horizon, n.e1 = 0", &[]);
}

#[test]
fn edge_parallel_to_the_horizon_within_1e_12() {
    check_case_by_quadrature("edge parallel to the horizon, n.e1 = 1e-12", &[]);
    // And continuous with the exact-zero case (the divided-difference form
    // would cancel here; the clip does not).
    let (a, b) = (
        case("edge parallel to the horizon, n.e1 = 0"),
        case("edge parallel to the horizon, n.e1 = 1e-12"),
    );
    for m in closed_form_methods() {
        let (x, y) = (mean_kernel::<f64>(m, &a), mean_kernel::<f64>(m, &b));
        assert!((x - y).abs() <= 1e-10 * x.abs(), "{m}: {x} vs {y}");
    }
}

#[test]
fn light_standing_on_the_horizon() {
    check_case_by_quadrature("light standing on the horizon", &[]);
}

#[test]
fn light_area_1e_12() {
    check_case_by_quadrature("area 1e-12", &[]);
    // The closed forms cancel like eps * r/size here; the exact methods must
    // have switched to quadrature and still agree with the point-light
    // formula I cos_l cos_s / r^2 to O(size^2/r^2) = 1e-12.
    let c = case("area 1e-12");
    let x = c.light.corner() + (c.light.edge1() + c.light.edge2()) * 0.5 - c.p;
    let r2 = x.length_squared();
    let w = x / r2.sqrt();
    let point = c.light.normal().dot(-w) * c.n.dot(w) / r2;
    let got = mean_kernel::<f64>(AreaMethod::LambertExact, &c);
    assert!(
        (got - point).abs() < 1e-10 * point,
        "{got} vs point {point}"
    );
}

/// `E/L` of a centred square of half-width `a` at height `h` lies between the
/// inscribed and circumscribed discs: `pi a^2/(a^2+h^2) <= E/L <= pi 2a^2/(2a^2+h^2)`;
/// the lobe integral for `R` along the axis between `2 pi (1 - cos^(s+1) theta)/(s+1)`
/// for the two discs' angular radii.
fn disc_bounds(a: f64, h: f64, s: f64) -> ((f64, f64), (f64, f64)) {
    let e = (
        PI * a * a / (a * a + h * h),
        PI * 2.0 * a * a / (2.0 * a * a + h * h),
    );
    let lobe = |rad: f64| {
        let cos = h / (rad * rad + h * h).sqrt();
        2.0 * PI * (1.0 - cos.powf(s + 1.0)) / (s + 1.0)
    };
    (e, (lobe(a), lobe(a * 2f64.sqrt())))
}

fn check_hemisphere_filling(name: &str, a: f64, h: f64) {
    // Quadrature cannot resolve these exact integrands (all of the mass sits
    // in a 1e-6 corner of the parameter square), so the exact methods are
    // held to the disc bounds; the paper's models are polynomials in (u, v)
    // and quadrature handles them.
    let c = case(name);
    let area = c.light.area();
    let ((elo, ehi), (slo, shi)) = disc_bounds(a, h, c.s as f64);
    let e = mean_kernel::<f64>(AreaMethod::LambertExact, &c) * area;
    assert!(
        e >= elo * (1.0 - 1e-12) && e <= ehi * (1.0 + 1e-12),
        "{name}: E/L = {e}, bounds [{elo}, {ehi}]"
    );
    let s = mean_kernel::<f64>(AreaMethod::PhongExact, &c) * area;
    assert!(
        s >= slo * (1.0 - 1e-9) && s <= shi * (1.0 + 1e-9),
        "{name}: S/L = {s}, bounds [{slo}, {shi}]"
    );
    check_case_by_quadrature(name, &[AreaMethod::LambertExact, AreaMethod::PhongExact]);
}

#[test]
fn light_area_1e6_fills_the_hemisphere() {
    check_hemisphere_filling("area 1e6", 500.0, 1.0);
}

#[test]
fn distance_1e_minus_6_fills_the_hemisphere() {
    check_hemisphere_filling("distance 1e-6", 0.5, 1e-6);
}

#[test]
fn distance_1e6() {
    check_case_by_quadrature("distance 1e6", &[]);
}

#[test]
fn shininess_0_and_1() {
    check_case_by_quadrature("shininess 0", &[]);
    check_case_by_quadrature("shininess 1", &[]);
}

/// `S` of a lobe whose axis points into the light, far from its edges
/// (angular margin ~0.3 rad, so cos^(s+1) of it is below e^-45): `2 pi/(s+1)`.
fn check_high_shininess(name: &str) {
    let c = case(name);
    let s = c.s as f64;
    let got = mean_kernel::<f64>(AreaMethod::PhongExact, &c) * c.light.area();
    let want = 2.0 * PI / (s + 1.0);
    assert!(
        (got - want).abs() <= 1e-7 * want,
        "{name}: {got} vs 2 pi/(s+1) = {want}"
    );
}

#[test]
fn shininess_1e3() {
    check_high_shininess("shininess 1e3");
    check_case_by_quadrature("shininess 1e3", &[AreaMethod::PhongExact]);
}

#[test]
fn shininess_1e4() {
    check_high_shininess("shininess 1e4");
    let c = case("shininess 1e4");
    let cfg = config(&c);
    for m in closed_form_methods() {
        if !m.is_phong() {
            let got = mean_kernel::<f64>(m, &c);
            assert_close(
                "shininess 1e4",
                m,
                got,
                quadrature_reference(m, &cfg),
                tolerance(m),
                0.0,
            );
        }
    }
    assert!(
        c.s > TRINOMIAL_MAX_SHININESS,
        "the trinomial refuses s = 1e4"
    );
    // The paper's model with the centre distance exceeds f64 here ((z/d)^1e4
    // with z/d up to 1.07); its logarithm must still be right. Reference: the
    // quadrature of (z/zmax)^s, scaled back in log space.
    for (model, mean) in [(DistanceModel::Centre, false), (DistanceModel::Mean, true)] {
        let g = c.light.geom::<f64>();
        let (p, n, r) = (V3::from_d(c.p), V3::from_d(c.n), V3::from_d(c.r));
        let ln = phong_paper_stable_ln(&g, p, n, r, c.s as f64, model).expect("non-zero");
        let d = ref_d2(&c.light, c.p, mean).sqrt();
        let h = c.light.normal().dot(c.p - c.light.corner());
        let zmax = light_corners(&c.light)
            .iter()
            .map(|q| c.r.dot(*q - c.p))
            .fold(0.0, f64::max);
        let f = |u: f64, v: f64| {
            let x = c.light.corner() + c.light.edge1() * u + c.light.edge2() * v - c.p;
            let z = c.r.dot(x);
            if z <= 0.0 || c.n.dot(x) < 0.0 {
                0.0
            } else {
                (z / zmax).powf(c.s as f64)
            }
        };
        let lines = [[
            c.r.dot(c.light.corner() - c.p),
            c.r.dot(c.light.edge1()),
            c.r.dot(c.light.edge2()),
        ]];
        let scaled = integrate_unit_square(&f, &lines, 1e-12, 0.0);
        let want = (h / d.powi(3)).ln() + c.s as f64 * (zmax / d).ln() + scaled.ln();
        assert!(
            (ln - want).abs() < 1e-8 * want.abs().max(1.0),
            "{model:?}: ln {ln} vs {want}"
        );
        if model == DistanceModel::Mean {
            let v = mean_kernel::<f64>(AreaMethod::PhongPaperStable(model), &c);
            assert!(
                v.is_finite() && v > 0.0,
                "mean-distance model is representable: {v}"
            );
        }
    }
}

#[test]
fn grazing_normals() {
    check_case_by_quadrature("grazing normal", &[]);
    check_case_by_quadrature("normal exactly perpendicular", &[]);
}

#[test]
fn mirror_direction_exactly_on_the_light_edge() {
    check_case_by_quadrature("R exactly on the light's edge", &[]);
}

#[test]
fn small_light_far_from_the_lobe_axis() {
    // The case that cancels catastrophically in a pure recurrence.
    check_case_by_quadrature("small light 30 deg off the lobe axis", &[]);
    // f32: the running bound must route it to quadrature, keeping it within 1e-4.
    let c = case("small light 30 deg off the lobe axis");
    let (x64, x32) = (
        mean_kernel::<f64>(AreaMethod::PhongExact, &c),
        mean_kernel::<f32>(AreaMethod::PhongExact, &c) as f64,
    );
    assert!((x32 - x64).abs() < 1e-4 * x64, "f32 {x32} vs f64 {x64}");
}

#[test]
fn every_stiff_value_is_finite_and_non_negative_in_f64_and_f32() {
    for c in stiff_cases() {
        for m in closed_form_methods() {
            if matches!(m, AreaMethod::PhongPaperTrinomial(_)) && c.s > TRINOMIAL_MAX_SHININESS {
                continue;
            }
            // The centre-distance paper model at s = 1e4 exceeds f64 by its own
            // definition (see shininess_1e4); everything else must be finite.
            if m == AreaMethod::PhongPaperStable(DistanceModel::Centre) && c.s == 10000 {
                continue;
            }
            let v = mean_kernel::<f64>(m, &c);
            assert!(v.is_finite() && v >= 0.0, "{} / {m}: f64 {v}", c.name);
            // In f32 the exact methods must stay finite and non-negative everywhere.
            if matches!(m, AreaMethod::LambertExact | AreaMethod::PhongExact) {
                let v = mean_kernel::<f32>(m, &c);
                assert!(v.is_finite() && v >= 0.0, "{} / {m}: f32 {v}", c.name);
            }
        }
    }
}
