//! Sub-pixel accumulation (`render --spp`, `closedlight::render::accumulate`)
//! on lavapipe, validation layer on: a silhouette pixel's value is the
//! share of its jittered samples that land on the surface, counted here on
//! the CPU from the offsets and the plane's edges (geometry, not a twin);
//! and the accumulated image is the f64 mean of the same samples rendered
//! one by one, seeds included.

#![allow(clippy::needless_range_loop)]

mod gpu_common;

use closedlight::env::Environment;
use closedlight::geometry::cube::Cubemap;
use closedlight::render::{
    Accumulation, Background, PixelFilter, Readback, RenderSettings, render_accumulated,
};
use closedlight::scene::Scene;
use closedlight::scene::demo::bundled_maps;
use closedlight::technique::{AreaMethod, Shadows};
use std::path::Path;

/// [`render_accumulated`] on the shared device, the validation log checked.
fn accumulated(
    scene: &Scene,
    env: Option<&Environment>,
    s: &RenderSettings,
    spp: u32,
    filter: PixelFilter,
) -> closedlight::render::Frame {
    let a = Accumulation {
        spp,
        filter,
        progress: false,
    };
    gpu_common::with_renderer(|r| render_accumulated(r, scene, env, s, &a).unwrap())
}

/// An orthographic view 2 high (16 x 12 pixels: 8/3 wide) of a square
/// facing it, x in `[X0, X1]`, y in `[Y0, Y1]`, under a constant white map
/// (so every point of it has the same radiance) on a black background.
const SQUARE: &str = r#"
[camera]
kind = "orthographic"
position = [0.0, 0.0, 5.0]
target = [0.0, 0.0, 0.0]
height = 2.0

[environment]
path = "ENV"

[[object]]
shape = "plane"
point = [0.02, 0.05, 0.0]
normal = [0.0, 0.0, 1.0]
size = 0.6
albedo = [0.5, 0.5, 0.5]
"#;
const X: (f64, f64) = (0.02 - 0.3, 0.02 + 0.3);
const Y: (f64, f64) = (0.05 - 0.3, 0.05 + 0.3);
const W: u32 = 16;
const H: u32 = 12;
/// A pixel's side in world units (square pixels: the height over H).
const PX: f64 = 2.0 / H as f64;

/// [`SQUARE`], its constant map and its settings (SH:2, exact for a
/// constant map; no shadows; black background), reading back `readback`.
fn square(readback: Readback) -> (Scene, Environment, RenderSettings) {
    let studio = bundled_maps()[0].display().to_string();
    let scene = Scene::parse(&SQUARE.replace("ENV", &studio), Path::new("t.toml")).unwrap();
    let env = Environment::from_cubemap(Cubemap::uniform(4, [1.0; 3]), "white");
    let s = RenderSettings {
        width: W,
        height: H,
        env_method: Some("env-sh:2".parse().unwrap()),
        env_phong_method: None,
        shadows: Shadows::parse_frame("off").unwrap(),
        background: Background::Colour([0.0; 3]),
        readback,
        ..RenderSettings::default()
    };
    (scene, env, s)
}

/// Pixel `c`'s world coordinate along `axis` (0: x, right; 1: y, up, rows
/// counted down the image) at an offset `d` (pixels, x right, y down) from
/// its centre.
fn world(axis: usize, c: u32, d: f64) -> f64 {
    match axis {
        0 => -(W as f64) * PX / 2.0 + PX * (c as f64 + 0.5 + d),
        _ => 1.0 - PX * (c as f64 + 0.5 + d),
    }
}

/// The share of the filter's weight that falls in `[lo, hi]` (pixels from
/// the centre): its distribution, written from the filter's definition.
fn filter_mass(f: PixelFilter, lo: f64, hi: f64) -> f64 {
    let cdf = |d: f64| match f {
        PixelFilter::Box => (d + 0.5).clamp(0.0, 1.0),
        PixelFilter::Tent if d < 0.0 => (1.0 + d.max(-1.0)).powi(2) / 2.0,
        PixelFilter::Tent => 1.0 - (1.0 - d.min(1.0)).powi(2) / 2.0,
    };
    cdf(hi) - cdf(lo)
}

/// Along the square's four edges (columns 6 and 9, rows 3 and 7 of a
/// 16 x 12 image, each cut by an edge), each pixel's radiance over the
/// interior's is the share of its samples inside the square along the
/// axis across the edge, within 1e-5 (the running mean's f32 rounding over
/// 256 frames), a sample within the rasterizer's snapping of the edge
/// counted either way; the alpha channel the same share. So the offsets
/// reach the image in both axes with their signs and per-axis scales. The
/// shares converge to the filter's weight over the square (the box's: the
/// cut fractions): within 0.01 at 256 samples, for both filters (the R2
/// lattice's x-coordinates have a star discrepancy of 0.0058 at 256, 0.05
/// at 64, 0.19 at 16).
#[test]
fn a_silhouette_pixel_is_the_share_of_its_samples_on_the_surface() {
    let (scene, env, s) = square(Readback::ALL);
    let n = 256;
    // (axis across the edge, the edge pixels' index on it, the pixel on
    // the other axis: one whose span, one pixel either way, is inside).
    let edges = [(0, 6, 5), (0, 9, 5), (1, 3, 8), (1, 7, 8)];
    for filter in [PixelFilter::Box, PixelFilter::Tent] {
        let f = accumulated(&scene, Some(&env), &s, n, filter);
        let px = |c: u32, r: u32| f.beauty[(r * W + c) as usize];
        let inside = px(8, 5);
        assert!(inside[0] > 0.1 && inside[3] == 1.0, "{filter}: {inside:?}");
        for (axis, at, other) in edges {
            let (lo, hi) = if axis == 0 { X } else { Y };
            let span = (world(1 - axis, other, -1.0), world(1 - axis, other, 1.0));
            assert!([span.0, span.1].iter().all(|v| {
                let (a, b) = if axis == 0 { Y } else { X };
                (a..=b).contains(v)
            }));
            let centre = world(axis, at, 0.0);
            // World y falls as the offset grows down the image.
            let (d0, d1) = if axis == 0 {
                ((lo - centre) / PX, (hi - centre) / PX)
            } else {
                ((centre - hi) / PX, (centre - lo) / PX)
            };
            let mass = filter_mass(filter, d0, d1);
            // The samples surely inside, and those inside or within the
            // rasterizer's snapping of the edge (lavapipe's 8 sub-pixel
            // bits: 1/256 pixel) of it, which may fall either way.
            let share_within = |band: f64| {
                let band = band * PX;
                (0..n)
                    .filter(|&k| {
                        let v = world(axis, at, filter.subpixel_offset(k)[axis]);
                        (lo - band..=hi + band).contains(&v)
                    })
                    .count() as f64
                    / n as f64
            };
            let (sure, maybe) = (share_within(-1.0 / 256.0), share_within(1.0 / 256.0));
            let share = share_within(0.0);
            assert!(
                share > 0.05 && share < 0.95,
                "{filter} axis {axis} pixel {at}: {share} is not an edge"
            );
            assert!(
                (share - mass).abs() < 0.01,
                "{filter} axis {axis} pixel {at}: {share} vs {mass}"
            );
            let p = if axis == 0 {
                px(at, other)
            } else {
                px(other, at)
            };
            let got = p[0] as f64 / inside[0] as f64;
            for v in [got, p[3] as f64] {
                assert!(
                    sure - 1e-5 <= v && v <= maybe + 1e-5,
                    "{filter} axis {axis} pixel {at}: {v} not in {sure}..={maybe} ({p:?})"
                );
            }
        }
        // The AOVs are sample 0's: pixel centres, so the edge pixel's
        // coverage is its centre's.
        let centre_in = (X.0..=X.1).contains(&world(0, 9, 0.0));
        assert_eq!(f.position[(5 * W + 9) as usize][3] == 1.0, centre_in);
    }
}

/// A lit sphere on a floor with ray-traced shadows (rt:2: grain that each
/// seed changes): the accumulated frame of 4 samples is the f64 mean of the
/// 4 frames rendered alone with sample `j`'s offset and seed `seed + j`,
/// within 2e-6 of the brightest pixel (f32 blending in the running mean);
/// the samples differ from one another (the seeds and offsets reach the
/// shader), so the check is not of four copies.
#[test]
fn the_accumulated_frame_is_the_mean_of_its_samples() {
    let scene = Scene::parse(
        r#"
[camera]
kind = "perspective"
position = [0.0, 1.2, 3.0]
target = [0.0, 0.0, 0.0]

[[object]]
shape = "sphere"
center = [0.0, 0.0, 0.0]
radius = 0.5

[[object]]
shape = "plane"
point = [0.0, -0.5, 0.0]
normal = [0.0, 1.0, 0.0]
size = 4.0

[[area_light]]
corner = [-0.4, 1.5, -0.4]
edge1 = [0.8, 0.0, 0.0]
edge2 = [0.0, 0.0, 0.8]
radiance = [8.0, 8.0, 8.0]
"#,
        Path::new("t.toml"),
    )
    .unwrap();
    let s = RenderSettings {
        width: 24,
        height: 18,
        area_method: Some(AreaMethod::LambertExact),
        shadows: Shadows::parse_frame("rt:2").unwrap(),
        seed: 7,
        readback: Readback::ALL,
        ..RenderSettings::default()
    };
    let spp = 4;
    let acc = accumulated(&scene, None, &s, spp, PixelFilter::Box);
    let mut mean = vec![[0.0f64; 3]; acc.beauty.len()];
    let mut samples = Vec::new();
    for j in 0..spp {
        let one = RenderSettings {
            seed: s.seed + j,
            jitter: PixelFilter::Box.subpixel_offset(j),
            ..s.clone()
        };
        let f = gpu_common::render_with(&scene, None, &one);
        for (m, p) in mean.iter_mut().zip(&f.beauty) {
            for k in 0..3 {
                m[k] += p[k] as f64 / spp as f64;
            }
        }
        samples.push(f.beauty);
    }
    assert!(samples.windows(2).all(|w| w[0] != w[1]), "samples differ");
    let peak = mean.iter().map(|m| m[0]).fold(0.0, f64::max);
    assert!(peak > 0.1, "lit: {peak}");
    for (i, (m, p)) in mean.iter().zip(&acc.beauty).enumerate() {
        for k in 0..3 {
            let d = (p[k] as f64 - m[k]).abs();
            assert!(d < 2e-6 * peak, "pixel {i}: {} vs {}", p[k], m[k]);
        }
    }
}

/// `render --spp` end to end: a jittered accumulation writes its PNG with
/// the validation layer on, and a filter it does not know, or
/// `--footprint` against a named method, is a one-line error with a
/// non-zero exit, before any frame.
#[test]
fn render_takes_spp_and_refuses_an_unknown_filter() {
    let out = std::env::temp_dir().join(format!("closedlight-spp-{}.png", std::process::id()));
    let run = |filter: &str| {
        std::process::Command::new(env!("CARGO_BIN_EXE_closedlight"))
            .args(["render", "--size", "16x12", "--env-method", "none"])
            .args(["--shadows", "off", "--spp", "3", "--quiet", "--validation"])
            .args(["--filter", filter, "--out"])
            .arg(&out)
            .output()
            .unwrap()
    };
    let ok = run("tent");
    assert!(
        ok.status.success(),
        "{}",
        String::from_utf8_lossy(&ok.stderr)
    );
    let img = image::open(&out).unwrap();
    assert_eq!((img.width(), img.height()), (16, 12));
    let _ = std::fs::remove_file(&out);
    let bad = run("gauss");
    let err = String::from_utf8_lossy(&bad.stderr);
    assert!(!bad.status.success());
    assert!(
        err.contains("--filter: filter \"gauss\": expected box or tent"),
        "{err}"
    );
    assert_eq!(err.trim().lines().count(), 1, "{err}");
    // The footprint reference is the exact one's: named methods are
    // refused before any frame is rendered or written.
    let bad = std::process::Command::new(env!("CARGO_BIN_EXE_closedlight"))
        .args(["render", "--size", "8x8", "--error-vs", "phong-ltc"])
        .args(["--footprint", "2", "--quiet", "--out"])
        .arg(&out)
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&bad.stderr);
    assert!(!bad.status.success() && !out.exists(), "{err}");
    assert!(
        err.contains("--footprint measures against --error-vs exact"),
        "{err}"
    );
    assert_eq!(err.trim().lines().count(), 1, "{err}");
}

/// The picture against its footprint reference (docs/math.md section
/// 10.2) on the square of the first test: the accumulated GPU frame and
/// the CPU's integral over each pixel's footprint (8 x 8 stratified rays,
/// 32 x 32 on the silhouettes, through the scene's triangles) agree where
/// the square covers the whole footprint, to 1e-4 relative (the constant
/// map's SH:2 irradiance in f32 and the G-buffer's 16-bit albedo; the
/// reference there is 0.5 exactly), and across its edges the error of the
/// share of the footprint on the square falls with the samples:
/// point-sampled, a silhouette pixel is all square or all background (its
/// worst error above 0.3); at 64 samples within 0.1 (twice the R2
/// lattice's star discrepancy at 64, 0.05, which bounds an interval's
/// count), and the silhouettes' RMS falls by at least 5 (measured: 0.29
/// to 0.032, worst 0.5 to 0.053).
#[test]
fn the_accumulated_picture_converges_to_its_footprint_reference() {
    use closedlight::reference::footprint::{
        Footprint, Lights, Region, footprint_image, picture_error,
    };
    use closedlight::reference::image::EnvLight;
    use closedlight::reference::surface::SceneSurfaces;
    use closedlight::technique::EnvMethod;
    let (scene, env, s) = square(Readback {
        hdr: true,
        ..Readback::NONE
    });
    let fp = Footprint {
        grid: 8,
        filter: PixelFilter::Box,
    };
    let lights = Lights {
        area: None,
        textured: None,
        env: Some(EnvLight::diffuse(&env, EnvMethod::Reference)),
        shadow: None,
    };
    let surfaces = SceneSurfaces::new(&scene).unwrap();
    let reference = footprint_image(&scene, &surfaces, (W, H), fp, lights, &|_| [0.0; 3]);
    let interior: Vec<usize> = (0..reference.region.len())
        .filter(|&i| reference.region[i] == Region::Interior)
        .collect();
    assert!(interior.len() >= 4, "{} interior pixels", interior.len());
    for &i in &interior {
        assert!((reference.radiance[i][0] - 0.5).abs() < 1e-12);
    }
    // Across an edge the relative error of a pixel the square barely
    // touches is large at any count; the share of the footprint is what
    // the samples estimate, so the silhouettes are judged by it: the
    // pixel's error over the interior's radiance.
    let silhouette = |spp: u32| {
        let f = accumulated(&scene, Some(&env), &s, spp, PixelFilter::Box);
        let (per_pixel, e) = picture_error(&f.beauty, &reference, fp, "footprint");
        let worst_inside = interior
            .iter()
            .map(|&i| per_pixel[i].unwrap())
            .fold(0.0, f64::max);
        assert!(
            worst_inside < 1e-4,
            "{spp} spp: interior {worst_inside:.2e}"
        );
        let share: Vec<f64> = (0..reference.region.len())
            .filter(|&i| reference.region[i] == Region::Silhouette)
            .map(|i| (f.beauty[i][0] as f64 - reference.radiance[i][0]).abs() / 0.5)
            .collect();
        let rms = (share.iter().map(|d| d * d).sum::<f64>() / share.len() as f64).sqrt();
        let worst = share.iter().copied().fold(0.0, f64::max);
        (e.regions["silhouette"].pixels, rms, worst)
    };
    let ((pixels, rms1, worst1), (_, rms64, worst64)) = (silhouette(1), silhouette(64));
    assert!(pixels >= 12, "{pixels} silhouette pixels");
    assert!(worst1 > 0.3, "one sample: worst share error {worst1:.3}");
    assert!(worst64 < 0.1, "64 samples: worst share error {worst64:.3}");
    assert!(
        rms64 * 5.0 < rms1,
        "silhouette share RMS {rms1:.3} at 1 spp, {rms64:.3} at 64"
    );
}
