//! Textured rectangle lights on lavapipe, validation on: every GPU textured
//! method (docs/math.md section 17) against its f64 twin at every covered
//! pixel of a frame with a textured and an untextured light; the scene
//! file's `texture`; and a frame without textured lights leaving the
//! textured code out.

#![allow(clippy::needless_range_loop)] // per-channel loops over parallel arrays

mod gpu_common;

use closedlight::render::{Readback, RenderSettings, Shadows};
use closedlight::scene::Scene;
use closedlight::shading::light_texture::LightTexture;
use closedlight::technique::textured::gpu_methods_at;
use closedlight::technique::{AreaMethod, TexturedMethod};
use gpu_common::{compare, render_with};
use std::path::Path;
use std::sync::Arc;

const SCENE: &str = r#"
[camera]
kind = "perspective"
position = [0.3, 1.2, 3.6]
target = [0.0, -0.1, 0.0]
fov_y_degrees = 45.0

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
corner = [-0.9, 1.5, -0.6]
edge1 = [1.8, 0.0, 0.0]
edge2 = [0.0, 0.3, 1.2]
radiance = [4.0, 4.0, 4.0]
texture = "TEX"

[[area_light]]
corner = [1.3, 0.2, 1.2]
edge1 = [0.0, 0.0, -0.8]
edge2 = [0.0, 0.7, 0.0]
radiance = [2.0, 3.0, 4.0]
"#;

fn scene() -> Scene {
    let tex = Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/textures/stained_glass.png");
    Scene::parse(
        &SCENE.replace("TEX", &tex.display().to_string()),
        Path::new("test.toml"),
    )
    .unwrap()
}

fn settings(textured: Option<TexturedMethod>) -> RenderSettings {
    RenderSettings {
        width: 64,
        height: 48,
        area_method: Some(AreaMethod::PhongExact),
        textured_method: textured,
        shadows: Shadows::Off,
        readback: Readback::ALL,
        ..Default::default()
    }
}

#[test]
fn every_textured_method_matches_its_twin() {
    // f32 shader vs the f64 twin on the same G-buffer inputs, both lights
    // (the untextured one by phong-exact), errors relative to the pixel
    // plus 1e-3 of the image's peak. Measured on this scene: worst 8.6e-5
    // (phong-textured-blocks:16), p99 3.3e-5, median 4.5e-7 for the
    // blocks and DCT methods; phong-textured-ltc worst 4.4e-4, p99 1.3e-4,
    // median 3.1e-6, the LTC table's f32 lookup as for phong-ltc
    // (gpu_render.rs). Limits about twice those.
    let scene = scene();
    assert!(
        scene.lights[0].texture().is_some(),
        "the scene file's texture"
    );
    let mut report = Vec::new();
    let mut covered = Vec::new();
    for k in [1, 4, 16] {
        for m in gpu_methods_at(k) {
            if k != 4 && m.param().is_none() {
                continue;
            }
            covered.push(m.technique().name());
            let frame = render_with(&scene, None, &settings(Some(m)));
            let (worst, p99, median, count) = compare(&frame, &|i| {
                closedlight::reference::image::reference_radiance_textured(
                    &frame,
                    i,
                    &scene,
                    Some(AreaMethod::PhongExact),
                    Some(m),
                    None,
                )
            });
            assert!(count >= 1000, "{count} covered pixels");
            report.push(format!(
                "{m}: worst {worst:.2e} p99 {p99:.2e} median {median:.2e}"
            ));
            let (worst_max, p99_max, median_max) = match m {
                TexturedMethod::PhongLtc => (1e-3, 3e-4, 1e-5),
                _ => (2e-4, 1e-4, 1e-6),
            };
            assert!(
                worst <= worst_max && p99 <= p99_max && median <= median_max,
                "{m} over its limits: {report:#?}"
            );
        }
    }
    eprintln!("{report:#?}");
    for e in closedlight::methods::TEXTURED_METHODS
        .iter()
        .filter(|e| e.gpu.is_some() && e.cpu)
    {
        assert!(covered.contains(&e.name), "{} has no case", e.name);
    }
}

#[test]
fn the_texture_shows_and_its_mean_is_not_the_answer() {
    // Independent of the twins: a texture's pattern must reach the image.
    // The same light with its texture replaced by the constant of the same
    // mean radiance differs visibly (phong-textured-blocks:16), and the
    // constant one equals the untextured light of that radiance (to f32).
    let mut scene = scene();
    let tex = scene.lights[0].texture().unwrap().clone();
    let m = Some(TexturedMethod::PhongBlocks(16));
    let textured = render_with(&scene, None, &settings(m));
    let flat = LightTexture::new("flat", 1, 1, vec![tex.mean]).unwrap();
    scene.lights[0] = scene.lights[0]
        .clone()
        .with_texture(Arc::new(flat))
        .unwrap();
    let constant = render_with(&scene, None, &settings(m));
    let l = &scene.lights[0];
    let plain = closedlight::shading::Emitter::new(
        l.corner(),
        l.edge1(),
        l.edge2(),
        std::array::from_fn(|c| l.radiance().unwrap()[c] * tex.mean[c]),
    )
    .unwrap();
    let mut untextured = scene.clone();
    untextured.lights[0] = plain;
    let reference = render_with(&untextured, None, &settings(m));
    let mut diff: f64 = 0.0;
    let mut same: f64 = 0.0;
    for i in 0..textured.beauty.len() {
        for c in 0..3 {
            let (a, b, r) = (
                textured.beauty[i][c] as f64,
                constant.beauty[i][c] as f64,
                reference.beauty[i][c] as f64,
            );
            diff = diff.max((a - b).abs() / (b.abs() + 1e-3));
            same = same.max((b - r).abs() / (r.abs() + 1e-3));
        }
    }
    eprintln!("textured vs its mean: {diff:.3e}; constant texture vs untextured: {same:.3e}");
    assert!(diff > 0.05, "the texture made no difference: {diff}");
    assert!(same < 1e-4, "{same}");
}

#[test]
fn textured_lights_off_leaves_them_dark_and_the_code_out() {
    // --textured-method none: the textured light contributes nothing, the
    // untextured one as before; a scene without textured lights compiles
    // no textured method whatever is asked.
    let scene = scene();
    let off = render_with(&scene, None, &settings(None));
    let mut only_plain = scene.clone();
    only_plain.lights.remove(0);
    let plain = render_with(
        &only_plain,
        None,
        &settings(Some(TexturedMethod::LambertLtc)),
    );
    let mut worst: f64 = 0.0;
    for i in 0..off.beauty.len() {
        for c in 0..3 {
            let (a, b) = (off.beauty[i][c] as f64, plain.beauty[i][c] as f64);
            worst = worst.max((a - b).abs() / (b.abs() + 1e-3));
        }
    }
    assert!(worst < 1e-6, "{worst}");
    let v = closedlight::render::Variant::for_frame(
        &only_plain,
        None,
        &settings(Some(TexturedMethod::LambertLtc)),
    )
    .unwrap();
    assert_eq!(v.textured, closedlight::methods::NONE_ID);
}
