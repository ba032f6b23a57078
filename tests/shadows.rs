//! Shadows (docs/math.md section 12) leave the closed forms untouched where
//! nothing occludes a light, darken a floor under a sphere and not far from
//! it, and widen their penumbrae with the light's size. Every frame is
//! compared with the same frame rendered with shadows off (the unshadowed
//! closed form, itself pinned against the oracle elsewhere).

#![allow(clippy::needless_range_loop)] // in gpu_common: per-channel loops

mod gpu_common;

use closedlight::render::{Frame, RenderSettings};
use closedlight::scene::Scene;
use closedlight::shading::AreaMethod;
use std::path::Path;

fn frame(scene: &Scene, shadows: bool, size: (u32, u32)) -> Frame {
    gpu_common::render_with(
        scene,
        None,
        &RenderSettings {
            width: size.0,
            height: size.1,
            area_method: Some(AreaMethod::PhongExact),
            shadows,
            ..RenderSettings::default()
        },
    )
}

fn scene(text: &str) -> Scene {
    Scene::parse(text, Path::new("shadows.toml")).unwrap()
}

const CAMERA: &str = r#"
[camera]
kind = "perspective"
position = [0.0, 4.0, 6.0]
target = [0.0, 0.0, 0.0]
fov_y_degrees = 50.0
"#;

const FLOOR: &str = r#"
[[object]]
shape = "plane"
point = [0.0, 0.0, 0.0]
normal = [0.0, 1.0, 0.0]
size = 12.0
albedo = [0.7, 0.7, 0.7]
specular = [0.1, 0.1, 0.1]
shininess = 8.0
"#;

fn area_light(size: f64) -> String {
    format!(
        r#"
[[area_light]]
corner = [{c}, 3.0, {c}]
edge1 = [{size}, 0.0, 0.0]
edge2 = [0.0, 0.0, {size}]
radiance = [5.0, 5.0, 5.0]
"#,
        c = -size / 2.0
    )
}

const SPHERE: &str = r#"
[[object]]
shape = "sphere"
center = [0.0, 1.0, 0.0]
radius = 0.6
albedo = [0.8, 0.4, 0.3]
specular = [0.2, 0.2, 0.2]
shininess = 20.0
"#;

const PUNCTUAL: &str = r#"
[[point_light]]
position = [2.0, 2.0, 1.0]
intensity = [3.0, 3.0, 3.0]
[[spot_light]]
position = [-2.0, 3.0, 0.0]
direction = [0.5, -1.0, 0.0]
intensity = [10.0, 10.0, 10.0]
inner_cone_degrees = 10.0
outer_cone_degrees = 35.0
"#;

#[test]
fn without_an_occluder_shadows_change_nothing() {
    // A floor alone (a plane cannot shadow itself) and a sphere alone (a
    // convex body's self-occlusion is the closed form's horizon clip), under
    // a rectangle, a point and a spot light: bit for bit the same frame.
    for (what, objects) in [("floor", FLOOR), ("sphere", SPHERE)] {
        let s = scene(&format!("{CAMERA}{objects}{}{PUNCTUAL}", area_light(1.0)));
        let on = frame(&s, true, (96, 72));
        let off = frame(&s, false, (96, 72));
        let lit = off.beauty.iter().filter(|p| p[0] > 1e-3).count();
        assert!(lit > 100, "{what}: only {lit} lit pixels");
        let differ = on
            .beauty
            .iter()
            .zip(&off.beauty)
            .filter(|(a, b)| a != b)
            .count();
        assert_eq!(differ, 0, "{what}: {differ} pixels changed");
    }
}

/// Ratio shadowed / unshadowed of the floor's red channel at floor points
/// `(x, 0, 0)`, `x` in bins of width 0.25 from 0 to 4 (NaN where no pixel).
fn floor_profile(on: &Frame, off: &Frame) -> Vec<f64> {
    let mut sum = [0.0; 16];
    let mut count = [0.0; 16];
    for i in 0..on.beauty.len() {
        let p = on.position[i];
        if p[3] != 1.0 || p[1].abs() > 1e-3 || p[2].abs() > 0.15 || p[0] < 0.0 {
            continue;
        }
        let bin = (p[0] / 0.25) as usize;
        if bin < 16 && off.beauty[i][0] > 0.0 {
            sum[bin] += (on.beauty[i][0] / off.beauty[i][0]) as f64;
            count[bin] += 1.0;
        }
    }
    sum.iter().zip(&count).map(|(s, c)| s / c).collect()
}

#[test]
fn a_sphere_darkens_the_floor_beneath_it_and_not_far_from_it() {
    let s = scene(&format!("{CAMERA}{FLOOR}{SPHERE}{}", area_light(1.0)));
    let (on, off) = (frame(&s, true, (160, 120)), frame(&s, false, (160, 120)));
    let profile = floor_profile(&on, &off);
    eprintln!("shadowed/unshadowed along the floor: {profile:.3?}");
    // Beneath the sphere (x < 0.25): the light's centre and most of the
    // light are hidden; far out (x > 3): nothing is between floor and light.
    assert!(profile[0] < 0.2, "beneath: {:.3}", profile[0]);
    for (bin, r) in profile.iter().enumerate().skip(13) {
        assert!((r - 1.0).abs() < 1e-6, "x = {}: {r}", bin as f64 * 0.25);
    }
    // Monotone recovery outward (up to the filter's noise).
    for w in profile.windows(2) {
        assert!(w[1] >= w[0] - 0.05, "{profile:?}");
    }
}

#[test]
fn the_penumbra_widens_with_the_light() {
    // The width of the floor band where the ratio is between 0.1 and 0.9.
    let width = |size: f64| {
        let s = scene(&format!("{CAMERA}{FLOOR}{SPHERE}{}", area_light(size)));
        let profile = floor_profile(&frame(&s, true, (160, 120)), &frame(&s, false, (160, 120)));
        let band = profile.iter().filter(|r| (0.1..0.9).contains(*r)).count();
        (band as f64 * 0.25, profile)
    };
    let (small, ps) = width(0.3);
    let (large, pl) = width(2.0);
    eprintln!("penumbra band: {small} (light 0.3), {large} (light 2.0)");
    assert!(
        large >= small + 0.5,
        "penumbra {small} (light 0.3) vs {large} (light 2.0): {ps:?} {pl:?}"
    );
}
