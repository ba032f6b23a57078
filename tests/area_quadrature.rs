//! Every rectangle-light method against brute-force adaptive quadrature of
//! its own integrand (tests/common), over 1000 random configurations with a
//! fixed seed: generic, straddling the horizon, behind the surface, facing
//! away, and touching the surface.
//!
//! Tolerances: the paper's models are exact closed forms of their own
//! (approximated) integrand, so they must match to 1e-9 relative; the exact
//! models to 1e-7 of the exact integrand (the quadrature itself is asked for
//! 1e-12). A floor of 1e-12 x the light's unclipped solid angle per area
//! stops near-zero values (a light barely above the horizon) from demanding
//! more than the quadrature's own absolute accuracy. Monte Carlo must land
//! within 4 standard errors.

mod common;

use closedlight::rng::Rng;
use closedlight::shading::monte_carlo::{Integrand, mc_area, mc_solid_angle};
use closedlight::shading::{DistanceModel, V3, area_lambert as al, area_phong as ap};
use common::*;

fn count() -> usize {
    std::env::var("CL_COUNT")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(1000)
}
const SEED: u64 = 0x5eed_2026;

fn check(
    name: &str,
    got: f64,
    want: f64,
    rel: f64,
    floor: f64,
    c: &Config,
    fails: &mut Vec<String>,
) {
    let ok = got.is_finite() && got >= 0.0 && (got - want).abs() <= rel * want.abs() + floor;
    if !ok {
        fails.push(format!(
            "{name}: got {got:e}, quadrature {want:e} (rel {:e}) {:?} s={} d2/A={:.3}",
            (got - want).abs() / want.abs(),
            c.category,
            c.s,
            (c.light.corner() + (c.light.edge1() + c.light.edge2()) * 0.5 - c.p).length_squared()
                / c.light.area()
        ));
    }
}

fn report(fails: Vec<String>) {
    if !fails.is_empty() {
        panic!(
            "{} failures, first ones:\n{}",
            fails.len(),
            fails[..fails.len().min(12)].join("\n")
        );
    }
}

#[test]
fn lambert_methods_match_quadrature() {
    let mut fails = Vec::new();
    for c in configs(SEED, count()) {
        let g = c.light.geom::<f64>();
        let (p, n) = (V3::from_d(c.p), V3::from_d(c.n));
        let floor = 1e-12 * ref_scale(&c);
        check(
            "lambert-exact",
            al::lambert_exact(&g, p, n),
            ref_lambert_exact(&c),
            1e-7,
            floor,
            &c,
            &mut fails,
        );
        for (mean, model) in [(false, DistanceModel::Centre), (true, DistanceModel::Mean)] {
            let want = ref_lambert_paper(&c, mean);
            check(
                &format!("lambert-paper-{model:?}"),
                al::lambert_paper(&g, p, n, model),
                want,
                1e-9,
                floor,
                &c,
                &mut fails,
            );
        }
    }
    report(fails);
}

#[test]
fn phong_exact_matches_quadrature() {
    let mut fails = Vec::new();
    for c in configs(SEED, count()) {
        let g = c.light.geom::<f64>();
        let (p, n, r) = (V3::from_d(c.p), V3::from_d(c.n), V3::from_d(c.r));
        let floor = 1e-12 * ref_scale(&c);
        check(
            "phong-exact",
            ap::phong_exact(&g, p, n, r, c.s),
            ref_phong_exact(&c),
            1e-7,
            floor,
            &c,
            &mut fails,
        );
    }
    report(fails);
}

#[test]
fn phong_paper_models_match_quadrature() {
    let mut fails = Vec::new();
    for c in configs(SEED, count()) {
        let g = c.light.geom::<f64>();
        let (p, n, r) = (V3::from_d(c.p), V3::from_d(c.n), V3::from_d(c.r));
        for (mean, model) in [(false, DistanceModel::Centre), (true, DistanceModel::Mean)] {
            let want = ref_phong_paper(&c, mean);
            let floor = 1e-12 * ref_scale(&c);
            let stable = ap::phong_paper_stable(&g, p, n, r, c.s as f64, model);
            check(
                &format!("phong-paper-stable-{model:?}"),
                stable,
                want,
                1e-9,
                floor,
                &c,
                &mut fails,
            );
            // The trinomial expansion cancels in f64 too as s grows; it is held to
            // 1e-9 only where its terms stay representable (s <= 24, measured).
            if c.s <= 24 {
                let tri = ap::phong_paper_trinomial(&g, p, n, r, c.s, model);
                check(
                    &format!("phong-paper-trinomial-{model:?}"),
                    tri,
                    want,
                    1e-9,
                    floor,
                    &c,
                    &mut fails,
                );
            }
        }
    }
    report(fails);
}

/// Monte Carlo against the reference, in units of the estimator's *true*
/// standard error `sqrt((E[Y^2] - E[Y]^2)/N)` with `E[Y^2]` by quadrature:
/// the sample standard error is itself unreliable for peaky integrands (a
/// Phong lobe that few samples hit), so it is checked separately, as a median
/// ratio to the true one over the configurations where most samples are
/// non-zero.
#[test]
fn monte_carlo_is_within_four_standard_errors() {
    const N: usize = 4096;
    let mut fails = Vec::new();
    let mut ratios = Vec::new();
    let mut rng = Rng::new(SEED ^ 0xabc);
    for (i, c) in configs(SEED, count()).iter().enumerate() {
        let g = c.light.geom::<f64>();
        let omega_per_area = ref_scale(c);
        for lobe in [false, true] {
            let f = if lobe {
                Integrand::Lobe {
                    r: c.r,
                    shininess: c.s as f64,
                }
            } else {
                Integrand::Irradiance
            };
            let fl = 1e-14 * omega_per_area;
            let want = integrate_terms(c, lobe, fl, |f, k| f * k);
            let second_area = integrate_terms(c, lobe, fl * fl, |f, k| (f * k) * (f * k));
            let second_solid = omega_per_area * integrate_terms(c, lobe, fl, |f, k| f * f * k);
            let support = integrate_terms(c, lobe, fl, |_, k| k) / omega_per_area;
            for (name, est, second) in [
                (
                    "mc-area",
                    mc_area(&g, c.p, c.n, &f, N, &mut rng),
                    second_area,
                ),
                (
                    "mc-solid-angle",
                    mc_solid_angle(&g, c.p, c.n, &f, N, &mut rng),
                    second_solid,
                ),
            ] {
                if want > 0.0 && want < 1e-150 {
                    // E[Y^2] ~ want^2 underflows f64: no true error to compare with.
                    continue;
                }
                let true_se = ((second - want * want).max(0.0) / N as f64).sqrt();
                let dev = (est.mean - want).abs();
                if dev > 4.0 * true_se + 1e-9 * want.abs() + 1e-300 {
                    fails.push(format!(
                        "#{i} {name} lobe={lobe}: {:e} vs {want:e}, true se {true_se:e}",
                        est.mean
                    ));
                }
                if name == "mc-solid-angle" && support > 0.5 && true_se > 0.0 {
                    ratios.push(est.stderr / true_se);
                }
            }
        }
    }
    report(fails);
    ratios.sort_by(f64::total_cmp);
    let med = ratios[ratios.len() / 2];
    // For N = 4096 the sample standard deviation is within a few % of the true one.
    assert!(
        (med - 1.0).abs() < 0.05,
        "median reported/true stderr = {med} over {}",
        ratios.len()
    );
}
