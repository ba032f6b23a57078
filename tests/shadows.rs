//! Shadows (docs/math.md section 12) leave the closed forms untouched where
//! nothing occludes a light, darken a floor under a sphere and not far from
//! it, and widen their penumbrae with the light's size; the GPU's
//! visibility matches its Rust twin on the read-back shadow cubes. Every frame is
//! compared with the same frame rendered with shadows off (the unshadowed
//! closed form, itself pinned against the oracle elsewhere).

#![allow(clippy::needless_range_loop)] // in gpu_common: per-channel loops

mod gpu_common;

use closedlight::render::{Frame, RenderSettings};
use closedlight::scene::Scene;
use closedlight::technique::AreaMethod;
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

#[test]
fn the_gpu_visibility_matches_its_twin() {
    // One rectangle light, a diffuse sphere over a diffuse floor: the ratio
    // shadowed / unshadowed of a pixel is its visibility. The twin
    // (src/render/shadow.rs) reads the same cubes, read back, at the
    // read-back G-buffer's position and normal.
    let lambertian =
        |t: &str| t.replace("specular = [0.2, 0.2, 0.2]", "specular = [0.0, 0.0, 0.0]");
    let s = scene(&lambertian(&format!(
        "{CAMERA}{FLOOR}{SPHERE}{}",
        area_light(1.5)
    )));
    let settings = |shadows| RenderSettings {
        width: 96,
        height: 72,
        area_method: Some(AreaMethod::LambertExact),
        shadows,
        ..RenderSettings::default()
    };
    let (on, cubes) = gpu_common::render_with_shadow_cubes(&s, None, &settings(true));
    let off = gpu_common::render_with(&s, None, &settings(false));
    let cubes = cubes.expect("one light casts shadows");
    let l = &s.lights[0];
    let (centre, width) = (
        l.corner() + 0.5 * (l.edge1() + l.edge2()),
        l.edge1().cross(l.edge2()).length().sqrt(),
    );
    let mut diffs = Vec::new();
    for i in 0..on.beauty.len() {
        let (p, n) = (on.position[i], on.normal[i]);
        if p[3] != 1.0 || off.beauty[i][0] < 1e-4 {
            continue;
        }
        let d = |v: [f32; 4]| glam::DVec3::new(v[0] as f64, v[1] as f64, v[2] as f64);
        let (x, y) = ((i % 96) as u32, (i / 96) as u32);
        let twin = closedlight::render::shadow::light_visibility(
            &cubes,
            0,
            centre,
            width,
            d(p),
            d(n),
            closedlight::render::shadow::shadow_angle(x, y),
        );
        let gpu = (on.beauty[i][0] / off.beauty[i][0]) as f64;
        diffs.push((gpu - twin).abs());
    }
    diffs.sort_by(|a, b| a.total_cmp(b));
    let n = diffs.len();
    let (median, p95, worst) = (diffs[n / 2], diffs[n * 95 / 100], diffs[n - 1]);
    eprintln!(
        "visibility vs twin over {n} pixels: median {median:.1e}, p95 {p95:.1e}, worst {worst:.2}"
    );
    // Measured: median 0, p95 6e-8, worst 0.02. f32 against f64 can move
    // a tap across a texel edge (one of 49 PCF taps is 0.02): pixels agree
    // to rounding but for a few taps; up to 4 taps (0.082) are allowed.
    assert!(n > 2000, "{n} pixels");
    assert!(median < 1e-6, "median {median:.2e}");
    assert!(p95 < 1e-4, "p95 {p95:.2e}");
    assert!(worst < 0.09, "worst {worst:.2}");
}
