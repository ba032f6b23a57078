//! The glossy environment (`S_env`, docs/math.md section 14) on lavapipe,
//! validation layer on: every GPU glossy method against its f64 twin from
//! the read-back G-buffer; a white furnace (a constant map, where every
//! method's reflection is the map's radiance: physics, not twins);
//! Monte Carlo in distribution; and orthographic views, whose view
//! direction is the camera's axis.

#![allow(clippy::needless_range_loop)]

mod gpu_common;
mod map_cache;

use closedlight::env::Environment;
use closedlight::geometry::cube::Cubemap;
use closedlight::render::{Readback, RenderSettings};
use closedlight::scene::Scene;
use closedlight::scene::demo::bundled_maps;
use closedlight::technique::EnvPhongMethod;
use gpu_common::{EnvLight, compare, oracle, render_with};
use std::path::Path;

/// Three spheres (a mirror, s = 64, s = 1) on a glossy floor (s = 8): R
/// above, at and below the horizon along the silhouettes.
const SCENE: &str = r#"
[camera]
kind = "KIND"
position = [0.4, 1.2, 4.0]
target = [0.0, -0.1, 0.0]
fov_y_degrees = 45.0
height = 3.4

[environment]
path = "ENV"
intensity = 0.8
cube_size = 16

[[object]]
shape = "sphere"
center = [-1.0, 0.0, 0.0]
radius = 0.55
albedo = [0.0, 0.0, 0.0]
specular = [0.9, 0.9, 0.9]
shininess = 10000.0

[[object]]
shape = "sphere"
center = [0.2, 0.0, -0.2]
radius = 0.55
albedo = [0.1, 0.1, 0.1]
specular = [0.8, 0.6, 0.4]
shininess = 64.0

[[object]]
shape = "sphere"
center = [1.2, 0.0, 0.3]
radius = 0.45
albedo = [0.2, 0.2, 0.2]
specular = [0.5, 0.5, 0.5]
shininess = 1.0

[[object]]
shape = "plane"
point = [0.0, -0.55, 0.0]
normal = [0.0, 1.0, 0.0]
size = 6.0
albedo = [0.3, 0.3, 0.3]
specular = [0.4, 0.4, 0.4]
shininess = 8.0

[[area_light]]
corner = [-0.6, 1.6, -0.4]
edge1 = [1.2, 0.0, 0.0]
edge2 = [0.0, 0.2, 0.9]
radiance = [6.0, 5.0, 4.0]
"#;

fn scene(kind: &str) -> Scene {
    let studio = bundled_maps()[0].display().to_string();
    let text = SCENE.replace("ENV", &studio).replace("KIND", kind);
    Scene::parse(&text, Path::new("test.toml")).unwrap()
}

const SIZE: (u32, u32) = (64, 48);

fn settings(
    area: Option<closedlight::technique::AreaMethod>,
    glossy: EnvPhongMethod,
) -> RenderSettings {
    RenderSettings {
        width: SIZE.0,
        height: SIZE.1,
        area_method: area,
        env_method: None,
        env_phong_method: Some(glossy),
        shadows: closedlight::render::Shadows::Off,
        readback: Readback::ALL,
        ..RenderSettings::default()
    }
}

/// The scene's map, through the tests' shared cache.
fn load_map(scene: &Scene) -> Environment {
    let map = scene.environment.as_ref().expect("the scene names a map");
    map.load(Some(map_cache::cache())).unwrap()
}

/// Each GPU glossy method against its f64 twin, the diffuse environment
/// off so that the environment's part of every pixel is its glossy term.
#[test]
fn every_glossy_method_matches_its_twin() {
    let scene = scene("perspective");
    let env = load_map(&scene);
    // (method, worst). Measured worst: prefiltered 6.6e-6 (bilinear taps
    // and a blend in f32), blocks 8e-6 / 1.4e-5 / 3.1e-5 for K = 1, 4, 16
    // (the recurrence where it keeps 5 digits, the polar rule's f32 sums
    // elsewhere), SH 4.8e-5 (the zonal recurrence and the basis in f32).
    let cases = [
        (EnvPhongMethod::Prefiltered(8), 5e-5),
        (EnvPhongMethod::Prefiltered(32), 5e-5),
        (EnvPhongMethod::Blocks(1), 2e-4),
        (EnvPhongMethod::Blocks(4), 2e-4),
        (EnvPhongMethod::Blocks(16), 2e-4),
        (EnvPhongMethod::Sh(2), 2e-4),
        (EnvPhongMethod::Sh(8), 2e-4),
    ];
    let covered: Vec<&str> = cases.iter().map(|c| c.0.technique().name()).collect();
    for e in closedlight::methods::ENV_PHONG_METHODS
        .iter()
        .filter(|e| e.gpu.is_some() && e.cpu)
    {
        let t = closedlight::technique::env_phong::find(e.name).unwrap();
        assert!(
            t.is_monte_carlo() || covered.contains(&e.name),
            "{} has no case",
            e.name
        );
    }
    let mut report = Vec::new();
    for (m, tol) in cases {
        let frame = render_with(&scene, Some(&env), &settings(None, m));
        let light = EnvLight {
            env: &env,
            diffuse: None,
            glossy: Some(m),
            turn: closedlight::env::rotation::UNTURNED,
        };
        let (worst, p99, median, count) =
            compare(&frame, &|i| oracle(&frame, i, &scene, None, Some(light)));
        assert!(count >= 1000);
        report.push(format!(
            "{m}: worst {worst:.2e} p99 {p99:.2e} median {median:.2e}"
        ));
        assert!(worst <= tol, "{m}: {report:#?}");
    }
    eprintln!("{report:#?}");
}

/// A constant map `L`: wherever the lobe lies above the horizon, the
/// reflection `(s'+1)/(2 pi) S_env` is `L` whatever the method (the white
/// furnace), so each sphere pixel whose `R` is well above its horizon
/// reads `specular I L` (the spheres' albedo and the area light off).
/// A glossy sphere at the origin on a square floor centred under it,
/// both mapped onto themselves by a quarter turn about +y (the sphere's
/// 96 segments, the square's corners), seen from `EYE`.
const TURNTABLE: &str = r#"
[camera]
kind = "perspective"
position = EYE
target = [0.0, 0.0, 0.0]
fov_y_degrees = 40.0

[environment]
path = "ENV"
cube_size = 16

[[object]]
shape = "sphere"
center = [0.0, 0.0, 0.0]
radius = 0.6
albedo = [0.3, 0.3, 0.3]
specular = [0.6, 0.6, 0.6]
shininess = 64.0

[[object]]
shape = "plane"
point = [0.0, -0.6, 0.0]
normal = [0.0, 1.0, 0.0]
size = 4.0
albedo = [0.5, 0.5, 0.5]
specular = [0.2, 0.2, 0.2]
shininess = 8.0
"#;

/// Turning the map by a quarter turn about +y (`--env-rotation 90`,
/// docs/math.md section 5.6) and the eye with it, from +z to +x, gives
/// the unturned frame: the diffuse and glossy light, the background and
/// the environment's shadow rays (the floor under the sphere) all turn
/// together, and in the stated sense. The unturned frame is pinned to the
/// oracle by the other tests; this one checks the turn against the
/// geometry, independently of the shader's own rotation. Turning the map
/// the other way must fail it, so the check can fail.
#[test]
fn turning_the_map_with_the_eye_changes_nothing() {
    let studio = bundled_maps()[0].display().to_string();
    let at = |eye: &str| {
        let text = TURNTABLE.replace("ENV", &studio).replace("EYE", eye);
        Scene::parse(&text, Path::new("turntable.toml")).unwrap()
    };
    let (front, side) = (at("[0.0, 1.2, 4.0]"), at("[4.0, 1.2, 0.0]"));
    let env = load_map(&front);
    let settings = |deg| RenderSettings {
        width: 48,
        height: 48,
        env_method: Some(closedlight::technique::EnvMethod::Sh(2)),
        env_phong_method: Some(EnvPhongMethod::Prefiltered(16)),
        shadows: closedlight::render::Shadows::Rt(4),
        env_rotation_deg: deg,
        ..RenderSettings::default()
    };
    let unturned = render_with(&front, Some(&env), &settings(0.0));
    let diff = |deg: f64| {
        let turned = render_with(&side, Some(&env), &settings(deg));
        let mut d: Vec<f64> = (0..turned.beauty.len())
            .map(|i| {
                let (a, b) = (turned.beauty[i], unturned.beauty[i]);
                (0..3)
                    .map(|c| (a[c] - b[c]).abs() as f64 / (b[c].abs() as f64).max(1e-3))
                    .fold(0.0, f64::max)
            })
            .collect();
        d.sort_by(f64::total_cmp);
        (d[d.len() / 2], d[d.len() * 99 / 100], d.len())
    };
    let (median, p99, n) = diff(90.0);
    eprintln!("turned with the eye: median {median:.1e}, p99 {p99:.1e} over {n} pixels");
    // Measured: median 0 (most pixels bit for bit), p99 7.2e-5, two
    // pixels at 1.3e-3. f32 rounding of the turned geometry and
    // directions (1e-7) moves lookups and can flip a shadow ray that
    // grazes the sphere; a silhouette pixel whose coverage flips may
    // differ wholly (1% of pixels allowed past 1e-3).
    assert!(median < 1e-5, "median {median:.1e}");
    assert!(p99 < 1e-3, "p99 {p99:.1e}");
    let (median_wrong, _, _) = diff(-90.0);
    eprintln!("turned against the eye: median {median_wrong:.1e}");
    assert!(
        median_wrong > 1e-2,
        "the wrong sense passes: {median_wrong:.1e}"
    );
    // The f64 reference turns the map too (`EnvLight::turn`, for
    // `--error-vs` and the error view): a turned frame, unshadowed, holds
    // its twin as an unturned one does (every_glossy_method_matches_its_twin
    // allows 5e-5 for prefiltered), at an angle that is no quarter turn.
    // Measured: worst 8.4e-7; against an unturned reference it fails.
    let deg = 37.0;
    let s = RenderSettings {
        shadows: closedlight::render::Shadows::Off,
        ..settings(deg)
    };
    let frame = render_with(&front, Some(&env), &s);
    let light = EnvLight {
        env: &env,
        diffuse: s.env_method,
        glossy: s.env_phong_method,
        turn: closedlight::env::rotation::rotation_cos_sin(deg),
    };
    let (worst, p99, median, count) =
        compare(&frame, &|i| oracle(&frame, i, &front, None, Some(light)));
    eprintln!(
        "turned by {deg} against its twin: worst {worst:.1e} p99 {p99:.1e} median {median:.1e} over {count}"
    );
    assert!(count > 1000 && worst < 5e-5, "worst {worst:.1e}");
    let unturned_light = EnvLight {
        turn: closedlight::env::rotation::UNTURNED,
        ..light
    };
    let (wrong, _, _, _) = compare(&frame, &|i| {
        oracle(&frame, i, &front, None, Some(unturned_light))
    });
    assert!(wrong > 1e-2, "an unturned reference passes: {wrong:.1e}");
}

/// On llvmpipe `env-phong-blocks` above K = 16 passes the driver's 65535
/// loop iterations an invocation and its frame is silently wrong (docs/math.md
/// section 14.3): the renderer refuses it with that reason, renders K =
/// 16, and on another driver renders both.
#[test]
fn blocks_past_llvmpipes_loop_limit_are_refused_there() {
    let scene = scene("perspective");
    let env = Environment::from_cubemap(Cubemap::uniform(32, [0.5; 3]), "grey");
    let mut guard = gpu_common::renderer()
        .lock()
        .unwrap_or_else(|e| e.into_inner());
    let (gpu, r) = &mut *guard;
    let llvmpipe = gpu.device_name.starts_with("llvmpipe");
    let small = RenderSettings {
        width: 8,
        height: 8,
        ..settings(None, EnvPhongMethod::Blocks(32))
    };
    match r.render(&scene, Some(&env), &small) {
        Err(e) if llvmpipe => {
            let e = e.to_string();
            assert!(e.contains("65535") && e.contains("section 14.3"), "{e}");
        }
        Ok(_) if !llvmpipe => {}
        other => panic!("{}: {:?}", gpu.device_name, other.map(|_| ())),
    }
    let at_limit = RenderSettings {
        env_phong_method: Some(EnvPhongMethod::Blocks(16)),
        ..small
    };
    r.render(&scene, Some(&env), &at_limit).unwrap();
    let msgs = gpu.validation_messages();
    assert!(msgs.is_empty(), "validation layer: {msgs:#?}");
}

#[test]
fn a_white_furnace_reflects_the_map() {
    let scene = scene("perspective");
    let radiance = 0.5;
    let env = Environment::from_cubemap(Cubemap::uniform(16, [radiance; 3]), "white");
    let intensity = scene.environment.as_ref().unwrap().intensity;
    let mut report = Vec::new();
    for m in [
        EnvPhongMethod::Prefiltered(16),
        EnvPhongMethod::Blocks(4),
        EnvPhongMethod::Sh(4),
        EnvPhongMethod::Mc(64),
    ] {
        let frame = render_with(&scene, Some(&env), &settings(None, m));
        let mut worst: f64 = 0.0;
        let mut count = 0;
        for i in 0..frame.beauty.len() {
            let spec = frame.specular[i];
            // The spheres (no albedo on the mirror; the others' diffuse
            // term is 0 with the diffuse environment off), s >= 64.
            if frame.position[i][3] != 1.0 || spec[3] < 64.0 || frame.normal[i][1] < -0.2 {
                continue;
            }
            // R well above the horizon: n.R = n.V > 0.5 keeps the lobe of
            // s >= 64 (width 0.12 rad) off the horizon.
            let p = glam::DVec3::new(
                frame.position[i][0] as f64,
                frame.position[i][1] as f64,
                frame.position[i][2] as f64,
            );
            let n = glam::DVec3::new(
                frame.normal[i][0] as f64,
                frame.normal[i][1] as f64,
                frame.normal[i][2] as f64,
            );
            if scene.camera.to_eye(p).dot(n) < 0.5 {
                continue;
            }
            count += 1;
            for c in 0..3 {
                let want = spec[c] as f64 * intensity * radiance;
                worst = worst.max((frame.beauty[i][c] as f64 - want).abs() / want);
            }
        }
        assert!(count > 100, "{m}: {count} pixels");
        report.push(format!("{m}: worst {worst:.2e} over {count} pixels"));
        // Measured: 1e-7 for prefiltered, SH and Monte Carlo (every sample
        // reads L), 3.7e-4 for blocks (the polar rule's quadrature, 5e-4
        // of the lobe at most: src/shading/env_phong/tests.rs).
        assert!(worst < 1e-3, "{report:#?}");
    }
    eprintln!("{report:#?}");
}

/// `env-phong-mc:N` on the GPU: per pixel, (GPU estimate - reference) /
/// (the CPU estimator's standard error at the same N), over the covered
/// pixels: unbiased estimators of the same texel map give a mean near 0
/// and a spread near 1 (the GPU's random numbers are its own). Asserted:
/// |mean z| < 0.15, RMS z within [0.7, 1.3]. The map is random texels in
/// [0.5, 1.5] (on the bundled studio map a few texels are thousands of
/// times the rest: 64 samples of a lobe then mostly miss them, and the
/// z-scores' tails are not Gaussian).
#[test]
fn glossy_monte_carlo_matches_in_distribution() {
    let scene = scene("perspective");
    let mut rng = closedlight::rng::Rng::new(3);
    let texels = (0..6 * 16 * 16)
        .map(|_| {
            [
                0.5 + rng.uniform(),
                0.5 + rng.uniform(),
                0.5 + rng.uniform(),
            ]
        })
        .collect();
    let env = Environment::from_cubemap(Cubemap::from_texels(16, texels), "random");
    let intensity = scene.environment.as_ref().unwrap().intensity;
    let n_samples = 64;
    let frame = render_with(
        &scene,
        Some(&env),
        &settings(None, EnvPhongMethod::Mc(n_samples)),
    );
    let reference = env.prepare_lobe(EnvPhongMethod::Reference).unwrap();
    let long = env.prepare_lobe(EnvPhongMethod::Mc(4096)).unwrap();
    let v3 = |v: [f32; 4]| glam::DVec3::new(v[0] as f64, v[1] as f64, v[2] as f64);
    let mut zs = Vec::new();
    for i in (0..frame.beauty.len()).step_by(2) {
        if frame.position[i][3] != 1.0 {
            continue;
        }
        let (p, n, spec) = (
            v3(frame.position[i]),
            v3(frame.normal[i]),
            frame.specular[i],
        );
        let v = scene.camera.to_eye(p);
        let r = 2.0 * v.dot(n) * n - v;
        let s = spec[3] as f64;
        let k = spec[1] as f64 * (s.round() + 1.0) / (2.0 * std::f64::consts::PI)
            * intensity
            * frame.albedo[i][3] as f64;
        let want = reference.eval(n, r, s, 0).unwrap().rgb[1];
        // The N-sample estimator's standard deviation, from 4096 samples.
        let sd = long.eval(n, r, s, i as u64).unwrap().stderr.unwrap()[1]
            * (4096.0 / n_samples as f64).sqrt();
        // A lobe within one texel has no spread to compare with.
        if !(sd > 1e-6 * want && k > 0.0) {
            continue;
        }
        zs.push((frame.beauty[i][1] as f64 / k - want) / sd);
    }
    let mean: f64 = zs.iter().sum::<f64>() / zs.len() as f64;
    let rms = (zs.iter().map(|z| z * z).sum::<f64>() / zs.len() as f64).sqrt();
    eprintln!(
        "glossy mc: {} pixels, mean z {mean:.3}, rms z {rms:.3}",
        zs.len()
    );
    assert!(zs.len() > 300);
    assert!(
        mean.abs() < 0.15 && (0.7..1.3).contains(&rms),
        "mean {mean}, rms {rms}"
    );
}

/// An orthographic view: the shader's view direction (and so R) against
/// the oracle's `Camera::to_eye`, itself checked against the projection's
/// own rays (src/scene/camera.rs); and the same frame against an oracle
/// that takes the view direction toward the camera's position (the old
/// error), which this test must tell apart.
#[test]
fn orthographic_views_reflect_along_the_camera_axis() {
    let scene = scene("orthographic");
    let env = load_map(&scene);
    let m = EnvPhongMethod::Blocks(4);
    let frame = render_with(&scene, Some(&env), &settings(None, m));
    let light = EnvLight {
        env: &env,
        diffuse: None,
        glossy: Some(m),
        turn: closedlight::env::rotation::UNTURNED,
    };
    let (worst, p99, _, count) = compare(&frame, &|i| oracle(&frame, i, &scene, None, Some(light)));
    let mut toward_position = scene.clone();
    toward_position.camera.projection = closedlight::scene::Projection::Perspective {
        fov_y_degrees: 45.0,
    };
    let (wrong, _, _, _) = compare(&frame, &|i| {
        oracle(&frame, i, &toward_position, None, Some(light))
    });
    eprintln!(
        "orthographic: worst {worst:.2e} p99 {p99:.2e} over {count}; toward the position: worst {wrong:.2e}"
    );
    assert!(count >= 1000);
    // Measured 3.7e-6 (f32 against f64, blocks:4).
    assert!(worst < 1e-4, "{worst}");
    assert!(
        wrong > 0.1,
        "the old view direction is not told apart: {wrong}"
    );
}
