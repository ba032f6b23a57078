//! `lambert_planar` against the f64 oracle (`lambert_exact`: the edge sum
//! with its running error bound and quadrature fallback), on the regimes it
//! is for and on ordinary lights, in f64 (the formula) and in f32 (what the
//! shader computes), each case's inputs rounded to f32 first.

use super::*;
use crate::shading::Emitter;
use crate::shading::area_lambert::lambert_exact;
use crate::shading::cases::{Case, cases_at, edge_on_cases, touching_cases, touching_edge_cases};
use glam::DVec3;

fn f32_case(c: &Case) -> (Emitter, DVec3, DVec3) {
    let f = |v: DVec3| v.as_vec3().as_dvec3();
    let l = &c.light;
    let light = Emitter::new(f(l.corner()), f(l.edge1()), f(l.edge2()), [1.0; 3]).unwrap();
    (light, f(c.p), f(c.n))
}

/// The worst bounded error `|got - ref| / max(|ref|, peak/200)` over the
/// cases (the sweep's measure: the peak is the same light and point with
/// the normal toward the light's centre), in f64 and in f32.
fn worst(cases: &[Case]) -> (f64, f64, String) {
    let (mut w64, mut w32, mut at) = (0.0f64, 0.0f64, String::new());
    let mut lit = 0;
    for c in cases {
        let (l, p, n) = f32_case(c);
        let g = l.geom::<f64>();
        let want = lambert_exact(&g, V3::from_d(p), V3::from_d(n));
        let to = (l.corner() + (l.edge1() + l.edge2()) * 0.5 - p).normalize();
        let peak = lambert_exact(&g, V3::from_d(p), V3::from_d(to));
        let floor = want.abs().max(peak / 200.0);
        lit += (want > 0.0) as usize;
        let got64 = lambert_planar(&g, V3::from_d(p), V3::from_d(n));
        let got32 = lambert_planar(&l.geom::<f32>(), V3::<f32>::from_d(p), V3::<f32>::from_d(n));
        // Behind the light after rounding: every value is 0.
        let rel = |d: f64| if d == 0.0 { 0.0 } else { d / floor };
        let e64 = rel((got64 - want).abs());
        let e32 = rel((got32 as f64 - want).abs());
        assert!(
            e64.is_finite() && e32.is_finite(),
            "{}: {got64} {got32} {want}",
            c.name
        );
        w64 = w64.max(e64);
        if e32 > w32 {
            w32 = e32;
            at = format!("{} ({got32:e} vs {want:e})", c.name);
        }
    }
    eprintln!(
        "worst bounded: f64 {w64:.1e}, f32 {w32:.1e} at {at}; {lit} of {} lit",
        cases.len()
    );
    // The cases measure what they say only where the light is lit: most.
    assert!(lit * 10 >= cases.len() * 7, "{lit} of {} lit", cases.len());
    (w64, w32, at)
}

#[test]
fn the_planar_form_is_lamberts_formula_on_ordinary_lights() {
    // Random lights at d^2/A 0.25 .. 16 within 70 degrees of n: the
    // formula itself, in f64, to 1e-7: the shaders' atan_pos, which the
    // twin calls in f64 too, truncates its series at about 1e-8.
    let mut cases = Vec::new();
    for (i, q) in [0.25, 1.0, 4.0, 16.0].into_iter().enumerate() {
        cases.extend(cases_at(q, 1, 50, 700 + i as u64));
    }
    let (w64, w32, at) = worst(&cases);
    assert!(w64 <= 1e-7, "{w64:e}");
    // f32: a few units of roundoff, well under the shader bound 2e-4.
    assert!(w32 <= 2e-6, "{w32:e} at {at}");
}

#[test]
fn nearly_touching_lights_hold_f32_precision_at_corners_edges_and_inside() {
    // The regime where the shader's plain sum measured 1.3e-3 bounded (and
    // the random set 2.8e-2 at a corner, 6.1e-2 at an edge): the
    // foot at, inside or outside a corner or an edge by 0.3 .. 3 heights,
    // heights 1e-7 .. 1e-3, normals turned at random.
    let mut cases = touching_edge_cases(400, 38);
    cases.extend(touching_cases());
    let (w64, w32, at) = worst(&cases);
    assert!(w64 <= 1e-7, "{w64:e}");
    assert!(w32 <= 1e-5, "{w32:e} at {at}");
}

#[test]
fn lights_seen_edge_on_hold_f32_precision() {
    // p 1e-7 .. 1e-2 light sizes above the plane, 0.5 .. 10 sizes beside
    // it: the plain sum's Z cancels to O(h^2) (14% at 1e-6 measured on the
    // GPU); -sum G does not.
    let cases = edge_on_cases(480, 39);
    let (w64, w32, at) = worst(&cases);
    assert!(w64 <= 1e-7, "{w64:e}");
    assert!(w32 <= 1e-5, "{w32:e} at {at}");
}

#[test]
fn blocks_from_double_float_corners_hold_f32_precision_near_the_plane() {
    // The textured blocks' path near the plane: each K x K block by
    // lambert_planar_df from planar_block_corner, in f32, against the f64
    // oracle on the exact blocks, with weights per block (a texture's
    // block means). The blocks' f32 corners measured 0.4 .. 5.0 bounded
    // here on the GPU.
    let mut cases = touching_edge_cases(60, 40);
    cases.extend(edge_on_cases(48, 41));
    let mut worst = 0.0f64;
    for k in [4usize, 16] {
        for c in &cases {
            let (l, p, n) = f32_case(c);
            let weight = |a: usize, b: usize| 0.2 + ((a * 7 + b * 3) % 5) as f64 * 0.3;
            let (mut want, mut got, mut peak) = (0.0, 0.0, 0.0);
            let to = (l.corner() + (l.edge1() + l.edge2()) * 0.5 - p).normalize();
            let (e1, e2) = (l.edge1() / k as f64, l.edge2() / k as f64);
            let g32 = l.geom::<f32>();
            let v0 = crate::geometry::double_float::df_vec_sum(g32.corner, -V3::<f32>::from_d(p));
            let (f1, f2) = (g32.edge1 * (1.0 / k as f32), g32.edge2 * (1.0 / k as f32));
            for b in 0..k {
                for a in 0..k {
                    let w = weight(a, b);
                    let cell =
                        Emitter::new(l.corner() + e1 * a as f64 + e2 * b as f64, e1, e2, [1.0; 3])
                            .unwrap();
                    let cg = cell.geom::<f64>();
                    want += w * lambert_exact(&cg, V3::from_d(p), V3::from_d(n));
                    peak += w * lambert_exact(&cg, V3::from_d(p), V3::from_d(to));
                    let corner = planar_block_corner(v0, g32.edge1, g32.edge2, a, b, k);
                    got += w * lambert_planar_df(corner, f1, f2, V3::<f32>::from_d(n)) as f64;
                }
            }
            let d = (got - want).abs();
            if d > 0.0 {
                worst = worst.max(d / want.abs().max(peak / 200.0));
            }
        }
    }
    eprintln!("blocks near the plane: worst bounded {worst:.1e}");
    assert!(worst <= 2e-5, "{worst:e}");
}
