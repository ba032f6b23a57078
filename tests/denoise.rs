//! The ratio's denoiser (`--denoise`, docs/math.md section 12.4) on
//! lavapipe, validation layer on: the GPU's filtered image equals its f64
//! twin run on the pair the lighting pass read back; every pixel whose
//! filter footprint is all lit or all in umbra keeps its unfiltered value
//! bit for bit (the estimator's property, checked on the image); and
//! against a converged `rt:256`, measured by region, the filter removes
//! most of the grain while adding a bias smaller than the grain it removes.

#![allow(clippy::needless_range_loop)]

mod gpu_common;

use closedlight::env::Environment;
use closedlight::geometry::cube::Cubemap;
use closedlight::geometry::octahedral::oct_decode;
use closedlight::render::denoise::{
    DenoiseInputs, denoise_luminance as luminance, denoise_reference,
};
use closedlight::render::{
    Accumulation, Denoise, Frame, PixelFilter, Readback, RenderSettings, Shadows,
    render_accumulated,
};
use closedlight::scene::Scene;
use closedlight::technique::{AreaMethod, EnvMethod, EnvPhongMethod};
use glam::{DVec2, DVec3};
use std::path::Path;

/// A sphere over a floor under a square light (a penumbra around the
/// sphere's contact shadow, an umbra under it, lit floor beyond), with a
/// point light whose single exact ray stays out of the filter.
const SCENE: &str = r#"
[camera]
kind = "perspective"
position = [0.0, 4.0, 6.0]
target = [0.0, 0.0, 0.0]
fov_y_degrees = 50.0

[[object]]
shape = "plane"
point = [0.0, 0.0, 0.0]
normal = [0.0, 1.0, 0.0]
size = 12.0
albedo = [0.7, 0.7, 0.7]
specular = [0.1, 0.1, 0.1]
shininess = 8.0

[[object]]
shape = "sphere"
center = [0.0, 1.0, 0.0]
radius = 0.6
albedo = [0.8, 0.4, 0.3]
specular = [0.2, 0.2, 0.2]
shininess = 20.0

[[area_light]]
corner = [-0.75, 3.0, -0.75]
edge1 = [1.5, 0.0, 0.0]
edge2 = [0.0, 0.0, 1.5]
radiance = [5.0, 5.0, 5.0]

[[point_light]]
position = [2.0, 2.0, 1.0]
intensity = [3.0, 3.0, 3.0]
"#;

const SIZE: (u32, u32) = (64, 48);

fn scene() -> Scene {
    Scene::parse(SCENE, Path::new("denoise.toml")).unwrap()
}

fn frame(s: &Scene, rays: u32, denoise: Denoise, seed: u32) -> Frame {
    frame_under(s, None, rays, denoise, seed, SIZE)
}

/// With `env`: its diffuse light by `dct:4` and its glossy light by
/// `prefiltered:8`, both shadowed by rays too.
fn frame_under(
    s: &Scene,
    env: Option<&Environment>,
    rays: u32,
    denoise: Denoise,
    seed: u32,
    size: (u32, u32),
) -> Frame {
    gpu_common::render_with(
        s,
        env,
        &RenderSettings {
            env_method: env.map(|_| EnvMethod::Dct(4)),
            env_phong_method: env.map(|_| EnvPhongMethod::Prefiltered(8)),
            width: size.0,
            height: size.1,
            area_method: Some(AreaMethod::PhongExact),
            shadows: Shadows::Rt(rays),
            denoise,
            seed,
            readback: Readback::ALL,
            ..RenderSettings::default()
        },
    )
}

fn rgb(p: [f32; 4]) -> [f64; 3] {
    [p[0] as f64, p[1] as f64, p[2] as f64]
}

/// The twin's inputs from a denoised frame's AOVs and pair, and the
/// unfiltered image of the same seed.
fn inputs(s: &Scene, on: &Frame, off: &Frame, mixed: bool) -> DenoiseInputs {
    let n = on.beauty.len();
    // Any near and far planes: the footprint at a point does not depend on them.
    let depth = closedlight::scene::camera::DEFAULT_DEPTH_RANGE;
    DenoiseInputs {
        width: on.width as usize,
        height: on.height as usize,
        world_to_clip: s
            .camera
            .world_to_clip_jittered((on.width, on.height), depth, [0.0; 2]),
        position: (0..n)
            .map(|i| {
                let p = on.position[i];
                (p[3] == 1.0).then(|| DVec3::new(p[0] as f64, p[1] as f64, p[2] as f64))
            })
            .collect(),
        geometric_normal: (0..n)
            .map(|i| oct_decode(DVec2::new(on.normal[i][3] as f64, on.emission[i][3] as f64)))
            .collect(),
        shading_normal: (0..n)
            .map(|i| {
                let v = on.normal[i];
                DVec3::new(v[0] as f64, v[1] as f64, v[2] as f64)
            })
            .collect(),
        shadowed: on.ratio_shadowed.iter().map(|&p| rgb(p)).collect(),
        unshadowed: on.ratio_unshadowed.iter().map(|&p| rgb(p)).collect(),
        lit: off.beauty.iter().map(|&p| rgb(p)).collect(),
        mixed,
    }
}

/// Without exact terms (no point light, no emission) the pair is the
/// frame itself: the shadowed image is the unfiltered `rt` frame and the
/// unshadowed one the frame with shadows off, to f32 rounding (1e-6 of
/// the value: the same terms summed in another order).
#[test]
fn the_pair_is_the_frame_with_and_without_its_ratios() {
    let text = SCENE.split("[[point_light]]").next().unwrap();
    let s = Scene::parse(text, Path::new("denoise-area.toml")).unwrap();
    let on = frame(&s, 4, Denoise::ON, 9);
    let rt = frame(&s, 4, Denoise::Off, 9);
    let unshadowed = gpu_common::render_with(
        &s,
        None,
        &RenderSettings {
            width: SIZE.0,
            height: SIZE.1,
            area_method: Some(AreaMethod::PhongExact),
            shadows: Shadows::Off,
            ..RenderSettings::default()
        },
    );
    let mut worst: f64 = 0.0;
    for i in 0..on.beauty.len() {
        for c in 0..3 {
            let pairs = [
                (on.ratio_shadowed[i][c], rt.beauty[i][c]),
                (on.ratio_unshadowed[i][c], unshadowed.beauty[i][c]),
            ];
            for (a, b) in pairs {
                worst = worst.max((a - b).abs() as f64 / (b.abs() as f64).max(1e-3));
            }
        }
    }
    eprintln!("pair vs frames: worst {worst:.2e}");
    assert!(worst < 1e-6, "worst {worst:.2e}");
}

/// The worst difference between a denoised frame and the f64 twin run on
/// its read-back pair, over the pixel's unshadowed value, and the pixels
/// the filter had to change (its penumbra).
/// `mixed`: the pair averages jittered samples.
fn twin_error(s: &Scene, on: &Frame, off: &Frame, levels: u32, mixed: bool) -> (f64, usize) {
    assert_eq!(
        on.ratio_shadowed.len(),
        on.beauty.len(),
        "the pair is read back"
    );
    let inp = inputs(s, on, off, mixed);
    let twin = denoise_reference(&inp, levels);
    let mut worst: f64 = 0.0;
    let mut filtered = 0;
    for i in 0..twin.len() {
        let scale = luminance(inp.unshadowed[i]).max(1e-3);
        for c in 0..3 {
            worst = worst.max((on.beauty[i][c] as f64 - twin[i][c]).abs() / scale);
        }
        filtered += (inp.shadowed[i] != inp.unshadowed[i]) as usize;
    }
    (worst, filtered)
}

/// The GPU's filter equals the f64 twin's on the same inputs, at the
/// default two levels and at four (whose levels write a pair an earlier
/// level read): to 1e-5 of the pixel's unshadowed value (measured 2.8e-7
/// at two levels: f32 guides and sums against f64; the AOV positions the
/// twin reads are the shader's own, rounded to f32).
#[test]
fn the_denoiser_matches_its_twin() {
    let s = scene();
    let off = frame(&s, 4, Denoise::Off, 3);
    for levels in [Denoise::ON, Denoise::Atrous(4)] {
        let on = frame(&s, 4, levels, 3);
        let (worst, filtered) = twin_error(&s, &on, &off, levels.levels(), false);
        eprintln!(
            "{levels} vs twin: worst {worst:.2e} of the unshadowed value; {filtered} pixels in penumbra"
        );
        assert!(
            filtered > 100,
            "the scene has a penumbra to filter ({filtered} pixels)"
        );
        assert!(worst < 1e-5, "{levels}: worst {worst:.2e}");
    }
}

/// `render --spp`'s path: the pair and the image accumulate over jittered
/// samples (the first samples write the pair and do not filter), with the
/// AOVs read back beside them, and the last sample's filter of the
/// accumulated pair equals the twin's, to the same 1e-5; the unfiltered
/// image is the same accumulation with the filter off.
#[test]
fn accumulated_samples_are_filtered_as_their_mean() {
    let s = scene();
    let accumulated = |denoise| {
        let settings = RenderSettings {
            width: SIZE.0,
            height: SIZE.1,
            area_method: Some(AreaMethod::PhongExact),
            shadows: Shadows::Rt(2),
            denoise,
            seed: 21,
            readback: Readback::ALL,
            ..RenderSettings::default()
        };
        let a = Accumulation {
            spp: 3,
            filter: PixelFilter::Box,
            progress: false,
        };
        gpu_common::with_renderer(|r| render_accumulated(r, &s, None, &settings, &a).unwrap())
    };
    let on = accumulated(Denoise::ON);
    let off = accumulated(Denoise::Off);
    let (worst, filtered) = twin_error(&s, &on, &off, Denoise::ON.levels(), true);
    eprintln!(
        "3 samples, {}: worst {worst:.2e}; {filtered} pixels in penumbra",
        Denoise::ON
    );
    assert!(filtered > 100, "{filtered} pixels in penumbra");
    assert!(worst < 1e-5, "worst {worst:.2e}");
}

/// Pixels whose whole footprint (taps up to 2 (2^K - 1) pixels away) is
/// fully lit or fully in umbra for the ray-shadowed terms keep the
/// unfiltered frame's value bit for bit; the others are the penumbra.
#[test]
fn lit_and_umbra_neighbourhoods_keep_their_pixels_bit_for_bit() {
    // A light 0.4 wide: an umbra under the sphere many pixels across.
    let small = SCENE
        .replace("corner = [-0.75, 3.0, -0.75]", "corner = [-0.2, 3.0, -0.2]")
        .replace("[1.5, 0.0, 0.0]", "[0.4, 0.0, 0.0]")
        .replace("[0.0, 0.0, 1.5]", "[0.0, 0.0, 0.4]");
    let s = Scene::parse(&small, Path::new("denoise-small.toml")).unwrap();
    // And under a uniform map, whose diffuse and glossy terms rays shadow
    // too (a pixel is lit where no ray of any term was blocked).
    let white = Environment::from_cubemap(Cubemap::uniform(4, [0.3; 3]), "white");
    // The scene names a map (its intensity, 1); the frame takes `white`.
    let studio = closedlight::scene::demo::bundled_maps()[0]
        .display()
        .to_string();
    let lit_by_map = Scene::parse(
        &format!("[environment]\npath = \"{studio}\"\n{small}"),
        Path::new("denoise-map.toml"),
    )
    .unwrap();
    for (s, env) in [(&s, None), (&lit_by_map, Some(&white))] {
        // One level (taps 2 pixels away): this small frame's umbra is a
        // few pixels wide.
        let levels = Denoise::Atrous(1);
        let size = (2 * SIZE.0, 2 * SIZE.1);
        let on = frame_under(s, env, 16, levels, 5, size);
        let off = frame_under(s, env, 16, Denoise::Off, 5, size);
        let (kept, lit, umbra) = kept_bit_for_bit(&on, &off, size, levels);
        eprintln!(
            "map {}: {kept} pixels kept bit for bit: {lit} lit, {umbra} in umbra",
            env.is_some()
        );
        // At 64x48 the umbra's interior is 4 or 5 pixels; at twice that
        // more. Under the map (which lights the floor beneath the sphere
        // from the side: no umbra) a pixel is lit where none of 16 map
        // rays met the sphere either: 605 pixels' whole footprints.
        if env.is_none() {
            assert!(lit > 4000 && umbra >= 10, "{lit} lit, {umbra} in umbra");
        } else {
            assert!(lit > 300, "{lit} lit under the map");
        }
    }
}

/// The pixels of `on` whose footprint is uniformly lit or in umbra, each
/// asserted equal to `off`'s: (kept, lit, umbra).
fn kept_bit_for_bit(
    on: &Frame,
    off: &Frame,
    size: (u32, u32),
    levels: Denoise,
) -> (usize, usize, usize) {
    let (w, h) = (size.0 as i64, size.1 as i64);
    let reach = 2 * ((1i64 << levels.levels()) - 1);
    let state = |i: usize| {
        let (a, b) = (on.ratio_shadowed[i], on.ratio_unshadowed[i]);
        if a == b {
            1 // lit (or nothing shadowable)
        } else if a[..3] == [0.0; 3] {
            0 // umbra
        } else {
            2
        }
    };
    let (mut kept, mut lit, mut umbra) = (0, 0, 0);
    for y in 0..h {
        for x in 0..w {
            let i = (y * w + x) as usize;
            if on.position[i][3] != 1.0 {
                continue;
            }
            let mine = state(i);
            let uniform = mine != 2
                && (-reach..=reach).all(|dy| {
                    (-reach..=reach).all(|dx| {
                        let (qx, qy) = (x + dx, y + dy);
                        qx < 0 || qy < 0 || qx >= w || qy >= h || {
                            let q = (qy * w + qx) as usize;
                            on.position[q][3] != 1.0 || state(q) == mine
                        }
                    })
                });
            if uniform {
                assert_eq!(on.beauty[i], off.beauty[i], "pixel {x}, {y} ({mine})");
                kept += 1;
                lit += (mine == 1) as usize;
                umbra += (mine == 0) as usize;
            }
        }
    }
    (kept, lit, umbra)
}

/// Against rt:256 (unfiltered, converged to 0.4% in penumbra), by the
/// penumbra of its own pair: one level of the filter on rt:4 takes the
/// seed-to-seed noise to under a third and the mean absolute error below
/// the unfiltered one's; each further level lowers the noise and, on this
/// 64x48 frame whose contact shadow is a few pixels wide, raises the error
/// (the filter's bias: the penumbra spread over the lit floor; docs/results.md
/// quotes the same at render's sizes). Fractions of the penumbra's mean
/// reference luminance.
#[test]
fn the_filter_trades_grain_for_bias_level_by_level() {
    let s = scene();
    let reference = frame(&s, 256, Denoise::ON, 1);
    let penumbra: Vec<usize> = (0..reference.beauty.len())
        .filter(|&i| {
            let (a, b) = (reference.ratio_shadowed[i], reference.ratio_unshadowed[i]);
            reference.position[i][3] == 1.0 && a != b && a[..3] != [0.0; 3]
        })
        .collect();
    let refl: Vec<f64> = {
        let off = frame(&s, 256, Denoise::Off, 1);
        penumbra
            .iter()
            .map(|&i| luminance(rgb(off.beauty[i])))
            .collect()
    };
    let mean_ref = refl.iter().sum::<f64>() / refl.len() as f64;
    let mut stats = Vec::new();
    for denoise in [
        Denoise::Off,
        Denoise::Atrous(1),
        Denoise::Atrous(2),
        Denoise::Atrous(3),
    ] {
        let a = frame(&s, 4, denoise, 11);
        let b = frame(&s, 4, denoise, 12);
        let (mut noise, mut error) = (0.0, 0.0);
        for (k, &i) in penumbra.iter().enumerate() {
            let (la, lb) = (luminance(rgb(a.beauty[i])), luminance(rgb(b.beauty[i])));
            noise += (la - lb).powi(2) / 2.0;
            error += (la - refl[k]).abs();
        }
        let n = penumbra.len() as f64;
        let (noise, error) = ((noise / n).sqrt() / mean_ref, error / n / mean_ref);
        eprintln!(
            "{denoise}: penumbra ({} px) noise {noise:.4}, mean |error| {error:.4}",
            penumbra.len()
        );
        stats.push((noise, error));
    }
    assert!(penumbra.len() > 100, "{} penumbra pixels", penumbra.len());
    let (off, one) = (stats[0], stats[1]);
    assert!(
        one.0 < off.0 / 3.0,
        "noise {:.4} filtered vs {:.4}",
        one.0,
        off.0
    );
    assert!(
        one.1 < off.1,
        "mean |error| {:.4} filtered vs {:.4}",
        one.1,
        off.1
    );
    for k in 1..stats.len() - 1 {
        assert!(
            stats[k + 1].0 < stats[k].0,
            "noise falls with the levels: {stats:?}"
        );
        assert!(
            stats[k + 1].1 > stats[k].1,
            "the bias grows with them here: {stats:?}"
        );
    }
}

/// `report denoise --json` (16x16: the command's shape, not its figures):
/// nine rows a scene for the three scenes, every field a number (the umbra
/// may be empty), each scene with a front, and the filter lowering the
/// noise of the same rays on every scene.
#[test]
fn report_denoise_prints_its_rows() {
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_closedlight"))
        .args([
            "report",
            "denoise",
            "--size",
            "16x16",
            "--json",
            "--validation",
        ])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let rows: Vec<serde_json::Value> = String::from_utf8_lossy(&out.stdout)
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    assert_eq!(rows.len(), 27);
    for scene in rows.chunks(9) {
        assert!(scene.iter().any(|r| r["on_front"] == true), "{scene:?}");
        let noise = |denoise: &str| {
            scene
                .iter()
                .find(|r| r["spp"] == 4 && r["rays"] == 4 && r["denoise"] == denoise)
                .unwrap()["penumbra_noise"]
                .as_f64()
                .unwrap()
        };
        assert!(noise("atrous:2") < noise("off"), "{scene:?}");
        for r in scene {
            for k in [
                "seconds",
                "denoise_ms",
                "penumbra_noise",
                "penumbra_abs_error",
                "lit_abs_error",
            ] {
                assert!(r[k].as_f64().is_some_and(f64::is_finite), "{k}: {r}");
            }
        }
    }
}
