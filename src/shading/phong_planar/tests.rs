//! `phong_planar` against the f64 oracle (`phong_exact`: the recurrence
//! with its running error bound and quadrature fallback), on the regimes it
//! is for and on ordinary lights, in f64 (the formula) and in f32 (what the
//! shader computes), each case's inputs rounded to f32 first.

use super::*;
use crate::shading::Emitter;
use crate::shading::area_phong::phong_exact;
use crate::shading::cases::{Case, cases_at, edge_on_cases, touching_cases, touching_edge_cases};
use glam::DVec3;

/// The worst bounded error over the cases, each at its own shininess and
/// at `s` = 0, 1, 2, 7 and 100 (the sweep's measure: the peak is the same
/// light and point with `n` and `R` toward the light's centre), in f64 and
/// in f32.
fn worst(cases: &[Case]) -> (f64, f64, String) {
    let f = |v: DVec3| v.as_vec3().as_dvec3();
    let (mut w64, mut w32, mut at) = (0.0f64, 0.0f64, String::new());
    for c in cases {
        let l = &c.light;
        let light = Emitter::new(f(l.corner()), f(l.edge1()), f(l.edge2()), [1.0; 3]).unwrap();
        let (g, g32) = (light.geom::<f64>(), light.geom::<f32>());
        let (p, n, r) = (f(c.p), f(c.n), f(c.r));
        let to = f((l.corner() + (l.edge1() + l.edge2()) * 0.5 - p).normalize());
        for s in [c.s, 0, 1, 2, 7, 100] {
            let v = |x: DVec3| V3::from_d(x);
            let want = phong_exact(&g, v(p), v(n), v(r), s);
            let peak = phong_exact(&g, v(p), v(to), v(to), s);
            let floor = want.abs().max(peak / 200.0);
            let got64 = phong_planar(&g, v(p), v(n), v(r), s);
            let w = |x: DVec3| V3::<f32>::from_d(x);
            let got32 = phong_planar(&g32, w(p), w(n), w(r), s) as f64;
            let rel = |d: f64| if d == 0.0 { 0.0 } else { d / floor };
            let (e64, e32) = (rel((got64 - want).abs()), rel((got32 - want).abs()));
            assert!(
                e64.is_finite() && e32.is_finite(),
                "{} s {s}: {got64} {got32} {want}",
                c.name
            );
            if e64 > w64 {
                w64 = e64;
                eprintln!(
                    "f64 {e64:.1e} at {}, s = {s}: {got64:e} vs {want:e}",
                    c.name
                );
            }
            if e32 > w32 {
                w32 = e32;
                at = format!("{}, s = {s} ({got32:e} vs {want:e})", c.name);
            }
        }
    }
    eprintln!("worst bounded: f64 {w64:.1e}, f32 {w32:.1e} at {at}");
    (w64, w32, at)
}

#[test]
fn the_planar_recurrence_is_arvos_on_ordinary_lights() {
    // Random lights at d^2/A 0.25 .. 16 within 70 degrees of n, R near the
    // light: the formula itself in f64 (atan_pos truncates near 1e-8), and
    // in f32 a few units of roundoff times the recurrence's growth.
    let mut cases = Vec::new();
    for (i, q) in [0.25, 1.0, 4.0, 16.0].into_iter().enumerate() {
        cases.extend(cases_at(q, 24, 30, 800 + i as u64));
    }
    let (w64, w32, at) = worst(&cases);
    assert!(w64 <= 1e-6, "{w64:e}");
    assert!(w32 <= 2e-5, "{w32:e} at {at}");
}

#[test]
fn nearly_touching_lights_hold_f32_precision() {
    // Where phong_exact measured 0.39 (1e-4 over a corner) and 1.7 on the
    // random corners and edges: heights 1e-7 .. 1e-3. What is left is the
    // recurrence's own conditioning at s = 100 over nearly a hemisphere
    // (edge terms ~2500 times the value): atan_pos's 1e-8 truncation
    // gives 2.5e-5 even in f64, f32's rounding 3e-4 (measured).
    let mut cases = touching_edge_cases(200, 48);
    cases.extend(touching_cases());
    let (w64, w32, at) = worst(&cases);
    assert!(w64 <= 5e-5, "{w64:e}");
    assert!(w32 <= 5e-4, "{w32:e} at {at}");
}

#[test]
fn lights_seen_edge_on_hold_f32_precision() {
    // Where phong_exact measured up to 68 (1e-7 above the plane, 4 sizes
    // beside the light); 3.7e-5 left at s = 100, 10 sizes beside.
    let cases = edge_on_cases(240, 49);
    let (w64, w32, at) = worst(&cases);
    assert!(w64 <= 5e-6, "{w64:e}");
    assert!(w32 <= 1e-4, "{w32:e} at {at}");
}

/// The solid angle of the light clipped to n.x >= 0 (and R.x >= 0) by
/// integration over the angle about the foot (radially in closed form):
/// an independent check of both.
fn solid_angle_polar(g: &crate::shading::light::LightGeom<f64>, p: DVec3, planes: &[DVec3]) -> f64 {
    let nl = g.normal.to_d();
    let (c0, e1, e2) = (g.corner.to_d() - p, g.edge1.to_d(), g.edge2.to_d());
    let h = -nl.dot(c0);
    let t1 = e1.normalize();
    let t2 = nl.cross(t1);
    // Half-planes a.x <= b in 2D about the foot.
    let mut hp: Vec<(glam::DVec2, f64)> = Vec::new();
    let loc = |v: DVec3| glam::DVec2::new(v.dot(t1), v.dot(t2));
    let corners = [c0, c0 + e1, c0 + e1 + e2, c0 + e2];
    for k in 0..4 {
        let (a, b) = (loc(corners[k]), loc(corners[(k + 1) % 4]));
        let d = b - a;
        let out = glam::DVec2::new(d.y, -d.x); // right normal: outside
        hp.push((out, out.dot(a)));
    }
    for &u in planes {
        // u.(x t1 + y t2 - h nl) >= 0  <=>  -(u_xy).X <= -u.nl h
        let uxy = glam::DVec2::new(u.dot(t1), u.dot(t2));
        hp.push((-uxy, -u.dot(nl) * h));
    }
    let steps = 400_000;
    let mut sum = 0.0;
    for i in 0..steps {
        let phi = (i as f64 + 0.5) / steps as f64 * std::f64::consts::TAU;
        let dir = glam::DVec2::new(phi.cos(), phi.sin());
        // The ray's range [lo, hi] of rho inside every half-plane.
        let (mut lo, mut hi) = (0.0f64, f64::INFINITY);
        for &(a, b) in &hp {
            let ad = a.dot(dir);
            if ad.abs() < 1e-300 {
                if b < 0.0 {
                    hi = -1.0;
                }
                continue;
            }
            let t = b / ad;
            if ad > 0.0 {
                hi = hi.min(t)
            } else {
                lo = lo.max(t)
            }
        }
        if hi > lo {
            let f = |r: f64| h / (h * h + r * r).sqrt();
            sum += f(lo) - if hi.is_finite() { f(hi) } else { 0.0 };
        }
    }
    sum * std::f64::consts::TAU / steps as f64
}

#[test]
fn the_solid_angle_matches_integration_about_the_foot() {
    // The start of every even-s recurrence, on lights nearly touching at a
    // corner and an edge (1e-7 .. 1e-3) clipped by n and R, against the
    // angle integral about the foot (radial part in closed form, 4e5 angle
    // steps). This check found the oracle's own
    // solid angle 2.6e-3 off at 1e-7 over a clipped corner (its triple
    // product from edge vectors), fixed in moments.rs.
    let f = |v: DVec3| v.as_vec3().as_dvec3();
    let mut worst = (0.0f64, 0.0f64, 0.0f64);
    for c in touching_edge_cases(20, 51) {
        let l = &c.light;
        let light = Emitter::new(f(l.corner()), f(l.edge1()), f(l.edge2()), [1.0; 3]).unwrap();
        let g = light.geom::<f64>();
        let (p, n, r) = (f(c.p), f(c.n), f(c.r));
        let v = |x: DVec3| V3::from_d(x);
        let polar = solid_angle_polar(&g, p, &[n, r]);
        let planar = phong_planar(&g, v(p), v(n), v(r), 0) * light.area();
        let oracle = phong_exact(&g, v(p), v(n), v(r), 0) * light.area();
        worst.0 = worst.0.max((planar - polar).abs() / polar.max(1e-3));
        worst.1 = worst.1.max((oracle - polar).abs() / polar.max(1e-3));
        worst.2 = worst.2.max((oracle - planar).abs() / polar.max(1e-3));
    }
    eprintln!(
        "solid angle against the angle integral: {:.1e} {:.1e} {:.1e}",
        worst.0, worst.1, worst.2
    );
    // The integral's own resolution is about 1e-6 where a clip line passes
    // the foot at 1e-7 (the angle steps straddle it); the two closed forms
    // agree with each other to the series' truncation.
    assert!(worst.0 <= 5e-6 && worst.1 <= 5e-6, "{worst:?}");
    assert!(worst.2 <= 1e-7, "{worst:?}");
}
