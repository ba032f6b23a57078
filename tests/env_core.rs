//! Environment lighting core: the DCT face integral against quadrature of
//! the reconstruction, the white furnace for every method, a one-texel sun,
//! K = M against the ground truth, and the error trend on the bundled maps.

#![allow(clippy::needless_range_loop)] // per-channel loops over parallel arrays

mod map_cache;

use closedlight::env::cubemap::Cubemap;
use closedlight::env::{EnvError, EnvSource, Environment};
use closedlight::parallel::parallel_map;
use closedlight::report::env::{error_stats, random_normals};
use closedlight::rng::Rng;
use closedlight::scene::demo::bundled_maps;
use closedlight::shading::DistanceModel;
use closedlight::shading::env_dct::{DctFace, face_dct_sum};
use closedlight::shading::quadrature::integrate_unit_square;
use closedlight::technique::EnvMethod;
use glam::DVec3;
use std::f64::consts::PI;

/// Normals that stress the horizon: face axes (horizon through four face
/// midlines), (1,1,0) (horizon through two face corners and parallel to
/// face edges), (1,1,1) (through corners of three faces), plus random ones.
fn test_normals(random: usize) -> Vec<DVec3> {
    let mut v = vec![
        DVec3::X,
        DVec3::NEG_Y,
        DVec3::Z,
        DVec3::new(1.0, 1.0, 0.0).normalize(),
        DVec3::new(1.0, 1.0, 1.0).normalize(),
        DVec3::new(1e-13, 0.0, 1.0).normalize(),
    ];
    v.extend(random_normals(random, 77));
    v
}

#[test]
fn face_dct_sum_matches_quadrature_of_the_truncated_reconstruction() {
    // integral_Q f(x,y) l(x,y) with f = sum_(i,j<16) c_ij cos(pi i x) cos(pi j y)
    // by nested adaptive Gauss-Kronrod (breaks at the horizon line) against
    // the closed form. 1e-9 relative to sum |c_ij| * integral_Q |l|, the
    // scale of the terms (the sum itself may cancel to ~0).
    let k = 16;
    let mut rng = Rng::new(2026);
    let mut linear_factors: Vec<[f64; 3]> = test_normals(12)
        .iter()
        .map(|n| [n.z - n.x - n.y, 2.0 * n.x, 2.0 * n.y])
        .collect();
    // Stiff on the face itself: along the face axis, through the corner
    // (0, 0), parallel to the edge x = 0 at x = 1/2, exactly on an edge.
    linear_factors.extend([
        [1.0, 0.0, 0.0],
        [0.0, 1.0, 1.0],
        [-1.0, 2.0, 0.0],
        [0.0, 2.0, 0.0],
    ]);
    for l in linear_factors {
        let coeffs: Vec<[f64; 3]> = (0..k * k)
            .map(|_| {
                let c = rng.range(-1.0, 1.0);
                [c, 0.5 * c, -c]
            })
            .collect();
        let f = |x: f64, y: f64| {
            let lv = l[0] + l[1] * x + l[2] * y;
            if lv < 0.0 {
                return 0.0;
            }
            let cx: Vec<f64> = (0..k).map(|i| (PI * i as f64 * x).cos()).collect();
            let cy: Vec<f64> = (0..k).map(|j| (PI * j as f64 * y).cos()).collect();
            let mut s = 0.0;
            for j in 0..k {
                for i in 0..k {
                    s += coeffs[j * k + i][0] * cx[i] * cy[j];
                }
            }
            s * lv
        };
        let want = integrate_unit_square(&f, &[l], 1e-12, 1e-14);
        let got = face_dct_sum(l, &DctFace::new(&coeffs, k, k));
        let abs_l = integrate_unit_square(
            &|x: f64, y: f64| (l[0] + l[1] * x + l[2] * y).max(0.0),
            &[l],
            1e-12,
            1e-15,
        );
        let scale: f64 = coeffs.iter().map(|c| c[0].abs()).sum::<f64>() * abs_l;
        assert!(
            (got[0] - want).abs() <= 1e-9 * scale,
            "l={l:?}: {} vs {want} (scale {scale})",
            got[0]
        );
        assert!(
            (got[1] - 0.5 * got[0]).abs() <= 1e-15 * scale
                && (got[2] + got[0]).abs() <= 1e-15 * scale
        );
    }
}

#[test]
fn white_furnace_gives_pi_for_every_exact_method() {
    // A uniform unit environment: E = pi for every normal. Exact methods to
    // 1e-9 (they are exact up to rounding by construction: the constant is
    // carried by the exact parts of env-dct and by L_00 in SH, and every
    // texel sum is exact); MC within 4 standard errors (here the estimator
    // has zero variance, so within rounding); the paper's model is asserted
    // at its actual, biased value 8/d^4 for n = +z.
    let m = 16;
    let env = Environment::from_cubemap(Cubemap::uniform(m, [1.0; 3]), "white");
    let mut methods: Vec<EnvMethod> = (1..=m).map(EnvMethod::Dct).collect();
    methods.extend((0..=8).map(EnvMethod::Sh));
    methods.extend([1, 3, 8].map(EnvMethod::IrradianceMap));
    methods.push(EnvMethod::Reference);
    for n in test_normals(20) {
        for &method in &methods {
            let e = env.evaluate(method, n, 0).unwrap().rgb;
            for ch in 0..3 {
                assert!((e[ch] - PI).abs() < 1e-9, "{method} at n={n}: {}", e[ch]);
            }
        }
        let mc = env.evaluate(EnvMethod::Mc(256), n, 3).unwrap();
        let se = mc.stderr.unwrap();
        assert!(
            (mc.rgb[0] - PI).abs() <= 4.0 * se[0] + 1e-12,
            "MC {:?} +- {:?}",
            mc.rgb,
            se
        );
    }
    for k in [1, 4, 16] {
        let centre = env
            .evaluate(EnvMethod::DctPaper(DistanceModel::Centre, k), DVec3::Z, 0)
            .unwrap()
            .rgb[0];
        let mean = env
            .evaluate(EnvMethod::DctPaper(DistanceModel::Mean, k), DVec3::Z, 0)
            .unwrap()
            .rgb[0];
        // docs/math.md section 5.1: 8/d^4 with d = 1 (+155%) and d^2 = 5/3 (-8%).
        assert!((centre - 8.0).abs() < 1e-12, "K={k}: {centre}");
        assert!((mean - 8.0 * 9.0 / 25.0).abs() < 1e-12, "K={k}: {mean}");
    }
}

fn sun_map(m: usize, sun: usize, radiance: f64) -> Cubemap {
    let mut texels = vec![[0.0; 3]; 6 * m * m];
    texels[sun] = [radiance, 0.5 * radiance, 0.25 * radiance];
    Cubemap::from_texels(m, texels)
}

#[test]
fn one_texel_sun_against_the_analytic_point_source() {
    // A single bright texel: E ~= L dw max(0, n.w) with w its centre. The
    // reference integrates the texel exactly, so the two differ by
    // n . integral_texel (w - w_c) dw, at most L dw rho with rho the
    // texel's angular radius (|w - w_c| <= rho): that is the tolerance.
    let m = 32;
    let cube = Cubemap::uniform(m, [0.0; 3]);
    let sun = cube.index(2, 20, 9); // on +Y, off-centre
    let env = Environment::from_cubemap(sun_map(m, sun, 1000.0), "sun");
    let w_c = env.cube.texel_direction(sun);
    let omega = env.cube.solid_angle[sun];
    let rho = env
        .cube
        .texel_corners(2, 20, 9)
        .iter()
        .map(|c| c.normalize().angle_between(w_c))
        .fold(0.0, f64::max);
    let mut rng = Rng::new(8);
    let mut checked = 0;
    for _ in 0..200 {
        let n = rng.unit_vector();
        // Keep the texel wholly above or below the horizon.
        if n.dot(w_c).abs() < 2.0 * rho {
            continue;
        }
        checked += 1;
        let want = 1000.0 * omega * n.dot(w_c).max(0.0);
        let reference = env.reference(n);
        assert!(
            (reference[0] - want).abs() <= 1000.0 * omega * rho,
            "{} vs {want}",
            reference[0]
        );
        assert!((reference[1] - 0.5 * reference[0]).abs() < 1e-12 * reference[0].abs().max(1e-300));
        // The exact texel moment: the same value exactly.
        let exact = 1000.0 * n.dot(env.cube.moment[sun]).max(0.0);
        assert!((reference[0] - exact).abs() <= 1e-12 * 1000.0 * omega);
        // env-dct: the sun's face is cut or whole; whole faces are exact.
        let face_whole = [(1.0, 1.0), (1.0, -1.0), (-1.0, 1.0), (-1.0, -1.0)]
            .iter()
            .all(|&(x, z)| n.dot(DVec3::new(x, 1.0, z)) > 0.0);
        if face_whole {
            let e = env.evaluate(EnvMethod::Dct(1), n, 0).unwrap().rgb;
            assert!((e[0] - reference[0]).abs() <= 1e-12 * 1000.0 * omega);
        }
        // MC: unbiased for the texel map. Each sample is pi L or 0, with
        // hit probability p = E / (pi L), so the true standard error is
        // pi L sqrt(p (1 - p) / N); within 4 of them. (The sample stderr is
        // unreliable here: with a few hits it can be far too small.)
        if checked % 10 == 0 {
            let count = 200_000;
            let mc = env.evaluate(EnvMethod::Mc(count), n, 5).unwrap();
            let p = reference[0] / (PI * 1000.0);
            let se = PI * 1000.0 * (p * (1.0 - p) / count as f64).sqrt();
            assert!(
                (mc.rgb[0] - reference[0]).abs() <= 4.0 * se + 1e-12,
                "MC {} vs {} (true stderr {se})",
                mc.rgb[0],
                reference[0]
            );
        }
    }
    assert!(checked > 150);
    // The irradiance map stores the reference at its texel centres.
    let map = env.irradiance_map(8, &mut |_, _, _| {}).unwrap();
    let grid = Cubemap::uniform(8, [0.0; 3]);
    for i in (0..6 * 64).step_by(7) {
        let n = grid.texel_direction(i);
        let e = env.evaluate(EnvMethod::IrradianceMap(8), n, 0).unwrap().rgb;
        assert!((e[0] - env.reference(n)[0]).abs() <= 1e-12 * 1000.0 * omega);
        assert_eq!(map[i][0], env.reference(n)[0]);
    }
}

/// The bundled map at `path` with cube size `m`, loaded once per test
/// binary (no disk cache: the tests measure the precompute itself) and
/// shared by the tests that use the same size.
fn load(path: &std::path::Path, m: usize) -> &'static Environment {
    type Slot = std::sync::Arc<std::sync::OnceLock<&'static Environment>>;
    static LOADED: std::sync::Mutex<Vec<((std::path::PathBuf, usize), Slot)>> =
        std::sync::Mutex::new(Vec::new());
    let slot = {
        let mut all = LOADED.lock().unwrap_or_else(|e| e.into_inner());
        let key = (path.to_path_buf(), m);
        match all.iter().find(|(k, _)| *k == key) {
            Some((_, s)) => s.clone(),
            None => {
                let s = Slot::default();
                all.push((key, s.clone()));
                s
            }
        }
    };
    slot.get_or_init(|| {
        let env = Environment::load(
            &EnvSource::Equirect(path.to_path_buf()),
            m,
            Some(map_cache::cache()),
            &mut |_, _, _| {},
        )
        .unwrap();
        Box::leak(Box::new(env))
    })
}

#[test]
fn folded_dct_at_k_equal_m_reaches_the_discretisation_floor() {
    // With K = M the residual's cosine series passes through every texel, so
    // what remains is the difference between two second-order
    // discretisations of the same integral on the faces the horizon cuts:
    // the cosine interpolant's integral across a texel differs from the
    // texel's value by (1 - sinc(pi k / 2M)) ~ (pi k / 2M)^2 / 6 per mode.
    // Faces wholly above the horizon are exact. Measured (100 normals):
    // rel. RMS = 0.13-0.14 (2/M)^2 and max = 0.9-1.5 (2/M)^2 at M = 16, 32,
    // 64 on both maps. Asserted: RMS <= 0.25 (2/M)^2, max <= 3 (2/M)^2, at
    // M = 16 and 32, so both the size and the h^2 law are checked.
    let normals = random_normals(60, 5);
    for path in bundled_maps() {
        for m in [16, 32] {
            let env = load(&path, m);
            let reference: Vec<[f64; 3]> = normals.iter().map(|&n| env.reference(n)).collect();
            let p = env.prepare(EnvMethod::Dct(m)).unwrap();
            let got: Vec<[f64; 3]> = normals.iter().map(|&n| p.eval_unit(n, 0).rgb).collect();
            let (rms, max) = error_stats(&got, &reference);
            let h2 = (2.0 / m as f64).powi(2);
            assert!(
                rms <= 0.25 * h2 && max <= 3.0 * h2,
                "{} M={m}: rms {rms:.2e} max {max:.2e} (h^2 {h2:.2e})",
                path.display()
            );
        }
    }
}

#[test]
fn error_falls_with_k_and_sh_order_on_the_bundled_maps() {
    // Measured at M = 64, 200 normals (report env-error): env-dct rel. RMS
    // studio 2.7e-1, 1.0e-1, 4.4e-2, 2.7e-2 ... 5.7e-3 (K = 1..8), forest
    // 3.0e-1, 3.9e-2, 2.0e-2, 8.3e-3 ... 1.0e-3. Asserted: each K at most
    // 1.05x the previous (monotone with margin), K = 8 below a quarter of
    // K = 2, and K = 8 within 2x of the independent numpy figures quoted in docs/math.md section 5.3
    // (0.52% studio, 0.10% forest). SH: even orders fall; odd orders add
    // nothing (A_l = 0 for odd l > 1) - asserted equal to 1e-12.
    let normals = random_normals(120, 11);
    for (path, numpy_k8) in bundled_maps().iter().zip([5.2e-3, 1.0e-3]) {
        let env = load(path, 64);
        let reference: Vec<[f64; 3]> = normals.iter().map(|&n| env.reference(n)).collect();
        let err = |method: EnvMethod| {
            let p = env.prepare(method).unwrap();
            let got: Vec<[f64; 3]> = normals.iter().map(|&n| p.eval_unit(n, 0).rgb).collect();
            error_stats(&got, &reference).0
        };
        let dct: Vec<f64> = (1..=8).map(|k| err(EnvMethod::Dct(k))).collect();
        for k in 1..8 {
            assert!(
                dct[k] <= 1.05 * dct[k - 1],
                "{}: K={} {:.3e} after {:.3e}",
                path.display(),
                k + 1,
                dct[k],
                dct[k - 1]
            );
        }
        assert!(dct[7] < 0.25 * dct[1], "{}: {dct:?}", path.display());
        assert!(
            dct[7] < 2.0 * numpy_k8 && dct[7] > 0.5 * numpy_k8,
            "{}: K=8 {:.3e} vs numpy {numpy_k8:.1e}",
            path.display(),
            dct[7]
        );
        let sh: Vec<f64> = (0..=8).map(|l| err(EnvMethod::Sh(l))).collect();
        for l in [2, 4, 6, 8] {
            assert!(sh[l] < sh[l - 2], "{}: SH {sh:?}", path.display());
        }
        for l in [3, 5, 7] {
            assert!(
                (sh[l] - sh[l - 1]).abs() < 1e-12,
                "{}: SH {sh:?}",
                path.display()
            );
        }
    }
}

#[test]
fn budgets_hold_off_the_normals_that_chose_them() {
    // env-dct-auto:1e-P and env-auto:1e-P are chosen from errors measured
    // on the 4096 budget normals (docs/math.md section 5.5). Checked here,
    // on the bundled maps at M = 32 and on one- and nine-texel suns at
    // M = 16: the choice's measured error is within the budget's share;
    // on 20,000 random normals (none of them a budget normal) the error is
    // within the budget itself; the face-split sum that chose K_f gives
    // what env-dct:K measures on its own (an independent evaluation of the
    // same quantity; the split sums before the shaders' clamp at zero,
    // which only lowers an error, so it may read higher); env-dct-auto's
    // truncation is never more chord terms than the uniform env-dct:K it
    // starts from, which is the smallest
    // uniform K within the share; env-auto's choice is the first candidate
    // within the share; and a budget refused is one no candidate meets.
    let mut suns: Vec<(String, Environment)> = Vec::new();
    for sun in [1usize, 3] {
        let m = 16;
        let mut cube = Cubemap::uniform(m, [0.05, 0.05, 0.08]);
        for r in 0..sun {
            for c in 0..sun {
                cube.texels[(2 * m + 5 + r) * m + 9 + c] = [4e4, 3e4, 2e4];
            }
        }
        suns.push((
            format!("sun {sun}x{sun}"),
            Environment::from_cubemap(cube, "sun"),
        ));
    }
    let maps: Vec<(String, &Environment)> = bundled_maps()
        .iter()
        .map(|p| (p.display().to_string(), load(p, 32)))
        .chain(suns.iter().map(|(n, e)| (n.clone(), e)))
        .collect();
    let normals = random_normals(20_000, 0xb0d9e7);
    let share = closedlight::technique::env::budget::MEASURED_SHARE;
    for &(ref name, env) in &maps {
        let m = env.cube.size;
        let ebar = env.mean_irradiance();
        // Both cores: this test alone outlasts the rest of the binary.
        let reference = parallel_map(normals.len(), |i| env.reference(normals[i]));
        let worst = |method: EnvMethod| -> f64 {
            let prepared = env.prepare(method).unwrap();
            parallel_map(normals.len(), |i| {
                let e = prepared.eval_unit(normals[i], 0).rgb;
                let r = reference[i];
                [
                    (0..3)
                        .map(|ch| (e[ch] - r[ch]).abs() / ebar[ch])
                        .fold(0.0, f64::max),
                    0.0,
                    0.0,
                ]
            })
            .iter()
            .map(|w| w[0])
            .fold(0.0, f64::max)
        };
        let floor = env.measured_error(EnvMethod::Dct(m)).unwrap();
        for p in [1usize, 2, 3] {
            let eps = 10f64.powi(-(p as i32));
            match env.dct_auto_choice(p) {
                Ok(c) => {
                    assert!(c.error <= share * eps, "{name} 1e-{p}: {c:?}");
                    let uniform = env.measured_error(EnvMethod::Dct(c.uniform_k)).unwrap();
                    assert!(
                        uniform <= c.uniform_error + 1e-9 * eps
                            && (uniform < c.uniform_error - 1e-9 * eps
                                || (uniform - c.uniform_error).abs() <= 1e-9 * eps),
                        "{name} 1e-{p}: the face split {} vs env-dct:{} {uniform}",
                        c.uniform_error,
                        c.uniform_k
                    );
                    assert!(uniform <= share * eps, "{name}");
                    let terms: usize = c.ks.iter().map(|k| k * k).sum();
                    assert!(terms <= 6 * c.uniform_k * c.uniform_k, "{name}: {c:?}");
                    assert!(c.ks.iter().all(|&k| k <= c.uniform_k), "{name}: {c:?}");
                    if c.uniform_k > 1 && c.uniform_k <= 16 {
                        let below = env.measured_error(EnvMethod::Dct(c.uniform_k - 1)).unwrap();
                        assert!(below > share * eps, "{name} 1e-{p}: {c:?}, K-1 {below}");
                    }
                    let w = worst(EnvMethod::DctAuto(p));
                    eprintln!(
                        "{name} env-dct-auto:1e-{p}: K {:?} (env-dct:{} {:.2e}), measured {:.2e}, random normals {w:.2e}",
                        c.ks, c.uniform_k, c.uniform_error, c.error
                    );
                    assert!(
                        w <= eps,
                        "{name} env-dct-auto:1e-{p}: {w:e} on random normals"
                    );
                }
                Err(e) => {
                    eprintln!("{name} env-dct-auto:1e-{p}: refused ({e})");
                    assert!(
                        floor > share * eps,
                        "{name} 1e-{p} refused, floor {floor:e}"
                    );
                }
            }
            match env.auto_choice(p) {
                Ok(c) => {
                    assert!(c.error <= share * eps, "{name} 1e-{p}: {c:?}");
                    let w = worst(EnvMethod::Auto(p));
                    eprintln!(
                        "{name} env-auto:1e-{p}: {} measured {:.2e}, random normals {w:.2e}",
                        c.method, c.error
                    );
                    assert!(w <= eps, "{name} env-auto:1e-{p}: {w:e} on random normals");
                    // Every irradiance map smaller than the choice misses.
                    if let EnvMethod::IrradianceMap(r) = c.method {
                        let mut s = 8;
                        while s < r {
                            let e = env.measured_error(EnvMethod::IrradianceMap(s)).unwrap();
                            assert!(e > share * eps, "{name}: irradiance-map:{s} {e:e}");
                            s *= 2;
                        }
                    }
                }
                Err(e) => {
                    eprintln!("{name} env-auto:1e-{p}: refused ({e})");
                    let e256 = env.measured_error(EnvMethod::IrradianceMap(256)).unwrap();
                    assert!(e256 > share * eps, "{name}");
                    assert!(env.dct_auto_choice(p).is_err(), "{name}");
                }
            }
        }
    }
}

#[test]
fn a_cross_fade_of_two_maps_is_the_map_of_their_cross_fade() {
    // docs/math.md section 5.8: every datum a frame reads is linear in the
    // texels, so the mix of two maps' data is the data of the mixed map,
    // made apart from it here (f64, FFT and sums: rounding only).
    use closedlight::env::sky::Sky;
    use closedlight::technique::EnvPhongMethod;
    use closedlight::technique::data::prepare_env;
    let m = 16;
    let a = Sky::new(9.0, 3.0, 45.0, 172).unwrap().cubemap(m);
    let b = Sky::new(16.5, 6.0, 30.0, 300).unwrap().cubemap(m);
    let t = 0.3;
    let mixed_cube = Cubemap::from_texels(
        m,
        a.texels
            .iter()
            .zip(&b.texels)
            .map(|(x, y)| std::array::from_fn(|c| (1.0 - t) * x[c] + t * y[c]))
            .collect(),
    );
    let (ea, eb) = (
        Environment::from_cubemap(a, "a"),
        Environment::from_cubemap(b, "b"),
    );
    let glossy = [
        EnvPhongMethod::parse_frame("prefiltered:8").unwrap(),
        EnvPhongMethod::parse_frame("blocks:4").unwrap(),
    ];
    for e in [&ea, &eb] {
        e.irradiance_map(8, &mut |_, _, _| {}).unwrap();
        for g in glossy {
            prepare_env(e, None, g).unwrap();
        }
        // Data the allow-list does not name (a budget's measurement, a
        // datum of unknown linearity): not to be carried.
        for key in ["measured-env-sh_2", "some-later-datum"] {
            e.derived(key, None, |_| Ok(vec![[1.0; 3]])).unwrap();
        }
    }
    let linear = closedlight::technique::data::linear_in_the_map;
    let mix = Environment::mix(&ea, &eb, t, &linear).unwrap();
    let direct = Environment::from_cubemap(mixed_cube, "a + b");
    let rel = |x: &[[f64; 3]], y: &[[f64; 3]]| {
        let scale = y.iter().flatten().fold(0.0f64, |s, v| s.max(v.abs()));
        x.iter()
            .flatten()
            .zip(y.iter().flatten())
            .fold(0.0f64, |w, (p, q)| w.max((p - q).abs()))
            / scale
    };
    let checks = [
        ("texels", rel(&mix.cube.texels, &direct.cube.texels)),
        (
            "radiance DCT",
            rel(&mix.radiance_dct.c, &direct.radiance_dct.c),
        ),
        ("folded DCT", rel(&mix.folded_dct.c, &direct.folded_dct.c)),
        (
            "residual DCT",
            rel(&mix.residual_dct.c, &direct.residual_dct.c),
        ),
        ("SH", rel(&mix.sh, &direct.sh)),
        (
            "irradiance map 8",
            rel(
                &mix.irradiance_map(8, &mut |_, _, _| {}).unwrap(),
                &direct.irradiance_map(8, &mut |_, _, _| {}).unwrap(),
            ),
        ),
    ];
    for (what, e) in checks {
        assert!(e < 1e-12, "{what}: {e:.2e}");
    }
    // The glossy data is carried (the mix does not make it again: a key
    // it lacks would call `make`) and equals the mixed map's own.
    for key in ["phong-prefiltered-r8", "phong-blocks-k4"] {
        let carried = mix
            .derived(key, None, |_| panic!("{key} was not carried"))
            .unwrap();
        let made = direct.derived(key, None, |_| Err(EnvError::Invalid("absent".into())));
        let made = match made {
            Ok(v) => v,
            Err(_) => {
                for g in glossy {
                    prepare_env(&direct, None, g).unwrap();
                }
                direct.derived(key, None, |_| unreachable!()).unwrap()
            }
        };
        let e = rel(&carried, &made);
        assert!(e < 1e-12, "{key}: {e:.2e}");
    }
    for key in ["measured-env-sh_2", "some-later-datum"] {
        let absent = mix.derived(key, None, |_| Err(EnvError::Invalid("absent".into())));
        assert!(absent.is_err(), "{key} was mixed");
    }
    assert_ne!(mix.content_id, ea.content_id);
}
