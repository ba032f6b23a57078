//! Textured rectangle lights (docs/math.md section 17) in f64: the
//! reference pinned by quadrature of the textured integrand, the constant
//! and one-texel limits, the block and DCT methods' convergence, the
//! engines' LTC approximation's exact cases, and Monte Carlo honouring the
//! texture.

#![allow(clippy::needless_range_loop)] // per-channel loops over parallel arrays
#![allow(clippy::neg_cmp_op_on_partial_ord)] // !(x > 0) is true for NaN too

mod common;

use closedlight::geometry::real::V3;
use closedlight::shading::area_lambert::lambert_exact;
use closedlight::shading::area_phong::phong_exact;
use closedlight::shading::area_textured::*;
use closedlight::shading::light_texture::LightTexture;
use closedlight::shading::ltc::phong_ltc;
use closedlight::shading::quadrature::integrate_unit_square;
use closedlight::shading::{Emitter, Lobe};
use closedlight::technique::{AreaMethod, TexturedMethod, evaluate_area, evaluate_textured};
use common::{Category, Config, configs};
use glam::DVec3;
use std::sync::Arc;

fn texture(w: usize, h: usize, f: impl Fn(usize, usize) -> [f64; 3]) -> LightTexture {
    let texels = (0..h)
        .flat_map(|i| (0..w).map(move |j| (i, j)))
        .map(|(i, j)| f(i, j))
        .collect();
    LightTexture::new("test", w, h, texels).unwrap()
}

fn v3(d: DVec3) -> V3<f64> {
    V3::from_d(d)
}

/// Relative difference, with an absolute floor at `floor` of the scale.
fn rel(a: f64, b: f64, scale: f64) -> f64 {
    (a - b).abs() / b.abs().max(1e-12 * scale).max(1e-300)
}

/// The textured reference's integrand by quadrature, cell by cell: the
/// definition `(1/A) integral t(u, v) max(0, n.w) h / r^3 dA` (or the lobe's),
/// sharing nothing with the methods but the nested quadrature routine.
fn quadrature_textured(c: &Config, tex: &LightTexture, lobe: bool, ch: usize) -> f64 {
    let (w, h) = (tex.width, tex.height);
    let l = &c.light;
    let line = |m: DVec3| [m.dot(l.corner() - c.p), m.dot(l.edge1()), m.dot(l.edge2())];
    let mut lines = vec![line(c.n)];
    if lobe {
        lines.push(line(c.r));
    }
    let floor = common::floor(c);
    let mut sum = 0.0;
    for i in 0..h {
        for j in 0..w {
            let t = tex.texels[i * w + j][ch];
            if t == 0.0 {
                continue;
            }
            let (u0, v0) = (j as f64 / w as f64, i as f64 / h as f64);
            let (du, dv) = (1.0 / w as f64, 1.0 / h as f64);
            let cell_lines: Vec<[f64; 3]> = lines
                .iter()
                .map(|a| [a[0] + a[1] * u0 + a[2] * v0, a[1] * du, a[2] * dv])
                .collect();
            let f = |x: f64, y: f64| {
                common::direction_terms(c, lobe, u0 + x * du, v0 + y * dv)
                    .map_or(0.0, |(f, k)| f * k)
            };
            sum += t * du * dv * integrate_unit_square(&f, &cell_lines, 1e-12, floor);
        }
    }
    sum
}

fn photo_like() -> LightTexture {
    // Smooth variation plus texel noise: what a photo's light looks like.
    texture(6, 5, |i, j| {
        let x = (j as f64 + 0.5) / 6.0;
        let y = (i as f64 + 0.5) / 5.0;
        let noise = ((i * 7 + j * 13) % 5) as f64 * 0.1;
        [
            1.0 + 0.8 * (3.0 * x).sin() * y + noise,
            0.2 + x * y,
            (1.0 - x) * 2.0 + noise,
        ]
    })
}

#[test]
fn the_reference_is_the_textured_integral_by_quadrature() {
    // Every configuration category (horizon cuts, touching, behind,
    // facing away); 1e-9 relative: the quadrature's 1e-12 per cell plus
    // lambert-exact's own f64 accuracy, with an absolute floor for the
    // zero cases.
    let tex = photo_like();
    let mut worst: f64 = 0.0;
    for c in configs(71, 40) {
        let got = lambert_textured_reference(&c.light.geom(), v3(c.p), v3(c.n), &tex);
        let scale = common::ref_scale(&c);
        for ch in 0..3 {
            let want = quadrature_textured(&c, &tex, false, ch);
            let e = (got[ch] - want).abs() / want.abs().max(1e-10 * scale);
            worst = worst.max(e);
            assert!(e < 1e-9, "{:?} ch {ch}: {} vs {want}", c.category, got[ch]);
        }
        if matches!(c.category, Category::BehindSurface | Category::FacingAway) {
            assert_eq!(got, [0.0; 3]);
        }
    }
    eprintln!("lambert-textured-reference vs quadrature: worst {worst:.2e}");
    let mut worst: f64 = 0.0;
    for c in configs(72, 25) {
        let got = phong_textured_reference(&c.light.geom(), v3(c.p), v3(c.n), v3(c.r), c.s, &tex);
        let scale = common::ref_scale(&c);
        for ch in 0..3 {
            let want = quadrature_textured(&c, &tex, true, ch);
            let e = (got[ch] - want).abs() / want.abs().max(1e-10 * scale);
            worst = worst.max(e);
            assert!(
                e < 1e-8,
                "{:?} s {} ch {ch}: {} vs {want}",
                c.category,
                c.s,
                got[ch]
            );
        }
    }
    eprintln!("phong-textured-reference vs quadrature: worst {worst:.2e}");
}

#[test]
fn a_constant_texture_is_the_untextured_light() {
    // Every textured method is exact for a constant texture: the reference
    // and blocks sum pieces of the same light, the DCT's series is its
    // constant term, the pyramid is the constant. 1e-12 relative (the
    // sum of 35 pieces' f64 roundings); for lights the horizon cuts
    // (straddling, touching), 1e-12 of the light's unclipped kernel:
    // there the edge sums cancel and lambert-exact itself is good to
    // about 2e-12 of its value (1.7e-12 measured against quadrature on a
    // straddling light, where the texel sum was within 1.5e-13); and a
    // floor of 1e-6 of that kernel for lobes that barely reach the light
    // (S of 1e-53 is not asked to 1e-12 of itself). The lobe methods are
    // held to 2e-11: phong-exact's recurrence is itself good to 8.8e-12
    // against quadrature on these configurations (the texel sum to 2.8e-12).
    let value = [0.5, 1.0, 2.0];
    let tex = texture(7, 5, |_, _| value);
    let mut worst: f64 = 0.0;
    for c in configs(73, 60) {
        let g = c.light.geom::<f64>();
        let (p, n, r) = (v3(c.p), v3(c.n), v3(c.r));
        let scale = common::ref_scale(&c);
        let e = lambert_exact(&g, p, n);
        let s = phong_exact(&g, p, n, r, c.s);
        let sl = phong_ltc(&g, p, n, r, c.s as f64);
        let cases: Vec<(&str, [f64; 3], f64)> = vec![
            (
                "lambert-reference",
                lambert_textured_reference(&g, p, n, &tex),
                e,
            ),
            (
                "lambert-blocks:3",
                lambert_textured_blocks(&g, p, n, &tex, 3),
                e,
            ),
            ("lambert-dct:1", lambert_textured_dct(&g, p, n, &tex, 1), e),
            (
                "lambert-dct:16",
                lambert_textured_dct(&g, p, n, &tex, 16),
                e,
            ),
            ("lambert-ltc", lambert_textured_ltc(&g, p, n, &tex), e),
            (
                "phong-reference",
                phong_textured_reference(&g, p, n, r, c.s, &tex),
                s,
            ),
            (
                "phong-blocks:4",
                phong_textured_blocks(&g, p, n, r, c.s, &tex, 4),
                s,
            ),
            (
                "phong-ltc",
                phong_textured_ltc(&g, p, n, r, c.s as f64, &tex),
                sl,
            ),
        ];
        for (name, got, want) in cases {
            for ch in 0..3 {
                let cut = matches!(c.category, Category::Straddling | Category::Touching);
                let base = if cut {
                    scale
                } else {
                    want.abs().max(1e-6 * scale)
                };
                let d = (got[ch] - value[ch] * want).abs() / (value[ch] * base).max(1e-300);
                worst = worst.max(d);
                let tol = if name.starts_with("phong") {
                    2e-11
                } else {
                    1e-12
                };
                assert!(
                    d < tol,
                    "{name} {:?}: {} vs {}",
                    c.category,
                    got[ch],
                    value[ch] * want
                );
            }
        }
    }
    eprintln!("constant texture vs untextured: worst {worst:.2e}");
    // And through the handles: a light without a texture is the constant 1.
    let c = &configs(74, 1)[0];
    let lit =
        evaluate_textured(TexturedMethod::LambertReference, &c.light, c.p, c.n, None).unwrap();
    let plain = evaluate_area(AreaMethod::LambertExact, &c.light, c.p, c.n, None, 0).unwrap();
    for ch in 0..3 {
        assert!(rel(lit.rgb[ch], plain.rgb[ch], 1.0) < 1e-12);
    }
}

#[test]
fn a_one_texel_texture_is_that_texels_rectangle() {
    // A 4 x 4 texture dark but for texel (row 1, column 2) lights as the
    // rectangle u in [2/4, 3/4], v in [1/4, 2/4] alone, by quadrature of
    // that rectangle as a constant light (its own kernel times its share
    // of the area, 1/16); 1e-9 relative as above.
    let tex = texture(
        4,
        4,
        |i, j| if (i, j) == (1, 2) { [3.0; 3] } else { [0.0; 3] },
    );
    for c in configs(75, 30) {
        let l = &c.light;
        let (e1, e2) = (l.edge1() * 0.25, l.edge2() * 0.25);
        let sub = Emitter::new(l.corner() + e1 * 2.0 + e2, e1, e2, [1.0; 3]).unwrap();
        let sc = Config {
            light: sub,
            ..c.clone()
        };
        let want = 3.0 / 16.0 * common::ref_lambert_exact(&sc);
        let got = lambert_textured_reference(&l.geom(), v3(c.p), v3(c.n), &tex)[0];
        let scale = common::ref_scale(&c);
        assert!(
            (got - want).abs() <= 1e-9 * want.abs().max(1e-6 * scale),
            "{:?}: {got} vs {want}",
            c.category
        );
        // Blocks at the texture's size are the reference itself.
        let b = lambert_textured_blocks(&l.geom(), v3(c.p), v3(c.n), &tex, 4)[0];
        assert!((b - got).abs() <= 1e-13 * got.abs().max(1e-14 * scale));
    }
}

/// The limit the DCT method converges to as K grows: the exact E times
/// the texture's mean under the receiver's cosine over the clipped light,
/// `sum_texels t integral_(texel, l >= 0) l / integral_(l >= 0) l`, by
/// quadrature.
fn dct_limit(c: &Config, tex: &LightTexture, ch: usize) -> f64 {
    let l = &c.light;
    let lin = [
        c.n.dot(l.corner() - c.p),
        c.n.dot(l.edge1()),
        c.n.dot(l.edge2()),
    ];
    let (w, h) = (tex.width, tex.height);
    let lf = |u: f64, v: f64| (lin[0] + lin[1] * u + lin[2] * v).max(0.0);
    let total = integrate_unit_square(&lf, &[lin], 1e-13, 0.0);
    let mut num = 0.0;
    for i in 0..h {
        for j in 0..w {
            let (u0, v0, du, dv) = (
                j as f64 / w as f64,
                i as f64 / h as f64,
                1.0 / w as f64,
                1.0 / h as f64,
            );
            let cl = [lin[0] + lin[1] * u0 + lin[2] * v0, lin[1] * du, lin[2] * dv];
            let f = |x: f64, y: f64| lf(u0 + x * du, v0 + y * dv);
            num +=
                tex.texels[i * w + j][ch] * du * dv * integrate_unit_square(&f, &[cl], 1e-13, 0.0);
        }
    }
    lambert_exact(&l.geom(), v3(c.p), v3(c.n)) * num / total
}

#[test]
fn the_dct_converges_in_k_to_its_limit_and_to_the_reference_far_away() {
    let tex = photo_like();
    let mut by_k = [0.0f64; 4];
    let ks = [1, 4, 16, 32];
    let mut far_worst: f64 = 0.0;
    for c in configs(76, 40) {
        if matches!(c.category, Category::BehindSurface | Category::FacingAway) {
            continue;
        }
        let g = c.light.geom::<f64>();
        for ch in 0..3 {
            let limit = dct_limit(&c, &tex, ch);
            if !(limit > 0.0) {
                continue;
            }
            for (slot, &k) in ks.iter().enumerate() {
                let got = lambert_textured_dct(&g, v3(c.p), v3(c.n), &tex, k)[ch];
                by_k[slot] = by_k[slot].max((got - limit).abs() / limit);
            }
        }
    }
    eprintln!("lambert-textured-dct vs its limit, worst over K = {ks:?}: {by_k:?}");
    // The series of a piecewise-constant texture converges like 1/K at its
    // jumps (Gibbs): each fourfold K must at least halve the worst error,
    // and K = 32 must be within 2% of the limit.
    assert!(
        by_k[1] < 0.5 * by_k[0] && by_k[2] < 0.5 * by_k[1],
        "{by_k:?}"
    );
    assert!(by_k[3] < 0.02, "{by_k:?}");
    // Far away (d^2/A = 400) the flattened weight is nearly the true one:
    // K = 32 within 1e-3 of the reference (measured 3.7e-5).
    let mut c = configs(77, 1)[0].clone();
    let l = &c.light;
    let centre = l.corner() + (l.edge1() + l.edge2()) * 0.5;
    let d = 20.0 * l.area().sqrt();
    c.p = centre + l.normal() * d;
    c.n = -l.normal();
    for ch in 0..3 {
        let got = lambert_textured_dct(&c.light.geom(), v3(c.p), v3(c.n), &tex, 32)[ch];
        let want = lambert_textured_reference(&c.light.geom(), v3(c.p), v3(c.n), &tex)[ch];
        far_worst = far_worst.max((got - want).abs() / want);
    }
    eprintln!("lambert-textured-dct:32 at d^2/A = 400: {far_worst:.2e}");
    assert!(far_worst < 1e-3);
}

#[test]
fn blocks_converge_to_the_reference() {
    // Block means are exact area means, so refining them converges to the
    // texel sum; at the texture's size (here 8 x 8) they are the texel sum.
    let tex = texture(8, 8, |i, j| {
        [((i * 3 + j * 5) % 7) as f64, 1.0, (i + j) as f64 * 0.1]
    });
    let mut errs = [0.0f64; 4];
    for c in configs(78, 30) {
        if matches!(c.category, Category::BehindSurface | Category::FacingAway) {
            continue;
        }
        let g = c.light.geom::<f64>();
        let want = lambert_textured_reference(&g, v3(c.p), v3(c.n), &tex);
        for (slot, k) in [1, 2, 4, 8].into_iter().enumerate() {
            let got = lambert_textured_blocks(&g, v3(c.p), v3(c.n), &tex, k);
            for ch in 0..3 {
                if want[ch] > 0.0 {
                    errs[slot] = errs[slot].max((got[ch] - want[ch]).abs() / want[ch]);
                }
            }
        }
    }
    eprintln!("lambert-textured-blocks:1,2,4,8 vs reference: {errs:?}");
    assert!(errs[3] < 1e-12, "{errs:?}");
    assert!(errs[2] < errs[0], "{errs:?}");
}

#[test]
fn monte_carlo_honours_the_texture() {
    // mc-area and mc-solid-angle on a textured light against the
    // reference: within 5 standard errors (a false alarm below 1e-6 per
    // channel), plus 1e-9 for the zero cases.
    let tex = Arc::new(photo_like());
    for c in configs(79, 20) {
        let light = c.light.clone().with_texture(tex.clone()).unwrap();
        let want =
            evaluate_textured(TexturedMethod::LambertReference, &light, c.p, c.n, None).unwrap();
        for m in [AreaMethod::McArea(20000), AreaMethod::McSolidAngle(20000)] {
            let got = evaluate_area(m, &light, c.p, c.n, None, 7).unwrap();
            let se = got.stderr.unwrap();
            for ch in 0..3 {
                assert!(
                    (got.rgb[ch] - want.rgb[ch]).abs() <= 5.0 * se[ch] + 1e-9,
                    "{m} {:?} ch {ch}: {} +- {} vs {}",
                    c.category,
                    got.rgb[ch],
                    se[ch],
                    want.rgb[ch]
                );
            }
        }
        // The lobe as well, through phong-textured-reference.
        let lobe = Lobe {
            r: c.r,
            shininess: c.s as f64,
        };
        let want = evaluate_textured(TexturedMethod::PhongReference, &light, c.p, c.n, Some(lobe))
            .unwrap();
        let got = evaluate_area(
            AreaMethod::McSolidAngle(20000),
            &light,
            c.p,
            c.n,
            Some(lobe),
            9,
        )
        .unwrap();
        let se = got.stderr.unwrap();
        for ch in 0..3 {
            assert!((got.rgb[ch] - want.rgb[ch]).abs() <= 5.0 * se[ch] + 1e-9);
        }
        // The constant-light closed forms refuse a textured light.
        let e = evaluate_area(AreaMethod::LambertExact, &light, c.p, c.n, None, 0).unwrap_err();
        assert!(e.to_string().contains("texture"), "{e}");
    }
}

#[test]
fn the_ltc_fetch_is_exact_where_its_assumption_holds() {
    // Far above the light's centre the footprint covers the light: the
    // fetch is the texture's mean, and E times it is the reference to the
    // reference's own departure from "mean times E" (the kernel varies by
    // (size/d)^2 over the light: 1e-3 at d^2/A = 400 for this texture).
    let tex = photo_like();
    let c = &configs(80, 1)[0];
    let l = &c.light;
    let centre = l.corner() + (l.edge1() + l.edge2()) * 0.5;
    let p = centre + l.normal() * 20.0 * l.area().sqrt();
    let g = l.geom::<f64>();
    let got = lambert_textured_ltc(&g, v3(p), v3(-l.normal()), &tex);
    let want = lambert_textured_reference(&g, v3(p), v3(-l.normal()), &tex);
    let e = lambert_exact(&g, v3(p), v3(-l.normal()));
    for ch in 0..3 {
        assert!((got[ch] - tex.mean[ch] * e).abs() < 1e-12 * got[ch]);
        assert!(
            (got[ch] - want[ch]).abs() < 1e-3 * want[ch],
            "{} vs {}",
            got[ch],
            want[ch]
        );
    }
}

#[test]
fn the_dct_sees_only_the_mean_from_a_receiver_parallel_to_the_light() {
    // The paper's model flattens the weight h/r^4; what is left is the
    // receiver's cosine l(u, v), constant when the receiver is parallel to
    // the light: every non-constant cosine term then integrates to zero
    // over the whole square, and the method returns E times the mean
    // texel at every K (docs/math.md 17.3). The reference does not.
    let tex = photo_like();
    let l = Emitter::new(
        DVec3::new(-0.5, 1.0, -0.5),
        DVec3::new(1.0, 0.0, 0.0),
        DVec3::new(0.0, 0.0, 1.0),
        [1.0; 3],
    )
    .unwrap();
    assert!(l.normal().y < 0.0, "facing down, toward p");
    let g = l.geom::<f64>();
    let (p, n) = (v3(DVec3::new(0.3, 0.0, 0.2)), v3(DVec3::Y));
    let e = lambert_exact(&g, p, n);
    let reference = lambert_textured_reference(&g, p, n, &tex);
    for k in [1, 4, 16, 32] {
        let got = lambert_textured_dct(&g, p, n, &tex, k);
        for ch in 0..3 {
            assert!(
                (got[ch] - e * tex.mean[ch]).abs() <= 1e-12 * got[ch],
                "K = {k}"
            );
        }
    }
    let off: f64 = (0..3)
        .map(|ch| (e * tex.mean[ch] - reference[ch]).abs() / reference[ch])
        .fold(0.0, f64::max);
    eprintln!("parallel receiver: mean x E is {off:.2e} off the reference");
    assert!(
        off > 1e-2,
        "the test's light should show its texture: {off}"
    );
}
