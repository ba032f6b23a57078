//! Scenes meant to be lit are lit. Agreement with the oracle cannot catch a
//! light that faces away (both agree on zero), so every built-in scene is
//! rendered and judged as a user would judge it: most covered pixels
//! receive light, and the tonemapped image is neither black nor blown out.
//! The built-in scenes: the demo with and without its map, and the model
//! shortcut on the bundled glTF model without a map and with each bundled
//! map.

#![allow(clippy::needless_range_loop)] // in gpu_common: per-channel loops

mod gpu_common;
mod map_cache;

use closedlight::env::{EnvSource, Environment};
use closedlight::render::Frame;
use closedlight::scene::Scene;
use closedlight::scene::demo::bundled_maps;
use closedlight::technique::AreaMethod;
use closedlight::technique::EnvMethod;
use glam::DVec3;
use std::path::Path;

/// (fraction of covered pixels with linear luminance above 1e-2, mean
/// tonemapped luminance of covered pixels in [0, 1], covered pixels).
fn lit_stats(frame: &Frame) -> (f64, f64, usize) {
    let covered: Vec<usize> = (0..frame.beauty.len())
        .filter(|&i| frame.position[i][3] == 1.0)
        .collect();
    let luminance = |c: [f32; 3]| 0.2126 * c[0] + 0.7152 * c[1] + 0.0722 * c[2];
    let lit = covered
        .iter()
        .filter(|&&i| {
            let b = frame.beauty[i];
            luminance([b[0], b[1], b[2]]) > 1e-2
        })
        .count();
    let ldr: f64 = covered
        .iter()
        .map(|&i| {
            let p = frame.ldr[i];
            luminance([p[0] as f32, p[1] as f32, p[2] as f32]) as f64 / 255.0
        })
        .sum();
    let n = covered.len().max(1);
    (lit as f64 / n as f64, ldr / n as f64, covered.len())
}

/// Every rectangle light faces the centre of the scene's geometry.
fn lights_face_the_scene(scene: &Scene, what: &str) {
    let (mut sum, mut count) = (DVec3::ZERO, 0.0);
    for o in &scene.objects {
        for v in &o.mesh.vertices {
            sum += DVec3::new(v[0] as f64, v[1] as f64, v[2] as f64);
            count += 1.0;
        }
    }
    let centre = sum / count;
    for (i, l) in scene.lights.iter().enumerate() {
        let light_centre = l.corner() + 0.5 * (l.edge1() + l.edge2());
        let facing = l.edge1().cross(l.edge2()).dot(centre - light_centre);
        assert!(facing > 0.0, "{what}: light {i} faces away from the scene");
    }
}

fn check(scene: &Scene, env: Option<&Environment>, env_method: Option<EnvMethod>, what: &str) {
    lights_face_the_scene(scene, what);
    let frame = gpu_common::render(
        scene,
        env,
        Some(AreaMethod::PhongExact),
        env_method,
        (96, 96),
    );
    let (lit, mean, covered) = lit_stats(&frame);
    eprintln!(
        "{what}: {lit:.3} of {covered} covered pixels lit, mean tonemapped luminance {mean:.3}"
    );
    assert!(
        covered > 96 * 96 / 4,
        "{what}: only {covered} pixels covered"
    );
    // Measured: the demo without its map 0.74 lit (the far floor is out of
    // the one light's reach), the model 0.90, both with a map 1.00; means
    // 0.30..0.68. A light facing away gives 0 lit; below 0.6 lit or a mean
    // outside 0.05..0.9 a user sees a mostly black or washed-out picture.
    assert!(
        lit > 0.6,
        "{what}: only {lit:.3} of the covered pixels are lit"
    );
    assert!(
        (0.05..0.9).contains(&mean),
        "{what}: mean tonemapped luminance {mean:.3}"
    );
}

fn load(source: &EnvSource) -> Environment {
    Environment::load(source, 16, Some(map_cache::cache()), &mut |_, _, _| {}).unwrap()
}

#[test]
fn the_demo_is_lit_with_and_without_its_map() {
    let scene = closedlight::scene::demo::scene().unwrap();
    let env = load(&scene.environment.as_ref().unwrap().source);
    check(&scene, None, None, "demo without map");
    check(
        &scene,
        Some(&env),
        Some(EnvMethod::Sh(2)),
        "demo with its map",
    );
}

#[test]
fn the_model_shortcut_is_lit_without_a_map_and_with_each_bundled_map() {
    let model = Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/models/suzanne.glb");
    let scene = Scene::from_model(&model, None).unwrap();
    check(&scene, None, None, "suzanne without a map");
    for map in bundled_maps() {
        let scene = Scene::from_model(&model, Some(&map)).unwrap();
        let env = load(&EnvSource::Equirect(map.clone()));
        check(
            &scene,
            Some(&env),
            Some(EnvMethod::Sh(2)),
            &format!("suzanne with {}", map.display()),
        );
    }
}
