//! The Rust twins of the shaders' stability paths (docs/math.md sections 2
//! and 4) against the f64 oracle: the centred Lambert sum
//! (`quad_tau1_centred`) and the small-light lobe quadrature
//! (`phong_small_light`), in f64 (the formula) and in f32 (the arithmetic
//! the shader does), where the plain sums they replace lose their digits.

#![allow(clippy::neg_cmp_op_on_partial_ord)] // NaN heights are behind

mod common;

use closedlight::shading::area_lambert::{lambert_exact, quad_tau1_centred};
use closedlight::shading::area_phong::{phong_exact, phong_small_light, small_light_rule};
use closedlight::shading::clip::clip_relative;
use closedlight::shading::moments::polygon_moment;
use closedlight::shading::{Emitter, Real, V3};
use closedlight::technique::stiff_cases;
use common::*;
use glam::DVec3;

/// E / (L A) by the centred sum, in precision T.
fn centred<T: Real>(l: &Emitter, p: DVec3, n: DVec3) -> T {
    let g = l.geom::<T>();
    let pt = V3::<T>::from_d(p);
    if !(g.height(pt) > T::zero()) {
        return T::zero();
    }
    let (h1, h2) = (g.edge1 * T::c(0.5), g.edge2 * T::c(0.5));
    let c = g.corner + h1 + h2 - pt;
    let tau = quad_tau1_centred(h1, h2, c, c.length(), V3::from_d(n));
    tau.max(T::zero()) / g.area
}

/// E / (L A) by the plain edge sum (what the shader does for wide lights), in T.
fn plain<T: Real>(l: &Emitter, p: DVec3, n: DVec3) -> T {
    let g = l.geom::<T>();
    let (pt, nt) = (V3::<T>::from_d(p), V3::<T>::from_d(n));
    let poly = clip_relative(&g.corners(), pt, &[nt]);
    if poly.is_empty() || !(g.height(pt) > T::zero()) {
        return T::zero();
    }
    polygon_moment(&poly, nt, 1, g.centre() - pt)
        .value
        .max(T::zero())
        / g.area
}

fn oracle_e(l: &Emitter, p: DVec3, n: DVec3) -> f64 {
    lambert_exact(&l.geom::<f64>(), V3::from_d(p), V3::from_d(n))
}

#[test]
fn centred_lambert_sum_matches_the_oracle() {
    // The same integral: within 2e-8 relative, plus the quadrature tests'
    // floor of 1e-12 of the light's solid angle per area. Both are f64 edge
    // sums that cancel where the light is mostly below the horizon; the
    // oracle falls back to quadrature at 1.5e-9 of its running bound, and
    // the centred sum cancels to about 1e-8 there (measured worst 6.8e-9).
    let mut worst = 0.0f64;
    for c in configs(71, 400) {
        let (got, want) = (
            centred::<f64>(&c.light, c.p, c.n),
            oracle_e(&c.light, c.p, c.n),
        );
        let err = (got - want).abs() / (want.abs() + 1e-12 * ref_scale(&c));
        worst = worst.max(err);
    }
    for c in stiff_cases() {
        let (got, want) = (
            centred::<f64>(&c.light, c.p, c.n),
            oracle_e(&c.light, c.p, c.n),
        );
        let err = (got - want).abs() / (want.abs() + 1e-300);
        assert!(err < 2e-8, "{}: {got} vs {want}", c.name);
    }
    assert!(worst < 2e-8, "worst {worst:e}");
}

fn square_above(size: f64, height: f64) -> Emitter {
    Emitter::new(
        DVec3::new(0.2 - size / 2.0, -size / 2.0, height),
        DVec3::new(0.0, size, 0.0),
        DVec3::new(size, 0.0, 0.0),
        [1.0; 3],
    )
    .unwrap()
}

#[test]
fn centred_sum_keeps_f32_precision_for_small_and_distant_lights() {
    // Lights of angular size 1e-6 .. 1e-3, one crossing the horizon: the
    // f32 centred sum within 2e-5 relative of the f64 oracle (measured
    // worst 1.2e-6), where the plain f32 sum cancels like eps/alpha (5e-3
    // off for the 1e-6 light, measured; more than 1e-3 asserted).
    let tilted = DVec3::new(0.99, 0.0, 0.14).normalize();
    let cases = [
        (square_above(1e-6, 1.0), DVec3::Z),
        (square_above(1e-4, 1.0), DVec3::Z),
        (square_above(1.0, 1e3), DVec3::Z),
        (square_above(1.0, 1e6), DVec3::Z),
        (square_above(1e-3, 1.0), tilted),
    ];
    for (l, n) in &cases {
        let want = oracle_e(l, DVec3::ZERO, *n);
        let got = centred::<f32>(l, DVec3::ZERO, *n) as f64;
        assert!(
            (got - want).abs() <= 2e-5 * want,
            "centred f32 {got} vs {want} ({l:?})"
        );
    }
    let (l, n) = &cases[0];
    let want = oracle_e(l, DVec3::ZERO, *n);
    let plain32 = plain::<f32>(l, DVec3::ZERO, *n) as f64;
    assert!(
        (plain32 - want).abs() > 1e-3 * want,
        "plain f32 {plain32} vs {want}: the case no longer needs the centred form"
    );
}

#[test]
fn phong_small_light_matches_the_oracle_in_its_regime() {
    // In its regime (angular radius < 0.25, lobe log varying <= 8 over the
    // light, wholly above R.x = 0; the horizon may cut it) the product or
    // fan Gauss-Legendre rule is within 1e-6 relative of Arvo's recurrence
    // in f64 (measured worst 1.6e-8; 7.8e-7 with the 6- and 8-point rules
    // taken wherever they apply); in f32, as the shader computes it,
    // within 3e-5 (measured 1.3e-5: at large s the exponent s (1 - R.w)
    // carries f32's rounding of the light's corners); outside it, None.
    // Normals tilted so that the horizon cuts about a quarter of the lights.
    let mut rng = closedlight::rng::Rng::new(5);
    let (mut used, mut cut, mut worst64, mut worst32) = (0, 0, 0f64, 0f64);
    let mut rules = std::collections::BTreeSet::new();
    for i in 0..1500 {
        let size = 10f64.powf(rng.range(-6.0, -0.3));
        let height = rng.range(0.8, 3.0);
        let l = square_above(size, height);
        let centre = (l.corner() + (l.edge1() + l.edge2()) * 0.5).normalize();
        let r = (centre + rng.unit_vector() * rng.range(0.0, 0.6)).normalize();
        // Every other normal nearly perpendicular to the light's direction,
        // so that the horizon cuts the light often.
        let n = if i % 2 == 0 {
            (DVec3::Z + rng.unit_vector() * rng.range(0.0, 1.2)).normalize()
        } else {
            let t = centre.cross(rng.unit_vector()).normalize();
            (t + centre * rng.range(-0.3, 0.3)).normalize()
        };
        let s = [0u32, 1, 20, 100, 1000, 10_000][(i / 2) % 6];
        let (g, p, nv, rv) = (l.geom::<f64>(), V3::zero(), V3::from_d(n), V3::from_d(r));
        let Some(small) = phong_small_light(&g, p, nv, rv, s as f64) else {
            continue;
        };
        used += 1;
        let corners = [
            l.corner(),
            l.corner() + l.edge1(),
            l.corner() + l.edge1() + l.edge2(),
            l.corner() + l.edge2(),
        ];
        if corners.iter().any(|c| n.dot(*c) <= 0.0) {
            cut += 1;
        }
        let alpha =
            0.5 * size * 2f64.sqrt() / centre.dot(l.corner() + (l.edge1() + l.edge2()) * 0.5);
        let cos_phi = r.dot(centre);
        let v = s as f64 * alpha * ((1.0 - cos_phi * cos_phi).sqrt() / cos_phi + alpha);
        rules.insert(small_light_rule(alpha, v, s as f64, cos_phi).map(|(_, count)| count));
        let want = phong_exact(&g, p, nv, rv, s);
        if want < 1e-300 {
            continue;
        }
        let e64 = (small - want).abs() / want;
        assert!(e64 <= 1e-6, "size {size:e} s {s}: {small} vs {want}");
        worst64 = worst64.max(e64);
        let small32 = phong_small_light(
            &l.geom::<f32>(),
            V3::zero(),
            V3::from_d(n),
            V3::from_d(r),
            s as f32,
        );
        // The f32 inputs may fall just outside the regime; values near
        // f32's subnormals keep fewer digits.
        if let Some(small32) = small32.filter(|_| want > 1e-30) {
            let e32 = (small32 as f64 - want).abs() / want;
            assert!(e32 <= 3e-5, "f32, size {size:e} s {s}: {small32} vs {want}");
            worst32 = worst32.max(e32);
        }
    }
    eprintln!(
        "phong_small_light: {used} in the regime, {cut} cut by the horizon; worst f64 {worst64:.1e}, f32 {worst32:.1e}; rules {rules:?}"
    );
    assert!(
        used > 300 && cut > 50,
        "only {used} cases in the regime, {cut} cut"
    );
    assert!(
        [Some(3), Some(6), Some(8)]
            .iter()
            .all(|r| rules.contains(r)),
        "not every rule taken: {rules:?}"
    );
    // Outside the regime: too wide, across R's plane, lobe too steep.
    let g = square_above(0.5, 1.0).geom::<f64>();
    let up = V3::from_d(DVec3::Z);
    assert!(phong_small_light(&g, V3::zero(), up, up, 20.0).is_none());
    let g = square_above(1e-3, 1.0).geom::<f64>();
    // R's plane through the light's centre (0.2, 0, 1).
    let across = V3::from_d(DVec3::new(1.0, 0.0, -0.2).normalize());
    assert!(phong_small_light(&g, V3::zero(), up, across, 20.0).is_none());
    let g = square_above(0.1, 1.0).geom::<f64>();
    let off = V3::from_d(DVec3::new(0.5, 0.0, 0.8).normalize());
    assert!(phong_small_light(&g, V3::zero(), up, off, 1e4).is_none());
}
