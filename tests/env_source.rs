//! Fidelity to the user's map (docs/math.md section 7): the flux-exact
//! cubemap keeps the source's flux and puts it where the source has it, and
//! `env-reference-source` (the irradiance over the source texels
//! themselves) is right by independent checks, so that `env-reference` on
//! the cube can be measured against it.

#![allow(clippy::needless_range_loop)] // per-channel loops

use closedlight::env::Environment;
use closedlight::env::cubemap::Cubemap;
use closedlight::env::load::HdrImage;
use closedlight::env::source::{source_flux, source_irradiance};
use closedlight::rng::Rng;
use closedlight::technique::EnvMethod;
use glam::DVec3;
use std::f64::consts::PI;

/// A black `w x h` equirect with a `k x k` sun of radiance 1e4 (colour
/// 1, 0.5, 0.25) whose first texel is at (x, y).
fn sun(w: usize, h: usize, (x, y): (usize, usize), k: usize) -> HdrImage {
    let mut texels = vec![[0.0f32; 3]; w * h];
    for dy in 0..k {
        for dx in 0..k {
            texels[(y + dy) * w + x + dx] = [1e4, 5e3, 2.5e3];
        }
    }
    HdrImage {
        width: w,
        height: h,
        texels,
        clamped_negative: 0,
    }
}

/// The bundled maps' flux-exact 64-sized cubes (built once: ~20 s each).
fn bundled_at_64() -> &'static Vec<(String, Environment)> {
    static MAPS: std::sync::OnceLock<Vec<(String, Environment)>> = std::sync::OnceLock::new();
    MAPS.get_or_init(|| {
        closedlight::scene::demo::bundled_maps()
            .into_iter()
            .map(|path| {
                let img = closedlight::env::load::read_hdr_image(&path).unwrap().0;
                let name = path.display().to_string();
                let env = Environment::from_equirect_image(img, 64, &name);
                (name, env)
            })
            .collect()
    })
}

/// The cube's flux per channel, `sum L omega`: four times its mean irradiance.
fn cube_flux(env: &Environment) -> [f64; 3] {
    env.mean_irradiance().map(|e| 4.0 * e)
}

fn suns() -> Vec<(&'static str, HdrImage)> {
    vec![
        // Off-centre, away from the poles and the cube's edges and corners.
        ("one-texel sun", sun(512, 256, (77, 61), 1)),
        ("3x3-texel sun", sun(512, 256, (300, 100), 3)),
        // Across a cube edge (the +X/+Z seam at phi = 3 pi/4, y near the
        // equator): the flux is split between faces.
        ("sun on a cube edge", sun(512, 256, (383, 127), 2)),
    ]
}

#[test]
fn flux_exact_cube_keeps_the_total_flux() {
    // Every source texel's flux is deposited whole: the totals agree to
    // f64 rounding over 6 x 64^2 texels (asserted 1e-9 relative; the issue
    // asks 1e-6).
    for (name, img) in suns() {
        let want = source_flux(&img);
        for m in [16, 64, 128] {
            let env = Environment::from_equirect_image(img.clone(), m, name);
            let got = cube_flux(&env);
            for c in 0..3 {
                let err = (got[c] - want[c]).abs() / want[c];
                assert!(err < 1e-9, "{name} m={m} channel {c}: {got:?} vs {want:?}");
            }
        }
    }
}

#[test]
fn flux_stays_within_the_source_texels_footprint() {
    // A one-texel sun lands only in cube texels its footprint overlaps: each
    // receiving cube texel's centre lies within the sun texel's angular
    // size plus the cube texel's of the sun.
    let img = sun(512, 256, (77, 61), 1);
    let (w, h) = (img.width as f64, img.height as f64);
    let centre = {
        let (phi, theta) = (2.0 * PI * 77.5 / w, PI * 61.5 / h);
        DVec3::new(
            theta.sin() * phi.sin(),
            theta.cos(),
            -theta.sin() * phi.cos(),
        )
    };
    let texel_size = (2.0 * PI / w).max(PI / h);
    for m in [64, 128] {
        let env = Environment::from_equirect_image(img.clone(), m, "sun");
        let cube_texel = 2.0 / m as f64;
        let mut received = 0;
        for (i, t) in env.cube.texels.iter().enumerate() {
            if t[0] > 0.0 {
                received += 1;
                let angle = env.cube.texel_direction(i).angle_between(centre);
                assert!(
                    angle < texel_size + cube_texel,
                    "m={m}: texel {i} at {angle} rad from the sun"
                );
            }
        }
        assert!((1..=9).contains(&received), "m={m}: {received} texels");
    }
}

#[test]
fn source_reference_is_pi_l_for_a_constant_map_and_matches_quadrature_for_a_sun() {
    // White furnace: E = pi L for every normal, to 1e-12 (each texel's
    // cosine integral in closed form, the cut ones by the exact z-integral).
    let (w, h) = (64, 32);
    let white = HdrImage {
        width: w,
        height: h,
        texels: vec![[1.0; 3]; w * h],
        clamped_negative: 0,
    };
    let mut rng = Rng::new(3);
    for _ in 0..50 {
        let n = rng.unit_vector();
        let e = source_irradiance(&white, n);
        assert!((e[0] - PI).abs() < 1e-12, "{n}: {e:?}");
    }
    // One texel: against brute-force midpoint quadrature over its own
    // (phi, z) rectangle (dw = dphi dz), 2000^2 points, also for normals
    // whose horizon cuts the texel. Tolerance 1e-5 relative to the
    // unclipped value (the midpoint rule's error at that resolution).
    let img = sun(64, 32, (20, 9), 1);
    let (p0, p1) = (2.0 * PI * 20.0 / 64.0, 2.0 * PI * 21.0 / 64.0);
    let (z0, z1) = ((PI * 10.0 / 32.0).cos(), (PI * 9.0 / 32.0).cos());
    let centre = {
        let (phi, z) = (0.5 * (p0 + p1), 0.5 * (z0 + z1));
        let r = (1.0 - z * z).sqrt();
        DVec3::new(r * phi.sin(), z, -r * phi.cos())
    };
    let brute = |n: DVec3| {
        let k = 2000;
        let mut sum = 0.0;
        for i in 0..k {
            let phi = p0 + (p1 - p0) * (i as f64 + 0.5) / k as f64;
            for j in 0..k {
                let z = z0 + (z1 - z0) * (j as f64 + 0.5) / k as f64;
                let r = (1.0 - z * z).sqrt();
                let d = DVec3::new(r * phi.sin(), z, -r * phi.cos());
                sum += n.dot(d).max(0.0);
            }
        }
        1e4 * sum * (p1 - p0) * (z1 - z0) / (k * k) as f64
    };
    let full = 1e4 * (p1 - p0) * (z1 - z0);
    let t = centre.any_orthonormal_vector();
    for tilt in [0.0, 1.0, 1.45, PI / 2.0, PI / 2.0 + 0.05, 2.0] {
        let n = (centre * tilt.cos() + t * tilt.sin()).normalize();
        let got = source_irradiance(&img, n)[0];
        let want = brute(n);
        assert!(
            (got - want).abs() < 1e-5 * full,
            "tilt {tilt}: {got} vs {want}"
        );
    }
}

#[test]
fn cube_reference_is_within_half_a_percent_of_the_source_reference() {
    // env-reference on the flux-exact cube against env-reference-source
    // over 300 random normals: relative RMS over normals and channels
    // within 0.5% at M = 64 and 128, for the suns (the hard case: all flux
    // in a few texels) and the bundled maps.
    let maps: Vec<(String, Environment, Environment)> = suns()
        .into_iter()
        .map(|(name, img)| {
            (
                name.to_string(),
                Environment::from_equirect_image(img.clone(), 64, name),
                Environment::from_equirect_image(img, 128, name),
            )
        })
        .collect();
    // (M = 64 only for the bundled maps: M = 128 measured 5.8e-5 and 2.3e-5.)
    let none = Environment::from_cubemap(Cubemap::uniform(1, [0.0; 3]), "none");
    let mut rng = Rng::new(11);
    let normals: Vec<DVec3> = (0..300).map(|_| rng.unit_vector()).collect();
    let bundled = bundled_at_64().iter().map(|(n, e)| (n.clone(), e, &none));
    let suns = maps.iter().map(|(n, a, b)| (n.clone(), a, b));
    for (name, e64, e128) in suns.chain(bundled) {
        let source = e64.prepare(EnvMethod::ReferenceSource).unwrap();
        let want: Vec<[f64; 3]> = normals
            .iter()
            .map(|&n| source.eval(n, 0).unwrap().rgb)
            .collect();
        for env in [e64, e128].into_iter().filter(|e| e.cube.size > 1) {
            let (mut num, mut den) = (0.0, 0.0);
            for (n, w) in normals.iter().zip(&want) {
                let got = env.reference(*n);
                for c in 0..3 {
                    num += (got[c] - w[c]).powi(2);
                    den += w[c].powi(2);
                }
            }
            let rms = (num / den).sqrt();
            assert!(rms < 5e-3, "{name} M={}: rel RMS {rms:e}", env.cube.size);
            eprintln!("{name} M={}: rel RMS {rms:.2e}", env.cube.size);
        }
    }
}

#[test]
fn a_constant_map_gives_a_constant_cube_even_from_coarse_texels() {
    // Each cube texel's value times its solid angle is the source's
    // integral over its footprint: for a constant map, the constant, also
    // where source texels are as large as cube texels (64 x 32 into 16^2:
    // both about 5.6 degrees). Within 5e-4: the borders are cut as straight
    // lines in cells below 1/64 of a cube texel (docs/math.md section 7);
    // measured worst 8.3e-5, 6.0e-5 and 1.3e-4 for the three sizes.
    for (w, h, m) in [(64usize, 32usize, 16usize), (256, 128, 32), (1024, 512, 64)] {
        let img = HdrImage {
            width: w,
            height: h,
            texels: vec![[0.7, 0.7, 0.7]; w * h],
            clamped_negative: 0,
        };
        let env = Environment::from_equirect_image(img, m, "grey");
        let worst = env
            .cube
            .texels
            .iter()
            .map(|t| (t[0] - 0.7).abs() / 0.7)
            .fold(0.0, f64::max);
        assert!(worst < 5e-4, "{w}x{h} -> {m}: worst {worst:e}");
        eprintln!("{w}x{h} -> {m}: worst {worst:.1e}");
    }
}

#[test]
fn source_lobe_white_furnace_matches_the_cube_and_one_texel_quadrature() {
    use closedlight::env::source::source_lobe;
    use closedlight::shading::env_phong::env_phong_reference;
    // White furnace: with n = R the lobe over the hemisphere, 2 pi/(s+1);
    // with R elsewhere, the cube reference on a white cube (another
    // discretisation of the same sphere, within 1e-8 by its own white
    // furnace, docs/math.md section 14.1). Both to 1e-8 relative.
    let (w, h) = (64, 32);
    let white = HdrImage {
        width: w,
        height: h,
        texels: vec![[1.0; 3]; w * h],
        clamped_negative: 0,
    };
    let cube = Cubemap::uniform(8, [1.0; 3]);
    let mut rng = Rng::new(13);
    for s in [0u32, 1, 8, 64, 512, 10_000] {
        for _ in 0..4 {
            let n = rng.unit_vector();
            let lobe = 2.0 * PI / (s as f64 + 1.0);
            let got = source_lobe(&white, n, n, s)[0];
            assert!(
                (got - lobe).abs() < 1e-8 * lobe,
                "s = {s}, n = R = {n}: {got} vs {lobe}"
            );
            let r = (n + rng.unit_vector()).normalize();
            let got = source_lobe(&white, n, r, s)[0];
            let want = env_phong_reference(n, r, s, &cube)[0];
            assert!(
                (got - want).abs() < 1e-8 * lobe,
                "s = {s}, n = {n}, r = {r}: {got} vs {want}"
            );
        }
    }
    // One texel: against brute-force midpoint quadrature over its (phi, z)
    // rectangle, 2000^2 points, R at the texel's centre and off it, normals
    // whose horizon cuts the texel; within 1e-5 of the texel's unclipped
    // lobe integral with R at its centre (the midpoint rule's error there).
    let img = sun(64, 32, (20, 9), 1);
    let (p0, p1) = (2.0 * PI * 20.0 / 64.0, 2.0 * PI * 21.0 / 64.0);
    let (z0, z1) = ((PI * 10.0 / 32.0).cos(), (PI * 9.0 / 32.0).cos());
    let dir = |phi: f64, z: f64| {
        let q = (1.0f64 - z * z).sqrt();
        DVec3::new(q * phi.sin(), z, -q * phi.cos())
    };
    let centre = dir(0.5 * (p0 + p1), 0.5 * (z0 + z1));
    let brute = |n: DVec3, r: DVec3, s: u32| {
        let k = 2000;
        let mut sum = 0.0;
        for i in 0..k {
            let phi = p0 + (p1 - p0) * (i as f64 + 0.5) / k as f64;
            for j in 0..k {
                let d = dir(phi, z0 + (z1 - z0) * (j as f64 + 0.5) / k as f64);
                if n.dot(d) >= 0.0 && r.dot(d) >= 0.0 {
                    sum += r.dot(d).powi(s as i32);
                }
            }
        }
        1e4 * sum * (p1 - p0) * (z1 - z0) / (k * k) as f64
    };
    let t = centre.any_orthonormal_vector();
    let b = centre.cross(t);
    for s in [1u32, 64, 2000] {
        let full = brute(centre, centre, s);
        for (tilt, off) in [
            (0.0, 0.0),
            (1.45, 0.02),
            (PI / 2.0, 0.05),
            (PI / 2.0 + 0.05, -0.03),
        ] {
            let n = (centre * f64::cos(tilt) + t * f64::sin(tilt)).normalize();
            let r = (centre + b * off).normalize();
            let got = source_lobe(&img, n, r, s)[0];
            let want = brute(n, r, s);
            assert!(
                (got - want).abs() < 1e-5 * full,
                "s = {s}, tilt {tilt}, off {off}: {got} vs {want} (full {full})"
            );
        }
    }
}

#[test]
fn cube_glossy_reference_is_near_the_source_glossy_reference() {
    // env-phong-reference on the flux-exact 64-sized cube against
    // env-phong-reference-source on the bundled maps, 12 random (n, R):
    // the cube's resampling as the glossy term sees it, which grows with
    // s as the lobe narrows to the texels (bounds from the measured values
    // printed below, with margin).
    use closedlight::technique::EnvPhongMethod;
    let mut rng = Rng::new(17);
    let pairs: Vec<(DVec3, DVec3)> = (0..12)
        .map(|_| {
            let n = rng.unit_vector();
            (n, (n + 0.8 * rng.unit_vector()).normalize())
        })
        .collect();
    for (name, env) in bundled_at_64() {
        let cube = env.prepare_lobe(EnvPhongMethod::Reference).unwrap();
        let source = env.prepare_lobe(EnvPhongMethod::ReferenceSource).unwrap();
        for (s, bound) in [(1u32, 1e-3), (8, 3e-3), (64, 2e-2)] {
            let (mut num, mut den) = (0.0, 0.0);
            for &(n, r) in &pairs {
                let got = cube.eval_unit(n, r, s, 0).rgb;
                let want = source.eval_unit(n, r, s, 0).rgb;
                for c in 0..3 {
                    num += (got[c] - want[c]).powi(2);
                    den += want[c].powi(2);
                }
            }
            let rms = (num / den).sqrt();
            eprintln!("{name} s = {s}: cube vs source glossy rel RMS {rms:.2e}");
            assert!(rms < bound, "{name} s = {s}: {rms:e}");
        }
    }
}
