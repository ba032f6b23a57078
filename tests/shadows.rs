//! Shadows (docs/math.md section 12), PCSS and ray-traced, leave the
//! closed forms untouched where nothing occludes a light, darken a floor
//! under a sphere and not far from it, and widen their penumbrae with the
//! light's size; the GPU's visibility matches its Rust twin (PCSS: on the
//! read-back shadow cubes; rt: the same samples through the f64 BVH), and
//! rt:256 converges on the exact shadowed reference. Every frame is
//! compared with the same frame rendered with shadows off (the unshadowed
//! closed form, itself pinned against the oracle elsewhere).

#![allow(clippy::needless_range_loop)] // in gpu_common: per-channel loops

mod gpu_common;

use closedlight::bvh::Bvh;
use closedlight::reference::image::reference_image;
use closedlight::reference::visibility::{Occlusion, Samples};
use closedlight::render::{Denoise, Frame, RenderSettings, Shadows};
use closedlight::scene::Scene;
use closedlight::technique::AreaMethod;
use std::path::Path;

fn frame(scene: &Scene, shadows: Shadows, size: (u32, u32)) -> Frame {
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
    // convex body's self-occlusion is the closed form's horizon clip; its
    // smooth-shaded terminator included), under a rectangle, a point and a
    // spot light: bit for bit the same frame, with PCSS and ray-traced.
    for shadows in [Shadows::Pcss, Shadows::Rt(16)] {
        for (what, objects) in [("floor", FLOOR), ("sphere", SPHERE)] {
            let s = scene(&format!("{CAMERA}{objects}{}{PUNCTUAL}", area_light(1.0)));
            let on = frame(&s, shadows, (96, 72));
            let off = frame(&s, Shadows::Off, (96, 72));
            let lit = off.beauty.iter().filter(|p| p[0] > 1e-3).count();
            assert!(lit > 100, "{what}: only {lit} lit pixels");
            let differ = on
                .beauty
                .iter()
                .zip(&off.beauty)
                .filter(|(a, b)| a != b)
                .count();
            assert_eq!(differ, 0, "{shadows} {what}: {differ} pixels changed");
        }
    }
}

/// Lights flush with the surfaces around them (`assets/scenes/flush.toml`
/// without its sphere: a ceiling panel 1e-5 below the ceiling, a floor
/// strip, a wall light and a textured window 1e-5 off the wall and floor,
/// nothing between them and any surface): rt keeps every pixel's closed
/// form bit for bit, a ratio of exactly 1, with the ratio's filter on and
/// off. The camera sees the back wall's diagonal, an edge its two
/// triangles share, through pixel centres, where llvmpipe's depth puts
/// positions up to 8.4e-5 of their distance behind the wall: with
/// offset_ray's lift alone (3e-5 there) those pixels were fully shadowed,
/// and the filter spread them into a dark line six pixels wide. A ray lifted
/// by DEPTH_SLACK and not aimed again from its origin would pass through
/// the ceiling at the panel instead (2297 of the 4096 pixels darkened).
#[test]
fn lights_flush_with_surfaces_keep_their_closed_forms_where_nothing_occludes() {
    let mut s = Scene::load(Path::new("assets/scenes/flush.toml")).unwrap();
    s.objects.retain(|o| !o.name.ends_with("(sphere)"));
    assert_eq!(s.objects.len(), 3, "the floor, the ceiling and the wall");
    let size = (64, 64);
    let settings = |shadows, denoise| RenderSettings {
        width: size.0,
        height: size.1,
        area_method: Some(AreaMethod::PhongExact),
        shadows,
        denoise,
        ..RenderSettings::default()
    };
    let off = gpu_common::render_with(&s, None, &settings(Shadows::Off, Denoise::Off));
    let lit = off.beauty.iter().filter(|p| p[0] > 1e-3).count();
    assert!(lit > 3000, "only {lit} lit pixels");
    for denoise in [Denoise::Off, Denoise::ON] {
        let on = gpu_common::render_with(&s, None, &settings(Shadows::Rt(4), denoise));
        let differ: Vec<usize> = (0..on.beauty.len())
            .filter(|&i| on.beauty[i] != off.beauty[i])
            .collect();
        assert!(
            differ.is_empty(),
            "denoise {denoise:?}: {} pixels changed, first {:?}",
            differ.len(),
            differ.first().map(|&i| (i % 64, i / 64))
        );
    }
}

/// The same lights under a shelf (an opaque plane across the room 0.3
/// above the eye, below the ceiling panel that lies 1e-5 under the
/// ceiling and touches the wall): every pixel the camera sees is below
/// the shelf, so the panel's ratio is exactly 0 there and the other
/// lights' (below the shelf) exactly 1, and the frame is bit for bit the
/// unshadowed frame without the panel (adding its exact 0 changes no
/// sum). A pixel whose panel samples all carried no weight would keep
/// the panel's closed form (the estimator's fallback) and differ.
#[test]
fn a_flush_light_behind_an_occluder_is_exactly_zero() {
    let mut s = Scene::load(Path::new("assets/scenes/flush.toml")).unwrap();
    s.objects.retain(|o| !o.name.ends_with("(sphere)"));
    let shelf = scene(&format!(
        r#"{CAMERA}
[[object]]
shape = "plane"
point = [0.0, 1.5, 0.0]
normal = [0.0, -1.0, 0.0]
size = 6.0
albedo = [0.5, 0.5, 0.5]
"#
    ));
    s.objects.extend(shelf.objects);
    let panel = s.lights[0].clone();
    assert!(
        panel.corner().y > 2.39 && panel.normal().y < -0.99,
        "the ceiling panel"
    );
    let size = (64, 64);
    let settings = |shadows| RenderSettings {
        width: size.0,
        height: size.1,
        area_method: Some(AreaMethod::PhongExact),
        shadows,
        ..RenderSettings::default()
    };
    let on = gpu_common::render_with(&s, None, &settings(Shadows::Rt(4)));
    let unshadowed = gpu_common::render_with(&s, None, &settings(Shadows::Off));
    s.lights.remove(0);
    let without = gpu_common::render_with(&s, None, &settings(Shadows::Off));
    // The panel lights what the shelf hides from it: the frame is changed.
    let blocked = (0..on.beauty.len())
        .filter(|&i| unshadowed.beauty[i][0] > without.beauty[i][0] * (1.0 + 1e-3))
        .count();
    eprintln!("{blocked} of 4096 pixels lit by the panel unshadowed");
    assert!(blocked > 2000, "only {blocked} pixels lit by the panel");
    let differ: Vec<usize> = (0..on.beauty.len())
        .filter(|&i| on.beauty[i] != without.beauty[i])
        .collect();
    assert!(
        differ.is_empty(),
        "{} pixels differ, first {:?}",
        differ.len(),
        differ.first().map(|&i| (i % 64, i / 64))
    );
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
    let off = frame(&s, Shadows::Off, (160, 120));
    for shadows in [Shadows::Pcss, Shadows::Rt(16)] {
        let on = frame(&s, shadows, (160, 120));
        let profile = floor_profile(&on, &off);
        eprintln!("{shadows}: shadowed/unshadowed along the floor: {profile:.3?}");
        // Beneath the sphere (x < 0.25): the light's centre and most of the
        // light are hidden; far out (x > 3): nothing is between floor and light.
        assert!(profile[0] < 0.2, "{shadows} beneath: {:.3}", profile[0]);
        for (bin, r) in profile.iter().enumerate().skip(13) {
            assert!(
                (r - 1.0).abs() < 1e-6,
                "{shadows} x = {}: {r}",
                bin as f64 * 0.25
            );
        }
        // Monotone recovery outward (up to the filter's or the samples' noise).
        for w in profile.windows(2) {
            assert!(w[1] >= w[0] - 0.05, "{shadows}: {profile:?}");
        }
    }
}

#[test]
fn the_penumbra_widens_with_the_light() {
    // The width of the floor band where the ratio is between 0.1 and 0.9.
    let width = |size: f64| {
        let s = scene(&format!("{CAMERA}{FLOOR}{SPHERE}{}", area_light(size)));
        let profile = floor_profile(
            &frame(&s, Shadows::Pcss, (160, 120)),
            &frame(&s, Shadows::Off, (160, 120)),
        );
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
    let (on, cubes) = gpu_common::render_with_shadow_cubes(&s, None, &settings(Shadows::Pcss));
    let off = gpu_common::render_with(&s, None, &settings(Shadows::Off));
    let cubes = cubes.expect("one light casts shadows");
    let l = &s.lights[0];
    let centre = l.corner() + 0.5 * (l.edge1() + l.edge2());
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
            l.edge1(),
            l.edge2(),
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

/// The floor, the sphere and a rectangle light, Lambertian: the ratio
/// shadowed / unshadowed of a pixel is its visibility `V_E`.
fn lambertian_scene(light: f64) -> Scene {
    let lambertian =
        |t: &str| t.replace("specular = [0.2, 0.2, 0.2]", "specular = [0.0, 0.0, 0.0]");
    scene(&lambertian(&format!(
        "{CAMERA}{FLOOR}{SPHERE}{}",
        area_light(light)
    )))
}

/// The exact shadowed reference of `frame`'s G-buffer under `s`'s lights,
/// `lambert-exact` (docs/math.md section 12.2).
fn exact_lambert(frame: &Frame, s: &Scene) -> Vec<[f64; 3]> {
    let bvh = Bvh::from_scene(s).unwrap();
    reference_image(
        frame,
        s,
        Some(AreaMethod::LambertExact),
        None,
        Some(Occlusion {
            bvh: &bvh,
            env: None,
            samples: Samples::Reference,
            turn: closedlight::env::rotation::UNTURNED,
        }),
        None,
    )
}

/// The report's per-pixel error (`max_c |x - r| / (|r| + 1e-3 peak)`,
/// docs/math.md section 10) of `frame` against `reference` over covered
/// pixels, ascending.
fn sorted_errors(frame: &Frame, reference: &[[f64; 3]]) -> Vec<f64> {
    let (per_pixel, _) = closedlight::reference::image::frame_error(frame, reference, "twin");
    let mut errs: Vec<f64> = per_pixel.into_iter().flatten().collect();
    errs.sort_by(|a, b| a.total_cmp(b));
    errs
}

fn rt_frame(s: &Scene, shadows: Shadows, area: AreaMethod, size: (u32, u32)) -> Frame {
    gpu_common::render_with(
        s,
        None,
        &RenderSettings {
            width: size.0,
            height: size.1,
            area_method: Some(area),
            shadows,
            ..RenderSettings::default()
        },
    )
}

/// The ray-traced visibility, per pixel, equals its twin's: the same R2
/// samples, shifts and ratio estimator in f64 through the f64 BVH, at the
/// read-back positions and normals. Phong, so both ratios are compared
/// (the image mixes them).
#[test]
fn the_ray_traced_visibility_matches_its_twin() {
    let s = scene(&format!(
        "{CAMERA}{FLOOR}{SPHERE}{}{PUNCTUAL}",
        area_light(1.5)
    ));
    let (w, h) = (96, 72);
    let on = rt_frame(&s, Shadows::Rt(8), AreaMethod::PhongExact, (w, h));
    let bvh = Bvh::from_scene(&s).unwrap();
    let twin = Occlusion {
        bvh: &bvh,
        env: None,
        samples: Samples::Twin {
            count: 8,
            width: w,
            seed: RenderSettings::default().seed,
        },
        turn: closedlight::env::rotation::UNTURNED,
    };
    let exact = reference_image(
        &on,
        &s,
        Some(AreaMethod::PhongExact),
        None,
        Some(twin),
        None,
    );
    let errs = sorted_errors(&on, &exact);
    let n = errs.len();
    let (median, p99) = (errs[n / 2], errs[n * 99 / 100]);
    let bad = errs.iter().filter(|&&e| e > 1e-3).count();
    eprintln!("rt:8 vs twin over {n} pixels: median {median:.1e}, p99 {p99:.1e}, {bad} above 1e-3");
    // Measured: median 1.5e-7, p99 1.2e-6, none above 1e-3. f32 against
    // f64 moves a sample point by ~1e-7 and can flip a ray that grazes a
    // silhouette (one of 8 samples is up to 1/8 of a pixel's light), so up
    // to 0.5% of pixels may differ; the rest agree to the closed form's
    // f32 rounding (1e-5 median, 2e-5 p99 allowed).
    assert!(n > 5000, "{n} pixels");
    assert!(median < 1e-5, "median {median:.1e}");
    assert!(p99 < 2e-5, "p99 {p99:.1e}");
    assert!(
        bad * 200 < n,
        "{bad} of {n} pixels differ by more than 1e-3"
    );
}

/// rt:256 is within 0.4% RMS in visibility (the shadowed pixel over the
/// unshadowed one, penumbra pixels included) of the exact shadowed
/// reference (a jittered 32 x 32 grid per light, independent of the GPU's
/// lattice, through the f64 BVH), each pixel within 0.04, and the error
/// falls with N. Measured RMS (worst): rt:4 0.033 (0.59), rt:16 0.013
/// (0.16), rt:64 0.0041 (0.054), rt:256 0.0016 (0.018); the reference's
/// own noise is about 0.003 in a penumbra pixel.
#[test]
fn rt_converges_on_the_exact_shadowed_reference() {
    let s = lambertian_scene(1.5);
    let size = (96, 72);
    let off = rt_frame(&s, Shadows::Off, AreaMethod::LambertExact, size);
    let exact = exact_lambert(&off, &s);
    let mut errs_by_n = Vec::new();
    for n in [4, 16, 64, 256] {
        let on = rt_frame(&s, Shadows::Rt(n), AreaMethod::LambertExact, size);
        let (mut sq, mut count, mut worst, mut penumbra) = (0.0, 0, 0.0f64, 0);
        for i in 0..on.beauty.len() {
            let unshadowed = off.beauty[i][0] as f64;
            if off.position[i][3] != 1.0 || unshadowed < 1e-4 {
                continue;
            }
            let (v_gpu, v_ref) = (
                on.beauty[i][0] as f64 / unshadowed,
                exact[i][0] / unshadowed,
            );
            sq += (v_gpu - v_ref).powi(2);
            count += 1;
            worst = worst.max((v_gpu - v_ref).abs());
            penumbra += (v_ref > 0.02 && v_ref < 0.98) as usize;
        }
        let rms = (sq / count as f64).sqrt();
        eprintln!(
            "rt:{n}: visibility RMS {rms:.4} worst {worst:.3} over {count} pixels ({penumbra} in penumbra)"
        );
        assert!(penumbra > 200, "{penumbra} penumbra pixels");
        errs_by_n.push((n, rms, worst));
    }
    let (_, rms, worst) = errs_by_n[3];
    assert!(rms < 0.004, "rt:256 visibility RMS {rms:.4}");
    assert!(worst < 0.04, "rt:256 worst {worst:.3}");
    // And it converges: rt:256 at most half rt:4's RMS.
    assert!(rms < 0.5 * errs_by_n[0].1, "{errs_by_n:?}");
}

/// Under a large opaque square between a floor and a small light, the
/// floor's umbra is exactly 0 with rt (no light leaks), with PCSS not
/// necessarily; outside the occluder's shadow the floor keeps its closed
/// form bit for bit.
#[test]
fn an_occluded_pixel_is_exactly_zero() {
    let s = scene(&format!(
        r#"{CAMERA}{FLOOR}
[[object]]
shape = "plane"
point = [0.0, 1.5, 0.0]
normal = [0.0, 1.0, 0.0]
size = 2.0
albedo = [0.5, 0.5, 0.5]
{}"#,
        area_light(0.2)
    ));
    let off = rt_frame(&s, Shadows::Off, AreaMethod::PhongExact, (96, 72));
    let on = rt_frame(&s, Shadows::Rt(4), AreaMethod::PhongExact, (96, 72));
    let (mut umbra, mut open) = (0, 0);
    for i in 0..on.beauty.len() {
        let p = on.position[i];
        if p[3] != 1.0 || p[1].abs() > 1e-3 {
            continue;
        }
        // The square's umbra on the floor: |x|, |z| < 0.5 (the light, 0.2
        // wide at height 3, and the 2-wide square at 1.5 hide it there).
        if p[0].abs() < 0.5 && p[2].abs() < 0.5 {
            assert_eq!(on.beauty[i][..3], [0.0; 3], "umbra pixel {i} at {p:?}");
            umbra += 1;
        }
        if p[0].abs() > 3.5 || p[2].abs() > 3.5 {
            assert_eq!(on.beauty[i], off.beauty[i], "open floor pixel {i} at {p:?}");
            open += 1;
        }
    }
    assert!(
        umbra > 20 && open > 100,
        "{umbra} umbra, {open} open pixels"
    );
}

/// The sphere over the floor under the studio map alone (no light),
/// Lambertian floor and a glossy sphere: the environment's ray-traced
/// visibility (diffuse and glossy) equals its twin per pixel (the same
/// alias-table draws and lobe directions), the floor beneath the sphere
/// gets its contact shadow, and rt:256 converges on the exact reference
/// (2048 independent draws per pixel and term) in visibility, the
/// shadowed frame over the unshadowed one, so the environment method's
/// own error cancels.
#[test]
fn the_environment_is_shadowed_like_its_twin_and_converges() {
    use closedlight::env::importance::EnvSampler;
    use closedlight::reference::image::EnvLight;
    use closedlight::technique::{EnvMethod, EnvPhongMethod};
    let studio = closedlight::scene::demo::bundled_maps()[0]
        .display()
        .to_string();
    // The sphere just above the floor (a 0.02 gap): its contact shadow.
    let sphere = SPHERE.replace("center = [0.0, 1.0, 0.0]", "center = [0.0, 0.62, 0.0]");
    let s = scene(&format!(
        "{CAMERA}{FLOOR}{sphere}\n[environment]\npath = \"{studio}\"\nintensity = 1.0\ncube_size = 16\n"
    ));
    let env = s.environment.as_ref().unwrap().load(None).unwrap();
    let (w, h) = (64, 48);
    let settings = |shadows| RenderSettings {
        width: w,
        height: h,
        area_method: None,
        env_method: Some(EnvMethod::Dct(8)),
        env_phong_method: Some(EnvPhongMethod::Prefiltered(16)),
        shadows,
        ..RenderSettings::default()
    };
    let light = EnvLight {
        env: &env,
        diffuse: Some(EnvMethod::Dct(8)),
        glossy: Some(EnvPhongMethod::Prefiltered(16)),
        turn: closedlight::env::rotation::UNTURNED,
    };
    let bvh = Bvh::from_scene(&s).unwrap();
    let sampler = EnvSampler::new(&env.cube);
    let occlusion = |samples| Occlusion {
        bvh: &bvh,
        env: Some(&sampler),
        samples,
        turn: closedlight::env::rotation::UNTURNED,
    };
    let off = gpu_common::render_with(&s, Some(&env), &settings(Shadows::Off));
    // 1. The twin, at rt:8.
    let on = gpu_common::render_with(&s, Some(&env), &settings(Shadows::Rt(8)));
    let twin = reference_image(
        &on,
        &s,
        None,
        Some(light),
        Some(occlusion(Samples::Twin {
            count: 8,
            width: w,
            seed: RenderSettings::default().seed,
        })),
        None,
    );
    let covered: Vec<usize> = (0..on.beauty.len())
        .filter(|&i| on.position[i][3] == 1.0)
        .collect();
    let peak = twin.iter().flatten().fold(0.0f64, |a, &b| a.max(b));
    let errs = sorted_errors(&on, &twin);
    let n = errs.len();
    let bad = errs.iter().filter(|&&e| e > 1e-3).count();
    eprintln!(
        "environment rt:8 vs twin over {n} pixels: median {:.1e}, p99 {:.1e}, {bad} above 1e-3",
        errs[n / 2],
        errs[n * 99 / 100]
    );
    // Measured: median 1.7e-7, p99 2.9e-7, none above 1e-3. The
    // environment methods' own f32 rounding is the oracle's 2e-4 at most;
    // a flipped grazing ray moves a pixel by up to 1/8 of a term.
    assert!(errs[n * 99 / 100] < 2e-4, "p99 {:.1e}", errs[n * 99 / 100]);
    assert!(
        bad * 100 < n,
        "{bad} of {n} pixels differ by more than 1e-3"
    );
    // 2. The contact shadow: the floor around the sphere's foot (within
    // 0.7 of it, where the sphere fills much of the sky) loses much of the
    // map's light, the floor far off keeps it.
    let (mut below, mut far) = (Vec::new(), Vec::new());
    for &i in &covered {
        let p = on.position[i];
        if p[1].abs() > 1e-3 {
            continue;
        }
        let ratio = on.beauty[i][0] as f64 / off.beauty[i][0] as f64;
        if p[0].hypot(p[2]) < 0.7 {
            below.push(ratio);
        } else if p[0].abs() > 4.0 || p[2] > 3.0 {
            far.push(ratio);
        }
    }
    let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
    eprintln!(
        "floor under the map: {:.3} below the sphere ({} px), {:.3} far off ({} px)",
        mean(&below),
        below.len(),
        mean(&far),
        far.len()
    );
    assert!(below.len() > 5 && far.len() > 50);
    // Measured 0.757 and 0.994 (the sphere's shadow of the map's low
    // lights still reaches some far pixels).
    assert!(mean(&below) < 0.85, "below {:.3}", mean(&below));
    assert!(mean(&far) > 0.97, "far {:.3}", mean(&far));
    // 3. Convergence on the exact reference, in visibility.
    let on = gpu_common::render_with(&s, Some(&env), &settings(Shadows::Rt(256)));
    let unshadowed = reference_image(&off, &s, None, Some(light), None, None);
    let exact = reference_image(
        &off,
        &s,
        None,
        Some(light),
        Some(occlusion(Samples::Reference)),
        None,
    );
    let (mut sq, mut count) = (0.0, 0);
    for &i in &covered {
        if unshadowed[i][0] < 1e-3 * peak {
            continue;
        }
        let v_gpu = on.beauty[i][0] as f64 / off.beauty[i][0] as f64;
        let v_ref = exact[i][0] / unshadowed[i][0];
        sq += (v_gpu - v_ref).powi(2);
        count += 1;
    }
    let rms = (sq / count as f64).sqrt();
    eprintln!(
        "environment rt:256 vs the exact reference: visibility RMS {rms:.4} over {count} pixels"
    );
    // Measured 0.0081 (the reference's 2048 draws carry about 0.003).
    assert!(rms < 0.015, "visibility RMS {rms:.4}");
}

/// Accumulation (the preview's, while nothing moves): 8 frames of rt:2
/// with seeds 1..8, each blended into the HDR image's running mean, equal
/// the mean of the same 8 frames rendered alone (to 1e-5 of the image's
/// peak: the blend's f32 rounding), and the mean is nearer the exact
/// shadowed reference than one frame. A changed size starts a new mean.
#[test]
fn accumulated_frames_are_the_mean_of_their_samples() {
    let s = lambertian_scene(1.5);
    let (w, h) = (64, 48);
    let base = |seed, accumulate| RenderSettings {
        width: w,
        height: h,
        area_method: Some(AreaMethod::LambertExact),
        shadows: Shadows::Rt(2),
        seed,
        accumulate,
        ..RenderSettings::default()
    };
    let mut guard = gpu_common::renderer()
        .lock()
        .unwrap_or_else(|e| e.into_inner());
    let (gpu, r) = &mut *guard;
    let mut singles = Vec::new();
    for k in 0..8u32 {
        singles.push(r.render(&s, None, &base(1 + k, None)).unwrap());
    }
    let mut acc = None;
    for k in 0..8u32 {
        acc = Some(r.render(&s, None, &base(1 + k, Some(k))).unwrap());
        assert_eq!(r.stats().accumulated_frames, k + 1);
    }
    let acc = acc.unwrap();
    // A new size: the mean starts again (Some(8) with nothing to add to).
    let other = r
        .render(
            &s,
            None,
            &RenderSettings {
                width: 32,
                height: 24,
                ..base(9, Some(8))
            },
        )
        .unwrap();
    assert_eq!(r.stats().accumulated_frames, 1);
    let alone = r
        .render(
            &s,
            None,
            &RenderSettings {
                width: 32,
                height: 24,
                ..base(9, None)
            },
        )
        .unwrap();
    let restart = other
        .beauty
        .iter()
        .zip(&alone.beauty)
        .flat_map(|(a, b)| (0..4).map(move |c| (a[c] - b[c]).abs()))
        .fold(0.0f32, f32::max);
    assert_eq!(
        restart, 0.0,
        "a new mean differs from the frame alone by {restart:e}"
    );
    let msgs = gpu.validation_messages();
    assert!(msgs.is_empty(), "validation layer: {msgs:#?}");
    drop(guard);
    let peak = singles[0]
        .beauty
        .iter()
        .map(|p| p[0])
        .fold(0.0f32, f32::max) as f64;
    let mut worst = 0.0f64;
    for i in 0..acc.beauty.len() {
        for c in 0..3 {
            let mean = singles.iter().map(|f| f.beauty[i][c] as f64).sum::<f64>() / 8.0;
            worst = worst.max((acc.beauty[i][c] as f64 - mean).abs());
        }
    }
    eprintln!(
        "accumulated vs mean of singles: worst {:.1e} of the peak",
        worst / peak
    );
    assert!(
        worst < 1e-5 * peak,
        "worst {:.1e} of the peak",
        worst / peak
    );
    // Nearer the reference: visibility RMS over covered, lit pixels.
    let off = gpu_common::render_with(
        &s,
        None,
        &RenderSettings {
            shadows: Shadows::Off,
            ..base(1, None)
        },
    );
    let exact = exact_lambert(&off, &s);
    let rms = |f: &Frame| {
        let (mut sq, mut n) = (0.0, 0);
        for i in 0..f.beauty.len() {
            let u = off.beauty[i][0] as f64;
            if off.position[i][3] == 1.0 && u > 1e-4 {
                sq += (f.beauty[i][0] as f64 / u - exact[i][0] / u).powi(2);
                n += 1;
            }
        }
        (sq / n as f64).sqrt()
    };
    let (one, mean) = (rms(&singles[0]), rms(&acc));
    eprintln!("visibility RMS: one frame of rt:2 {one:.4}, the mean of 8 {mean:.4}");
    assert!(mean < 0.6 * one, "one {one:.4}, mean of 8 {mean:.4}");
}

/// PCSS never darkens a pixel that sees all of its light: where the exact
/// reference's 1024 rays per pixel all reach the light, the PCSS frame is
/// the unshadowed one bit for bit (its blocker search counts only
/// blockers in the receiver's frustum of the light), but for pixels
/// within a filter's reach of a real penumbra whose sliver the reference's
/// grid missed (at most 1% of them, measured below).
#[test]
fn pcss_never_darkens_a_fully_lit_pixel() {
    let s = lambertian_scene(1.5);
    let size = (96, 72);
    let off = rt_frame(&s, Shadows::Off, AreaMethod::LambertExact, size);
    let pcss = rt_frame(&s, Shadows::Pcss, AreaMethod::LambertExact, size);
    let exact = exact_lambert(&off, &s);
    let (mut lit, mut darkened, mut worst) = (0, 0, 0.0f64);
    for i in 0..off.beauty.len() {
        let u = off.beauty[i][0] as f64;
        if off.position[i][3] != 1.0 || u < 1e-4 {
            continue;
        }
        // The reference is the closed form times exactly 1 where every ray is lit.
        let reference = reference_image(
            &off,
            &s,
            Some(AreaMethod::LambertExact),
            None,
            None,
            Some(&[i]),
        )[0][0];
        if exact[i][0] != reference {
            continue;
        }
        lit += 1;
        if pcss.beauty[i] != off.beauty[i] {
            darkened += 1;
            worst = worst.max(1.0 - pcss.beauty[i][0] as f64 / u);
        }
    }
    eprintln!("PCSS on {lit} fully lit pixels: {darkened} darkened, by at most {worst:.3}");
    assert!(lit > 3000, "{lit} fully lit pixels");
    assert!(
        darkened * 100 <= lit,
        "{darkened} of {lit} fully lit pixels darkened (worst {worst:.3})"
    );
}

/// No self-shadowing on the bundled model's lit side: where the exact
/// reference (f64 traversal) finds every one of its 1024 rays reaching the
/// light, the GPU's rt:16 (f32 traversal from f32 positions) keeps the
/// closed form bit for bit; a ray that hit the model's own surface near
/// its origin would darken such a pixel. A few pixels may see a sliver of
/// occlusion the reference's grid missed: at most 0.5% of them
/// (measured at 96x96: 0 of 5338, 973 of them on the model).
#[test]
fn the_bundled_model_does_not_shadow_its_lit_side() {
    let path = closedlight::scene::demo::bundled_model();
    let mut s = Scene::from_model(&path, None).unwrap();
    s.environment = None;
    let size = (96, 96);
    let off = rt_frame(&s, Shadows::Off, AreaMethod::LambertExact, size);
    let on = rt_frame(&s, Shadows::Rt(16), AreaMethod::LambertExact, size);
    let exact = exact_lambert(&off, &s);
    let unshadowed = reference_image(&off, &s, Some(AreaMethod::LambertExact), None, None, None);
    let (mut lit, mut darkened, mut model) = (0, 0, 0);
    for i in 0..off.beauty.len() {
        if off.position[i][3] != 1.0 || off.beauty[i][0] < 1e-4 || exact[i] != unshadowed[i] {
            continue;
        }
        lit += 1;
        // The floor is the plane at the model's lowest point; the rest is the model.
        model += (on.normal[i][1] < 0.999) as usize;
        darkened += (on.beauty[i] != off.beauty[i]) as usize;
    }
    eprintln!("bundled model: {lit} fully lit pixels ({model} on the model), {darkened} darkened");
    assert!(model > 500, "{model} fully lit model pixels");
    assert!(
        darkened * 200 <= lit,
        "{darkened} of {lit} fully lit pixels darkened"
    );
}

#[test]
fn shadow_cubes_are_kept_while_only_the_camera_moves() {
    // A frame keeps the last frame's distance cubes when the geometry and
    // every caster are the same (docs/rendering.md): the camera moved, or
    // nothing did. Each change is checked against frames whose cubes were
    // certainly made anew (an unrelated scene rendered in between). One
    // lock for the whole sequence: the file's other tests share the
    // renderer.
    let base = scene(&format!("{CAMERA}{FLOOR}{SPHERE}{}", area_light(1.0)));
    let mut turned = base.clone();
    turned.camera.position = glam::DVec3::new(3.0, 4.0, 5.0);
    let moved_light = scene(&format!(
        "{CAMERA}{FLOOR}{SPHERE}{}",
        area_light(1.0).replace("3.0, -0.5]", "3.0, 0.3]")
    ));
    let moved_sphere = scene(&format!(
        "{CAMERA}{FLOOR}{}{}",
        SPHERE.replace("[0.0, 1.0, 0.0]", "[0.4, 1.0, 0.0]"),
        area_light(1.0)
    ));
    let unrelated = scene(&format!("{CAMERA}{FLOOR}{}", area_light(2.0)));
    let settings = RenderSettings {
        width: 96,
        height: 72,
        area_method: Some(AreaMethod::PhongExact),
        shadows: Shadows::Pcss,
        ..RenderSettings::default()
    };
    gpu_common::with_renderer(|r| {
        let mut frame = |s: &Scene| r.render(s, None, &settings).unwrap();
        frame(&unrelated);
        let first = frame(&base);
        let kept = frame(&base);
        assert!(first.beauty == kept.beauty, "the same scene, cubes kept");
        if let (Some(a), Some(b)) = (first.timings, kept.timings) {
            assert!(b.shadow_ms <= 0.1 * a.shadow_ms, "kept {b:?} made {a:?}");
        }
        for (what, s) in [
            ("the camera moved", &turned),
            ("the light moved", &moved_light),
            ("the sphere moved", &moved_sphere),
        ] {
            frame(&base);
            let after_base = frame(s);
            frame(&unrelated);
            let fresh = frame(s);
            assert!(
                after_base.beauty == fresh.beauty,
                "{what}: as with cubes made anew"
            );
            assert!(
                after_base.beauty != first.beauty,
                "{what}: the frame changed"
            );
        }
    });
}
