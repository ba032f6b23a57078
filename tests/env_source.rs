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
    let mut maps: Vec<(String, Environment, Environment)> = suns()
        .into_iter()
        .map(|(name, img)| {
            (
                name.to_string(),
                Environment::from_equirect_image(img.clone(), 64, name),
                Environment::from_equirect_image(img, 128, name),
            )
        })
        .collect();
    for path in closedlight::scene::demo::bundled_maps() {
        let img = closedlight::env::load::read_hdr_image(&path).unwrap().0;
        let name = path.display().to_string();
        // (M = 64 only for these: M = 128 measured 5.8e-5 and 2.3e-5.)
        let e64 = Environment::from_equirect_image(img, 64, &name);
        maps.push((
            name.clone(),
            e64,
            Environment::from_cubemap(Cubemap::uniform(1, [0.0; 3]), "none"),
        ));
    }
    let mut rng = Rng::new(11);
    let normals: Vec<DVec3> = (0..300).map(|_| rng.unit_vector()).collect();
    for (name, e64, e128) in &maps {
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
