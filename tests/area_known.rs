//! Known answers and symmetries of the rectangle-light methods: the filled
//! hemisphere, the point- and line-light limits, edge swaps and winding, one-
//! and two-sided lights, and the trinomial expansion against the stable
//! evaluation (f64 agreement, and the f32 breakdown shininess).

mod common;

use closedlight::shading::{DistanceModel, Emitter, Lobe, V3, area_phong as ap};
use closedlight::technique::area::phong_paper_trinomial::{
    trinomial_f32_median_error, trinomial_f32_threshold,
};
use closedlight::technique::{AreaMethod, closed_form_methods, evaluate_area, mean_kernel};
use common::*;
use glam::DVec3;

fn all_methods_rgb(light: &Emitter, p: DVec3, n: DVec3, r: DVec3, s: f64) -> Vec<[f64; 3]> {
    closed_form_methods()
        .iter()
        .map(|&m| {
            let lobe = m.is_phong().then_some(Lobe { r, shininess: s });
            evaluate_area(m, light, p, n, lobe, 0).unwrap().rgb
        })
        .collect()
}

#[test]
fn light_covering_almost_the_whole_hemisphere_gives_pi_l() {
    // A 2000 x 2000 square at height 1: E/L = pi (1 - O(h^2/a^2)) = pi to 1e-6.
    let l = Emitter::new(
        DVec3::new(-1000.0, -1000.0, 1.0),
        DVec3::new(0.0, 2000.0, 0.0),
        DVec3::new(2000.0, 0.0, 0.0),
        [2.0, 1.0, 0.5],
    )
    .unwrap();
    let e = evaluate_area(AreaMethod::LambertExact, &l, DVec3::ZERO, DVec3::Z, None, 0)
        .unwrap()
        .rgb;
    for (c, radiance) in e.iter().zip([2.0, 1.0, 0.5]) {
        assert!(
            (c / radiance - std::f64::consts::PI).abs() < 1e-5,
            "E/L = {}",
            c / radiance
        );
    }
}

#[test]
fn tiny_rectangle_agrees_with_the_point_light_formula() {
    // A 1e-9 square of radiance L vs a point light of intensity L * 1e-18, for
    // every method: the same mean kernel to 1e-9 (the rectangle's own size
    // effect is O(1e-18)). And both against I cos_l cos_s / r^2.
    let mut rng = closedlight::rng::Rng::new(9);
    for _ in 0..50 {
        let centre = rng.unit_vector() * rng.range(0.5, 3.0) + DVec3::Z * 3.5;
        let p = DVec3::new(rng.range(-1.0, 1.0), rng.range(-1.0, 1.0), 0.0);
        let n = (DVec3::Z + rng.unit_vector() * 0.3).normalize();
        let size = 1e-9;
        let rect = light_at(&mut rng, centre, p, false, size * size);
        let c = rect.corner() + (rect.edge1() + rect.edge2()) * 0.5;
        let point = Emitter::point(c, rect.normal(), rect.intensity()).unwrap();
        let r = ((c - p).normalize() + rng.unit_vector() * 0.1).normalize();
        let a = all_methods_rgb(&rect, p, n, r, 8.0);
        let b = all_methods_rgb(&point, p, n, r, 8.0);
        for ((x, y), m) in a.iter().zip(&b).zip(closed_form_methods()) {
            assert!(
                (x[0] - y[0]).abs() <= 1e-9 * y[0].abs() + 1e-300,
                "{m}: rect {} point {}",
                x[0],
                y[0]
            );
        }
        let x = c - p;
        let r2 = x.length_squared();
        let w = x / r2.sqrt();
        let formula = rect.intensity()[0] * rect.normal().dot(-w).max(0.0) * n.dot(w).max(0.0) / r2;
        assert!(
            (b[0][0] - formula).abs() <= 1e-12 * formula,
            "point {} vs formula {formula}",
            b[0][0]
        );
    }
}

#[test]
fn thin_rectangle_agrees_with_the_line_light() {
    // A 1e-9-wide strip of radiance L vs a line light of intensity L * area:
    // exact methods to 1e-7 (the strip's width effect is O(1e-9)).
    let start = DVec3::new(-0.7, 0.2, 1.3);
    let edge = DVec3::new(1.5, 0.3, 0.0);
    let normal = DVec3::new(0.0, 0.0, -1.0);
    let width = normal.cross(edge).normalize() * 1e-9;
    let (e1, e2) = if edge.cross(width).dot(normal) > 0.0 {
        (edge, width)
    } else {
        (width, edge)
    };
    let strip = Emitter::new(start, e1, e2, [1.0; 3]).unwrap();
    let line = Emitter::line(start, edge, normal, strip.intensity()).unwrap();
    let (p, n) = (
        DVec3::new(0.1, -0.3, 0.0),
        DVec3::new(0.2, 0.1, 1.0).normalize(),
    );
    let r = (start + edge * 0.4 - p).normalize();
    for m in [AreaMethod::LambertExact, AreaMethod::PhongExact] {
        let lobe = m.is_phong().then_some(Lobe { r, shininess: 30.0 });
        let a = evaluate_area(m, &strip, p, n, lobe, 0).unwrap().rgb[0];
        let b = evaluate_area(m, &line, p, n, lobe, 0).unwrap().rgb[0];
        assert!((a - b).abs() <= 1e-7 * b, "{m}: strip {a} line {b}");
    }
}

#[test]
fn corner_relabelling_and_two_sided_swaps_leave_results_unchanged() {
    for c in configs(31, 100) {
        let l = &c.light;
        // Start the same parallelogram at another corner: same light.
        let relabelled = Emitter::new(
            l.corner() + l.edge1(),
            l.edge2(),
            -l.edge1(),
            [1.0, 0.5, 0.25],
        )
        .unwrap();
        let a = all_methods_rgb(l, c.p, c.n, c.r, c.s as f64);
        let b = all_methods_rgb(&relabelled, c.p, c.n, c.r, c.s as f64);
        // Two-sided: swapping the edges (reversing the winding) changes nothing.
        let two = l.clone().two_sided(true);
        let swapped = Emitter::new(l.corner(), l.edge2(), l.edge1(), [1.0, 0.5, 0.25])
            .unwrap()
            .two_sided(true);
        let x = all_methods_rgb(&two, c.p, c.n, c.r, c.s as f64);
        let y = all_methods_rgb(&swapped, c.p, c.n, c.r, c.s as f64);
        for (i, m) in closed_form_methods().iter().enumerate() {
            if matches!(m, AreaMethod::PhongPaperTrinomial(_)) && c.s > 24 {
                continue;
            }
            let tol = |v: f64| 1e-9 * v.abs() + 1e-15;
            assert!(
                (a[i][0] - b[i][0]).abs() <= tol(a[i][0]),
                "{m} relabel: {} vs {}",
                a[i][0],
                b[i][0]
            );
            assert!(
                (x[i][0] - y[i][0]).abs() <= tol(x[i][0]),
                "{m} two-sided swap: {} vs {}",
                x[i][0],
                y[i][0]
            );
        }
    }
}

#[test]
fn one_sided_lights_give_zero_from_behind() {
    for c in configs(32, 100) {
        let l = &c.light;
        let h = l.normal().dot(c.p - l.corner());
        let flipped = Emitter::new(l.corner(), l.edge2(), l.edge1(), [1.0, 0.5, 0.25]).unwrap();
        let behind = if h > 0.0 { &flipped } else { l };
        for rgb in all_methods_rgb(behind, c.p, c.n, c.r, c.s as f64) {
            assert_eq!(rgb, [0.0; 3]);
        }
    }
}

#[test]
fn trinomial_equals_stable_for_integer_shininess_up_to_12() {
    for c in configs(33, 400) {
        let g = c.light.geom::<f64>();
        let (p, n, r) = (V3::from_d(c.p), V3::from_d(c.n), V3::from_d(c.r));
        for s in 0..=12u32 {
            for model in [DistanceModel::Centre, DistanceModel::Mean] {
                let t = ap::phong_paper_trinomial(&g, p, n, r, s, model);
                let st = ap::phong_paper_stable(&g, p, n, r, s as f64, model);
                assert!(
                    (t - st).abs() <= 1e-10 * st.abs() + 1e-300,
                    "s={s}: trinomial {t} stable {st}"
                );
            }
        }
    }
}

/// Measured with `closedlight report trinomial-f32`: with the expansion done per
/// clip triangle in the triangle's own affine coordinates, the f32 median error
/// stays at a few 1e-6 up to s = 40 (the alternating terms are bounded by the
/// vertex values), and fails at s = 124, where C(s+2, a) passes f32's range
/// (C(126, 63) = 6.0e36 x the powers) and the sum becomes inf/NaN.
#[test]
fn f32_trinomial_first_exceeds_one_percent_at_s_124() {
    assert_eq!(trinomial_f32_threshold(200), Some(124));
    assert!(trinomial_f32_median_error(40, 200) < 1e-5);
}

#[test]
fn f64_and_f32_agree_for_well_conditioned_lights() {
    // A unit light at d^2/A = 4, s = 20: every method's f32 value within 1e-4 of its f64.
    for c in closedlight::technique::cases_at(4.0, 20, 100, 5) {
        for m in closed_form_methods() {
            let (a, b) = (mean_kernel::<f64>(m, &c), mean_kernel::<f32>(m, &c) as f64);
            assert!(
                (a - b).abs() <= 1e-4 * a.abs() + 1e-30,
                "{m}: f64 {a} f32 {b}"
            );
        }
    }
}
