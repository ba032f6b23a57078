//! The renderer on lavapipe, validation layer on (any warning or error it
//! reports fails the test): every GPU method against the f64 oracle,
//! recomputed from the read-back G-buffer at every covered pixel; the image
//! orientation and the environment convention; the demo from the CLI.

#![allow(clippy::needless_range_loop)] // per-channel loops over parallel arrays

mod gpu_common;

use closedlight::env::{EnvSource, Environment};
use closedlight::scene::Scene;
use closedlight::scene::demo::bundled_maps;
use closedlight::shading::DistanceModel;
use closedlight::technique::AreaMethod;
use closedlight::technique::EnvMethod;
use glam::DVec3;
use gpu_common::{EnvLight, compare, oracle, render};
use std::f64::consts::PI;
use std::path::Path;

const SCENE: &str = r#"
[camera]
kind = "perspective"
position = [0.3, 1.0, 3.6]
target = [0.0, -0.1, 0.0]
fov_y_degrees = 45.0

[environment]
path = "ENV"
intensity = 0.7
cube_size = 16

[[object]]
shape = "sphere"
center = [0.0, 0.0, 0.0]
radius = 0.8
albedo = [0.7, 0.5, 0.3]
specular = [0.3, 0.3, 0.3]
shininess = 24.0

[[object]]
shape = "plane"
point = [0.0, -0.8, 0.0]
normal = [0.0, 1.0, 0.0]
size = 6.0
albedo = [0.5, 0.6, 0.7]
specular = [0.1, 0.1, 0.1]
shininess = 8.0

[[area_light]]
corner = [-0.6, 1.6, -0.4]
edge1 = [1.2, 0.0, 0.0]
edge2 = [0.0, 0.2, 0.9]
radiance = [6.0, 5.0, 4.0]

[[area_light]]
corner = [1.3, 0.2, 1.2]
edge1 = [0.0, 0.0, -0.8]
edge2 = [0.0, 0.7, 0.0]
radiance = [2.0, 3.0, 4.0]
"#;

fn scene() -> Scene {
    let studio = bundled_maps()[0].display().to_string();
    Scene::parse(&SCENE.replace("ENV", &studio), Path::new("test.toml")).unwrap()
}

const SIZE: (u32, u32) = (64, 48);

#[test]
fn every_area_method_matches_the_oracle() {
    // f32 shader vs f64 oracle on the same G-buffer inputs; limits on the
    // worst pixel, the 99th percentile and the median, with the measured
    // values (this scene, 64x48, s = 24 on the sphere, 8 on the floor):
    // - lambert-paper-*: a few dozen f32 operations, measured worst 1e-6.
    // - lambert-exact, phong-exact: worst 6.8e-4 / 3.8e-4, median 3e-6 /
    //   1.4e-6. The worst pixels see a light mostly below their horizon:
    //   the clipped polygon's edge terms (size ~ the unclipped sum) cancel
    //   to a small E, so f32 leaves an absolute error of ~1e-6 of the peak.
    //   The f64 twin detects that cancellation and integrates numerically;
    //   the shader has no such fallback.
    // - phong-paper-stable-*: logs and exps of s ln(z/d), worst 4e-5.
    // - phong-paper-trinomial-*: median 1e-7 but worst 12%: the expansion
    //   cancels catastrophically in f32 at s = 24 on part of the sphere
    //   (there the CPU f32 evaluation of the same formula returns 0, 100%
    //   off; the GPU's differs only by operation order). The limits say so.
    let scene = scene();
    // (method, worst, p99, median)
    let cases = [
        (AreaMethod::LambertExact, 2e-3, 5e-4, 1e-5),
        (
            AreaMethod::LambertPaper(DistanceModel::Centre),
            1e-5,
            1e-5,
            1e-6,
        ),
        (
            AreaMethod::LambertPaper(DistanceModel::Mean),
            1e-5,
            1e-5,
            1e-6,
        ),
        (AreaMethod::PhongExact, 2e-3, 5e-4, 1e-5),
        // Measured 3.1e-4 / 1.5e-4 / 3.8e-6: the table's lookup in f32
        // (acos of a cosine near 1 moves theta by 3e-4 rad) on top of
        // lambert-exact's own f32 error on the transformed light.
        (AreaMethod::PhongLtc, 1e-3, 5e-4, 2e-5),
        (
            AreaMethod::PhongPaperStable(DistanceModel::Centre),
            2e-4,
            2e-5,
            1e-6,
        ),
        (
            AreaMethod::PhongPaperStable(DistanceModel::Mean),
            2e-4,
            2e-5,
            1e-6,
        ),
        (
            AreaMethod::PhongPaperTrinomial(DistanceModel::Centre),
            0.3,
            5e-3,
            1e-5,
        ),
        (
            AreaMethod::PhongPaperTrinomial(DistanceModel::Mean),
            0.3,
            5e-3,
            1e-5,
        ),
    ];
    // A closed form without a case here fails: every GPU method is checked
    // against its oracle.
    let covered: Vec<&str> = cases.iter().map(|c| c.0.technique().name()).collect();
    for m in closedlight::technique::closed_form_methods() {
        assert!(covered.contains(&m.technique().name()), "{m} has no case");
    }
    let mut report = Vec::new();
    for (m, worst_max, p99_max, median_max) in cases {
        let frame = render(&scene, None, Some(m), None, SIZE);
        let (worst, p99, median, count) =
            compare(&frame, &|i| oracle(&frame, i, &scene, Some(m), None));
        assert!(count >= 1000, "{count} covered pixels");
        report.push(format!(
            "{m}: worst {worst:.2e} p99 {p99:.2e} median {median:.2e}"
        ));
        assert!(
            worst <= worst_max && p99 <= p99_max && median <= median_max,
            "{m} over its limits: {report:#?}"
        );
    }
    eprintln!("{report:#?}");
}

#[test]
fn every_environment_method_matches_the_oracle() {
    // Measured worst (K = 1..8): DCT 7e-7, paper DCT 4e-7, dct-auto 6e-7,
    // SH 9e-7, irradiance map 2.4e-7 (env-auto renders as one here: 2.6e-7);
    // limit 5e-5 for the DCTs (sums of up to K^2 terms per chord in f32)
    // and 1e-5 for the others.
    let scene = scene();
    let e = scene.environment.as_ref().unwrap();
    let env = e.load(None).unwrap();
    let cases = [
        (EnvMethod::Dct(1), 5e-5),
        (EnvMethod::Dct(4), 5e-5),
        (EnvMethod::Dct(8), 5e-5),
        (EnvMethod::DctPlain(3), 5e-5),
        (EnvMethod::DctPaper(DistanceModel::Centre, 2), 5e-5),
        (EnvMethod::DctPaper(DistanceModel::Mean, 4), 5e-5),
        // (1e-2 is refused on this 16^2-per-face cube: env-dct:16 measures 8.8e-3.)
        (EnvMethod::DctAuto(1), 5e-5),
        (EnvMethod::Auto(1), 1e-5),
        (EnvMethod::Auto(2), 1e-5),
        (EnvMethod::Sh(2), 1e-5),
        (EnvMethod::Sh(8), 1e-5),
        (EnvMethod::IrradianceMap(8), 1e-5),
    ];
    // A GPU method without a case here fails (Monte Carlo has its own test,
    // in distribution, below).
    let covered: Vec<&str> = cases.iter().map(|c| c.0.technique().name()).collect();
    for e in closedlight::methods::ENV_METHODS
        .iter()
        .filter(|e| e.gpu.is_some() && e.cpu)
    {
        let t = closedlight::technique::env::find(e.name).unwrap();
        assert!(
            t.is_monte_carlo() || covered.contains(&e.name),
            "{} has no case",
            e.name
        );
    }
    let mut report = Vec::new();
    for (m, tol) in cases {
        if let EnvMethod::DctAuto(p) = m {
            // Faces truncated differently: the per-face layout is exercised.
            let ks = env.dct_auto_choice(p).unwrap().ks;
            assert!(ks.iter().any(|&k| k != ks[0]), "{m}: {ks:?}");
            assert!(ks.iter().any(|&k| k > 1), "{m}: {ks:?}");
        }
        let frame = render(&scene, Some(&env), None, Some(m), SIZE);
        let (worst, _, _, count) = compare(&frame, &|i| {
            oracle(&frame, i, &scene, None, Some(EnvLight::diffuse(&env, m)))
        });
        assert!(count >= 1000);
        report.push(format!("{m}: {worst:.2e}"));
        assert!(
            worst <= tol,
            "{m}: worst relative error {worst:.3e} > {tol:e} ({report:?})"
        );
    }
    eprintln!("{report:?}");
}

#[test]
fn monte_carlo_on_the_gpu_matches_in_distribution() {
    // Per pixel, (GPU estimate - reference) / (CPU Monte Carlo's standard
    // error at the same N): unbiased estimators of the same texel map give
    // a mean near 0 and a spread near 1. Asserted over the covered pixels:
    // |mean z| < 0.15 and RMS z within [0.7, 1.3] (the GPU's random numbers
    // are its own; only their distribution is compared).
    let scene = scene();
    let e = scene.environment.as_ref().unwrap();
    let env = e.load(None).unwrap();
    let n_samples = 64;
    let frame = render(
        &scene,
        Some(&env),
        None,
        Some(EnvMethod::Mc(n_samples)),
        SIZE,
    );
    let mut zs = Vec::new();
    for i in 0..frame.beauty.len() {
        if frame.position[i][3] != 1.0 {
            continue;
        }
        let n = DVec3::new(
            frame.normal[i][0] as f64,
            frame.normal[i][1] as f64,
            frame.normal[i][2] as f64,
        );
        let scale = frame.albedo[i][1] as f64 / PI * e.intensity;
        let reference = env.reference(n)[1] * scale;
        // The estimator's standard deviation from a long CPU run at this normal.
        let long = env.evaluate(EnvMethod::Mc(4096), n, i as u64).unwrap();
        let sigma = long.stderr.unwrap()[1] * (4096.0f64 / n_samples as f64).sqrt() * scale;
        if sigma > 0.0 {
            zs.push((frame.beauty[i][1] as f64 - reference) / sigma);
        }
    }
    assert!(zs.len() >= 1000);
    let mean = zs.iter().sum::<f64>() / zs.len() as f64;
    let rms = (zs.iter().map(|z| z * z).sum::<f64>() / zs.len() as f64).sqrt();
    assert!(
        mean.abs() < 0.15 && rms > 0.7 && rms < 1.3,
        "mean z {mean:.3}, rms z {rms:.3} over {}",
        zs.len()
    );
}

#[test]
fn image_is_not_flipped_and_the_environment_convention_holds() {
    // An equirect lit only around u = 1/4 (which the docs say is +X), a
    // white sphere at the origin seen from +Z, and a small sphere at +X +Y.
    // +X must end up on the right of the image, +Y at the top, and the lit
    // side of the big sphere must be its +X side.
    let dir = std::env::temp_dir().join(format!("closedlight-orient-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let map = dir.join("east.exr");
    let (w, h) = (64, 32);
    exr::prelude::write_rgb_file(&map, w, h, |x, y| {
        let u = (x as f32 + 0.5) / w as f32;
        let v = (y as f32 + 0.5) / h as f32;
        if (u - 0.25).abs() < 0.1 && (v - 0.5).abs() < 0.15 {
            (50.0f32, 50.0f32, 50.0f32)
        } else {
            (0.0, 0.0, 0.0)
        }
    })
    .unwrap();
    let toml = format!(
        r#"
[camera]
kind = "orthographic"
position = [0.0, 0.0, 5.0]
target = [0.0, 0.0, 0.0]
height = 4.0
[environment]
path = "{}"
cube_size = 16
[[object]]
shape = "sphere"
center = [0.0, 0.0, 0.0]
radius = 1.0
albedo = [1.0, 1.0, 1.0]
[[object]]
shape = "sphere"
center = [1.5, 1.5, 0.0]
radius = 0.3
albedo = [1.0, 1.0, 1.0]
"#,
        map.display()
    );
    let scene = Scene::parse(&toml, Path::new("orient.toml")).unwrap();
    let env = Environment::load(
        &EnvSource::Equirect(map.clone()),
        16,
        None,
        &mut |_, _, _| {},
    )
    .unwrap();
    let (w, h) = (64u32, 64u32);
    let frame = render(&scene, Some(&env), None, Some(EnvMethod::Sh(2)), (w, h));
    let at = |x: u32, y: u32| (y * w + x) as usize;
    // Small sphere: world (1.5, 1.5) -> right half, top half of the image.
    let small = at(
        w / 2 + (1.5 / 2.0 * (w / 2) as f64) as u32,
        h / 2 - (1.5 / 2.0 * (h / 2) as f64) as u32,
    );
    assert_eq!(
        frame.position[small][3], 1.0,
        "the +X+Y sphere is not at the top right"
    );
    assert!(frame.position[small][0] > 1.0 && frame.position[small][1] > 1.0);
    let mirrored = at(
        w / 2 - (1.5 / 2.0 * (w / 2) as f64) as u32,
        h / 2 + (1.5 / 2.0 * (h / 2) as f64) as u32,
    );
    assert_eq!(frame.position[mirrored][3], 0.0);
    // Big sphere: the +X side (right) is lit, the -X side (left) is dark.
    let right = frame.beauty[at(w / 2 + 12, h / 2)][0];
    let left = frame.beauty[at(w / 2 - 12, h / 2)][0];
    assert!(
        right > 10.0 * left.max(1e-6) && right > 0.1,
        "right {right} left {left}"
    );
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn a_scene_without_lights_or_environment_compiles_neither() {
    // Leave out what the scene does not need: the variant is AREA_NONE /
    // ENV_NONE whatever methods were asked for.
    let mut scene = scene();
    scene.lights.clear();
    let frame = render(
        &scene,
        None,
        Some(AreaMethod::PhongExact),
        Some(EnvMethod::Dct(4)),
        (16, 16),
    );
    assert_eq!((frame.variant.area, frame.variant.env), (0, 0));
    assert!(frame.beauty.iter().all(|p| p[0] == 0.0));
}

#[test]
fn demo_renders_from_the_cli() {
    let dir = std::env::temp_dir().join(format!("closedlight-demo-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let out = dir.join("demo.png");
    let status = std::process::Command::new(env!("CARGO_BIN_EXE_closedlight"))
        .args(["render", "--out"])
        .arg(&out)
        .args([
            "--size",
            "96x64",
            "--validation",
            "--area-method",
            "lambert-exact",
            "--env-method",
            "sh:2",
        ])
        .env("CLOSEDLIGHT_CACHE_DIR", dir.join("cache"))
        .output()
        .unwrap();
    assert!(
        status.status.success(),
        "{}",
        String::from_utf8_lossy(&status.stderr)
    );
    let img = image::open(&out).unwrap().to_rgb8();
    assert_eq!(img.dimensions(), (96, 64));
    // Non-trivial: many distinct values, some bright, some dark.
    let mut values: Vec<[u8; 3]> = img.pixels().map(|p| p.0).collect();
    values.sort();
    values.dedup();
    assert!(values.len() > 100, "{} distinct colours", values.len());
    assert!(img.pixels().any(|p| p.0[0] > 150) && img.pixels().any(|p| p.0[0] < 20));
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn every_tonemap_operator_matches_its_twin() {
    use closedlight::render::tonemap::display_transform;
    use closedlight::render::{RenderSettings, Tonemap};
    let scene = scene();
    for (op, ev) in [
        (Tonemap::PbrNeutral, 0.0f32),
        (Tonemap::PbrNeutral, 2.0),
        (Tonemap::Aces, 1.0),
        (Tonemap::Reinhard, -1.0),
        (Tonemap::Linear, 0.0),
    ] {
        let settings = RenderSettings {
            width: 48,
            height: 40,
            area_method: Some(AreaMethod::LambertExact),
            exposure_ev: ev,
            tonemap: op,
            ..RenderSettings::default()
        };
        let frame = gpu_common::render_with(&scene, None, &settings);
        let mut worst = 0i32;
        for (hdr, ldr) in frame.beauty.iter().zip(&frame.ldr) {
            let want = display_transform(
                [hdr[0] as f64, hdr[1] as f64, hdr[2] as f64],
                2f64.powf(ev as f64),
                op,
            );
            for c in 0..3 {
                let w = (want[c] * 255.0).round() as i32;
                worst = worst.max((ldr[c] as i32 - w).abs());
            }
        }
        // The UNORM store rounds to nearest; f32 against f64 can move a
        // value sitting on a rounding boundary by one code.
        assert!(worst <= 1, "{op} at {ev} EV: off by {worst} codes");
        let lit = frame.ldr.iter().filter(|p| p[0] > 0).count();
        assert!(lit > frame.ldr.len() / 4, "{op}: {lit} lit pixels");
    }
}

/// A scene of no objects: every pixel is background.
fn empty_scene(direction: [f64; 3]) -> closedlight::scene::Scene {
    let studio = bundled_maps()[0].display().to_string();
    let text = format!(
        r#"[camera]
kind = "perspective"
position = [0.0, 0.0, 0.0]
target = [{}, {}, {}]
fov_y_degrees = 50.0
[environment]
path = "{studio}"
intensity = 1.5
"#,
        direction[0], direction[1], direction[2]
    );
    closedlight::scene::Scene::parse(&text, std::path::Path::new("bg.toml")).unwrap()
}

#[test]
fn the_background_is_the_environment_along_the_camera_ray() {
    use closedlight::env::cubemap::Cubemap;
    use closedlight::env::load::HdrImage;
    use closedlight::render::background::{background_cube, background_radiance};
    use closedlight::render::{Background, RenderSettings};
    // An equirect that is red only around the u = 1/4 column (Mitsuba's
    // convention puts +X there) and dim grey elsewhere.
    let (w, h) = (64usize, 32usize);
    let texels = (0..w * h)
        .map(|i| {
            let u = ((i % w) as f64 + 0.5) / w as f64;
            if (u - 0.25).abs() < 0.05 {
                [10.0, 0.0, 0.0]
            } else {
                [0.1, 0.1, 0.1]
            }
        })
        .collect();
    let img = HdrImage {
        width: w,
        height: h,
        texels,
        clamped_negative: 0,
    };
    let env = Environment::from_cubemap(Cubemap::from_equirect(&img, 16), "red column");
    for (blur, tol) in [(0u32, 1e-4), (2, 1e-4)] {
        let scene = empty_scene([1.0, 0.0, 0.0]);
        let settings = RenderSettings {
            width: 40,
            height: 30,
            background: Background::Environment { blur },
            ..RenderSettings::default()
        };
        let frame = gpu_common::render_with(&scene, Some(&env), &settings);
        let cube = background_cube(&env.cube, blur);
        let mut worst: f64 = 0.0;
        for y in 0..30u32 {
            for x in 0..40u32 {
                let want = background_radiance(&scene.camera, (40, 30), (x, y), &cube, 1.5);
                let got = frame.beauty[(y * 40 + x) as usize];
                for c in 0..3 {
                    worst = worst.max((got[c] as f64 - want[c]).abs() / (want[c].abs() + 1e-3));
                }
            }
        }
        // f32 ray directions against f64 ones move a bilinear lookup by
        // ~1e-6 of a texel; the radiance jumps 100x across the column edge.
        assert!(worst < tol, "blur {blur}: worst relative error {worst:.2e}");
        if blur == 0 {
            let centre = frame.beauty[15 * 40 + 20];
            assert!(centre[0] > 5.0 && centre[1] < 1.0, "looking +X: {centre:?}");
        }
    }
    // Looking the other way (-X, u = 3/4) the centre is grey.
    let frame = gpu_common::render_with(
        &empty_scene([-1.0, 0.0, 0.0]),
        Some(&env),
        &RenderSettings {
            width: 40,
            height: 30,
            ..RenderSettings::default()
        },
    );
    let centre = frame.beauty[15 * 40 + 20];
    assert!(
        (centre[0] - 0.15).abs() < 1e-3 && (centre[1] - 0.15).abs() < 1e-3,
        "{centre:?}"
    );
    // Black and colour backgrounds are what they say.
    for (bg, want) in [
        (Background::Colour([0.0; 3]), [0.0f32; 3]),
        (Background::Colour([0.25, 0.5, 1.0]), [0.25, 0.5, 1.0]),
    ] {
        let frame = gpu_common::render_with(
            &empty_scene([1.0, 0.0, 0.0]),
            Some(&env),
            &RenderSettings {
                width: 8,
                height: 8,
                background: bg,
                ..RenderSettings::default()
            },
        );
        assert!(frame.beauty.iter().all(|p| p[..3] == want), "{bg}");
    }
}

#[test]
fn position_from_reversed_depth_lies_on_the_surface_and_the_camera_ray() {
    // The G-buffer stores no position: lighting unprojects each pixel's
    // reversed-Z depth (and writes what it got to the position AOV). The
    // demo's floor is the plane y = -1, exact in f32, so on it
    // |y + 1| <= 1e-6 |p - camera|, and p lies on the pixel centre's camera
    // ray (computed in f64 on the CPU) within 1e-6 |p - camera|. Bound:
    // reversed-Z f32 depth keeps distance to ~6e-8 relative at every range
    // and the f32 unprojection adds a few ulps; the old depth convention
    // (near 1e-3, far 1e4) gave ~1e-4 here. The floor's octahedral normal
    // decodes to exactly (0, 1, 0).
    let scene = closedlight::scene::demo::scene().unwrap();
    let (w, h) = (96u32, 64u32);
    let frame = render(&scene, None, Some(AreaMethod::LambertExact), None, (w, h));
    let cam = scene.camera.position;
    let mut floor = 0;
    let mut worst = 0.0f64;
    for y in 0..h {
        for x in 0..w {
            let i = (y * w + x) as usize;
            if frame.position[i][3] != 1.0 {
                continue;
            }
            let p = DVec3::new(
                frame.position[i][0] as f64,
                frame.position[i][1] as f64,
                frame.position[i][2] as f64,
            );
            let dist = (p - cam).length();
            let ray = closedlight::render::background::camera_ray(&scene.camera, w, h, x, y);
            let off_ray = (p - cam).cross(ray).length() / dist;
            worst = worst.max(off_ray);
            assert!(off_ray <= 1e-6, "pixel ({x},{y}): {off_ray:e} off the ray");
            if frame.normal[i][1] == 1.0 {
                floor += 1;
                assert_eq!(frame.normal[i][0], 0.0);
                assert_eq!(frame.normal[i][2], 0.0);
                let dy = (p.y + 1.0).abs() / dist;
                worst = worst.max(dy);
                assert!(dy <= 1e-6, "pixel ({x},{y}): y = {} ({dy:e})", p.y);
            }
        }
    }
    assert!(floor > 1000, "{floor} floor pixels");
    eprintln!("worst relative position error {worst:.2e}");
}

/// An orthographic camera's depth is linear between its planes, so its
/// resolution is their distance apart: with the planes fit to the scene's
/// box (`Camera::depth_range`), positions rebuilt from f32 depth lie on a
/// tilted plane within 2e-6 (the scene is about 8 across), and never
/// outside a unit sphere by more than 2e-6 (its facets lie inside it, by
/// up to 1.1e-3 at a facet's centre for the 48 x 96 tessellation). The
/// fixed range 1e-2..1e4 put them up to 1.8e-3 off.
#[test]
fn orthographic_positions_are_exact_to_the_scene_size() {
    let toml = r#"
[camera]
kind = "orthographic"
position = [0.3, 0.2, 5.0]
target = [0.0, 0.0, 0.0]
height = 3.0
[[object]]
shape = "plane"
point = [0.0, 0.0, -1.5]
normal = [0.06, 0.04, 1.0]
size = 8.0
albedo = [1.0, 1.0, 1.0]
[[object]]
shape = "sphere"
center = [0.0, 0.0, 0.0]
radius = 1.0
albedo = [1.0, 1.0, 1.0]
[[point_light]]
position = [0.0, 0.0, 4.0]
intensity = [1.0, 1.0, 1.0]
"#;
    let scene = Scene::parse(toml, Path::new("ortho.toml")).unwrap();
    let (w, h) = (96u32, 96u32);
    let frame = render(&scene, None, Some(AreaMethod::LambertExact), None, (w, h));
    let plane_n = DVec3::new(0.06, 0.04, 1.0).normalize();
    let (mut plane_worst, mut sphere_lo, mut sphere_hi, mut planes, mut spheres) =
        (0.0f64, f64::INFINITY, f64::NEG_INFINITY, 0, 0);
    for i in 0..(w * h) as usize {
        if frame.position[i][3] != 1.0 {
            continue;
        }
        let p = DVec3::new(
            frame.position[i][0] as f64,
            frame.position[i][1] as f64,
            frame.position[i][2] as f64,
        );
        let r = p.length();
        if r < 1.01 {
            spheres += 1;
            sphere_lo = sphere_lo.min(r);
            sphere_hi = sphere_hi.max(r);
        } else {
            planes += 1;
            plane_worst = plane_worst.max((p - DVec3::new(0.0, 0.0, -1.5)).dot(plane_n).abs());
        }
    }
    eprintln!(
        "orthographic: plane within {plane_worst:.1e} ({planes} px), sphere radius {sphere_lo:.7}..{sphere_hi:.7} ({spheres} px)"
    );
    assert!(planes > 1000 && spheres > 1000);
    // The plane's vertices are f32: its own rounding is ~1e-7.
    assert!(plane_worst < 2e-6, "plane {plane_worst:e}");
    // Radius 1 to within the facets (1.1e-3 inside) plus 2e-6.
    assert!(sphere_hi < 1.0 + 2e-6, "outside by {:e}", sphere_hi - 1.0);
    assert!(
        sphere_lo > 1.0 - 1.1e-3 - 2e-6,
        "inside by {:e}",
        1.0 - sphere_lo
    );
}

#[test]
fn error_vs_measures_a_render_against_its_f64_reference() {
    // `render --error-vs exact`. Without a map: a lambert-exact render
    // against lambert-exact in f64 is f32 rounding plus the shader's known
    // cancellation where a light is mostly below the horizon (the oracle
    // test's limits: worst 2e-3, p99 5e-4; here measured RMS 7.5e-5, max
    // 9.1e-4), so RMS <= 5e-4 and max <= 2e-3; the paper's Lambert model
    // errs by tens of percent at the demo's d^2/A (report area-error), so
    // its RMS > 1e-2.
    // With env-sh:8 against env-reference the error is SH's truncation:
    // 1.1e-2 relative RMS over random normals on the studio map (report
    // env-error), so between 1e-3 and 1e-1 here. The error image has the
    // frame's size plus the colour bar (28 rows), and is not one colour.
    let dir = std::env::temp_dir().join(format!("closedlight-errvs-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let run_with = |area: &str, env: &str, shadows: &str| -> serde_json::Value {
        let out = std::process::Command::new(env!("CARGO_BIN_EXE_closedlight"))
            .args(["render", "--out"])
            .arg(dir.join("frame.png"))
            .args(["--size", "96x64", "--validation", "--area-method", area])
            .args(["--shadows", shadows])
            // The estimator itself (the filter's error: tests/denoise.rs,
            // `report denoise`).
            .args(["--denoise", "off"])
            // The diffuse environment alone (tests/env_phong.rs checks the glossy term).
            .args(["--env-phong-method", "none"])
            .args(["--env-method", env, "--error-vs", "exact", "--error-out"])
            .arg(dir.join(format!("{area}-{env}.png")))
            .env("CLOSEDLIGHT_CACHE_DIR", dir.join("cache"))
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let line = String::from_utf8_lossy(&out.stdout)
            .lines()
            .last()
            .unwrap()
            .to_string();
        serde_json::from_str(&line).unwrap()
    };
    // The shading alone: shadows off (the demo's sphere shadows its floor).
    let run = |area: &str, env: &str| run_with(area, env, "off");
    let rms = |v: &serde_json::Value| v["rel_rms"].as_f64().unwrap();
    let exact = run("lambert-exact", "none");
    let paper = run("lambert-paper-centre", "none");
    let sh = run("lambert-exact", "sh:8");
    assert_eq!(exact["reference"], "lambert-exact");
    assert_eq!(sh["reference"], "lambert-exact,env-reference");
    assert!(rms(&exact) <= 5e-4, "exact: {exact}");
    assert!(exact["rel_max"].as_f64().unwrap() <= 2e-3, "exact: {exact}");
    assert!(rms(&paper) > 1e-2, "paper: {paper}");
    assert!((1e-3..1e-1).contains(&rms(&sh)), "sh: {sh}");
    assert!(exact["pixels"].as_u64().unwrap() > 2000);
    // With shadows the frame keeps them and the reference is the exact
    // shadowed one (docs/math.md section 12.2): rt:256 is near it, rt:1
    // far off (its penumbrae are 0 or 1 a pixel). Measured rel_rms 0.042
    // and 0.87 (PSNR 68 and 32 dB): the per-pixel relative error is large
    // where little of the light is visible (0.002 of visibility is 4% of a
    // pixel that sees 5% of the light).
    let rt256 = run_with("lambert-exact", "none", "rt:256");
    let rt1 = run_with("lambert-exact", "none", "rt:1");
    assert_eq!(rt256["reference"], "lambert-exact,exact-shadowed");
    eprintln!("shadowed: rt:256 {rt256}, rt:1 {rt1}");
    assert!(rms(&rt256) <= 0.1, "rt:256: {rt256}");
    assert!(rms(&rt1) > 4.0 * rms(&rt256), "rt:1: {rt1}");
    assert!(exact["psnr_db"].as_f64().unwrap() > paper["psnr_db"].as_f64().unwrap());
    let img = image::open(dir.join("lambert-exact-sh:8.png"))
        .unwrap()
        .to_rgb8();
    assert_eq!(img.dimensions(), (96, 64 + 28));
    let distinct: std::collections::HashSet<[u8; 3]> = img.pixels().map(|p| p.0).collect();
    assert!(distinct.len() > 50, "{} colours", distinct.len());
}

#[test]
fn error_vs_takes_textured_lights_against_their_texel_sums() {
    // `render --error-vs exact` on a scene with a textured light: the
    // window by lambert-textured-blocks:16 (16 x 16 exact block means of
    // its 48 x 32 texels) against lambert-textured-reference (every texel
    // by Lambert's formula), the fill light by lambert-exact. A number,
    // not a silent null: finite, and the block means' error (measured
    // rel_rms 1.3e-2 at 48x36; held to 5e-2). And `--env-method none`
    // with a named glossy method says, on stderr, that the glossy term is
    // off with it.
    let dir = std::env::temp_dir().join(format!("closedlight-errvs-tex-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_closedlight"))
        .arg("render")
        .arg(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/assets/scenes/textured.toml"
        ))
        .args(["--size", "48x36", "--validation", "--shadows", "off"])
        .args(["--area-method", "lambert-exact"])
        .args(["--textured-method", "lambert-textured-blocks:16"])
        .args(["--env-method", "none", "--env-phong-method", "blocks:8"])
        .args(["--error-vs", "exact", "--out"])
        .arg(dir.join("frame.png"))
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{stderr}");
    assert!(
        stderr.contains("--env-phong-method blocks:8 is off with --env-method none"),
        "{stderr}"
    );
    let line = String::from_utf8_lossy(&out.stdout)
        .lines()
        .last()
        .unwrap()
        .to_string();
    let v: serde_json::Value = serde_json::from_str(&line).unwrap();
    eprintln!("textured error-vs: {v}");
    assert_eq!(v["reference"], "lambert-exact,lambert-textured-reference");
    let rms = v["rel_rms"].as_f64().unwrap_or(f64::NAN);
    assert!(rms.is_finite() && rms < 5e-2, "{v}");
    let _ = std::fs::remove_dir_all(&dir);
}
