//! Environment files: EXR compressions and sample types, Radiance HDR,
//! six-face cubemaps, the direction convention end to end, sanitising, bad
//! files, and the precompute cache.

#![allow(clippy::needless_range_loop)] // per-channel loops over parallel arrays

use closedlight::env::cache::Cache;
use closedlight::env::cubemap::{equirect_direction, face_point};
use closedlight::env::{EnvError, EnvSource, Environment};
use closedlight::scene::demo::bundled_maps;
use closedlight::technique::EnvMethod;
use exr::prelude::*;
use glam::DVec3;
use std::path::{Path, PathBuf};

fn temp_dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("closedlight-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn write_exr(
    path: &Path,
    w: usize,
    h: usize,
    f: impl Fn(usize, usize) -> [f32; 3] + Sync,
    compression: Compression,
    half: bool,
) {
    let encoding = Encoding {
        compression,
        blocks: Blocks::ScanLines,
        line_order: LineOrder::Increasing,
    };
    let attrs = LayerAttributes::named("rgb");
    if half {
        let ch = SpecificChannels::rgb(|p: Vec2<usize>| {
            let v = f(p.x(), p.y());
            (
                f16::from_f32(v[0]),
                f16::from_f32(v[1]),
                f16::from_f32(v[2]),
            )
        });
        Image::from_layer(Layer::new((w, h), attrs, encoding, ch))
            .write()
            .to_file(path)
            .unwrap();
    } else {
        let ch = SpecificChannels::rgb(|p: Vec2<usize>| {
            let v = f(p.x(), p.y());
            (v[0], v[1], v[2])
        });
        Image::from_layer(Layer::new((w, h), attrs, encoding, ch))
            .write()
            .to_file(path)
            .unwrap();
    }
}

fn load(source: EnvSource, m: usize) -> std::result::Result<Environment, EnvError> {
    Environment::load(&source, m, None, &mut |_, _, _| {})
}

/// RGB = direction of the pixel centre, shifted positive: (d + 1)/2.
fn direction_rgb(d: DVec3) -> [f32; 3] {
    let c = (d + DVec3::ONE) * 0.5;
    [c.x as f32, c.y as f32, c.z as f32]
}

#[test]
fn equirect_convention_end_to_end() {
    // An equirect whose texels encode their own direction (Mitsuba's
    // convention, as documented): after resampling, every cube texel must
    // hold (close to) its own direction. Tolerance 0.03: the box filter
    // averages the direction over a texel of the 16-texel face (angular
    // size <= 2/16 rad, so the mean moves by well under 0.03 in (d+1)/2).
    let dir = temp_dir("equirect");
    let (w, h) = (256, 128);
    let path = dir.join("dirs.exr");
    let f = |x: usize, y: usize| {
        direction_rgb(equirect_direction(
            (x as f64 + 0.5) / w as f64,
            (y as f64 + 0.5) / h as f64,
        ))
    };
    write_exr(&path, w, h, f, Compression::ZIP16, false);
    let env = load(EnvSource::Equirect(path), 16).unwrap();
    for i in 0..env.cube.texels.len() {
        let want = direction_rgb(env.cube.texel_direction(i));
        for ch in 0..3 {
            assert!(
                (env.cube.texels[i][ch] - want[ch] as f64).abs() < 0.03,
                "texel {i}: {:?} vs {want:?}",
                env.cube.texels[i]
            );
        }
    }
    // Where +Y goes: the top row of the equirect (v = 0) is the +Y pole.
    let top = env.cube.sample_nearest(DVec3::Y);
    assert!(top[1] > 0.98, "{top:?}");
    // Mitsuba: -Z is u = 0 (the left edge, wrapping), +Z the centre column.
    let front = env.cube.sample_nearest(DVec3::NEG_Z);
    assert!(front[2] < 0.02, "{front:?}");
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn exr_compressions_and_sample_types_read_back() {
    // Lossless compressions in half and float: every texel reads back as
    // written (half: to half precision, 2^-11 relative).
    let dir = temp_dir("compressions");
    let (w, h) = (64, 32);
    let f = |x: usize, y: usize| {
        [
            x as f32 / 7.0,
            y as f32 * 3.5,
            (x * y) as f32 / 100.0 + 0.01,
        ]
    };
    for (name, compression) in [
        ("none", Compression::Uncompressed),
        ("rle", Compression::RLE),
        ("zip", Compression::ZIP16),
        ("zips", Compression::ZIP1),
        ("piz", Compression::PIZ),
    ] {
        for half in [false, true] {
            let path = dir.join(format!("{name}-{half}.exr"));
            write_exr(&path, w, h, f, compression, half);
            let (img, _) = closedlight::env::load::read_hdr_image(&path).unwrap();
            assert_eq!((img.width, img.height), (w, h));
            let tol = if half { 1.0 / 2048.0 } else { 0.0 };
            for y in 0..h {
                for x in 0..w {
                    let want = f(x, y);
                    let got = img.at(x, y);
                    for ch in 0..3 {
                        assert!(
                            (got[ch] - want[ch]).abs() <= tol * want[ch].abs(),
                            "{name} half={half} ({x},{y}): {got:?} vs {want:?}"
                        );
                    }
                }
            }
        }
    }
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn bundled_maps_are_dwab_float_and_load_with_their_negative_texels_clamped() {
    for path in bundled_maps() {
        let meta = exr::meta::MetaData::read_from_file(&path, false).unwrap();
        let header = &meta.headers[0];
        assert!(
            matches!(header.compression, Compression::DWAB(_)),
            "{}: {:?}",
            path.display(),
            header.compression
        );
        assert_eq!(header.channels.list[0].sample_type, SampleType::F32);
        let (img, _) = closedlight::env::load::read_hdr_image(&path).unwrap();
        assert_eq!((img.width, img.height), (1024, 512));
        // Measured: studio 3, forest 784 negative channel values.
        assert!(
            img.clamped_negative > 0 && img.clamped_negative < 1000,
            "{}",
            img.clamped_negative
        );
        assert!(
            img.texels
                .iter()
                .flatten()
                .all(|&x| x >= 0.0 && x.is_finite())
        );
        let env = load(EnvSource::Equirect(path.clone()), 16).unwrap();
        assert_eq!(env.warnings.len(), 1);
        assert!(
            env.warnings[0].contains("clamped")
                && env.warnings[0].contains(&img.clamped_negative.to_string())
        );
    }
}

#[test]
fn radiance_hdr_reads_within_rgbe_precision() {
    // RGBE keeps 8 mantissa bits per channel relative to the largest: 1%.
    let dir = temp_dir("hdr");
    let (w, h) = (32, 16);
    let f = |x: usize, y: usize| [1.0 + x as f32, 0.5 + y as f32, 20.0];
    let pixels: Vec<image::Rgb<f32>> = (0..h)
        .flat_map(|y| (0..w).map(move |x| image::Rgb(f(x, y))))
        .collect();
    let path = dir.join("map.hdr");
    let file = std::fs::File::create(&path).unwrap();
    image::codecs::hdr::HdrEncoder::new(file)
        .encode(&pixels, w, h)
        .unwrap();
    let (img, _) = closedlight::env::load::read_hdr_image(&path).unwrap();
    for y in 0..h {
        for x in 0..w {
            let (got, want) = (img.at(x, y), f(x, y));
            for ch in 0..3 {
                assert!(
                    (got[ch] - want[ch]).abs() <= 0.01 * 20.0,
                    "{got:?} vs {want:?}"
                );
            }
        }
    }
    // And it lights: the reference of a map of its own loads is finite and positive.
    let env = load(EnvSource::Equirect(path), 8).unwrap();
    assert!(env.reference(DVec3::Y)[2] > 0.0);
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn six_faces_load_in_the_documented_orientation() {
    // Faces whose texels encode their own direction, written as EXRs in the
    // documented order and orientation; at the same size they load
    // unchanged, and resampled to half size they stay within one texel.
    let dir = temp_dir("faces");
    let n = 8;
    let paths: [PathBuf; 6] = std::array::from_fn(|f| dir.join(format!("face{f}.exr")));
    for (face, path) in paths.iter().enumerate() {
        let h = 1.0 / n as f64;
        let g = |col: usize, row: usize| {
            direction_rgb(
                face_point(
                    face,
                    -1.0 + (2 * col + 1) as f64 * h,
                    -1.0 + (2 * row + 1) as f64 * h,
                )
                .normalize(),
            )
        };
        write_exr(path, n, n, g, Compression::ZIP16, false);
    }
    let env = load(EnvSource::Faces(Box::new(paths.clone())), n).unwrap();
    for i in 0..env.cube.texels.len() {
        let want = direction_rgb(env.cube.texel_direction(i));
        for ch in 0..3 {
            assert!((env.cube.texels[i][ch] - want[ch] as f64).abs() < 1e-6);
        }
    }
    let half = load(EnvSource::Faces(Box::new(paths.clone())), n / 2).unwrap();
    for i in 0..half.cube.texels.len() {
        let want = direction_rgb(half.cube.texel_direction(i));
        for ch in 0..3 {
            assert!((half.cube.texels[i][ch] - want[ch] as f64).abs() < 0.1);
        }
    }
    // A face of the wrong size is an error naming that face.
    write_exr(
        &paths[3],
        n,
        n / 2,
        |_, _| [1.0; 3],
        Compression::ZIP16,
        false,
    );
    let err = load(EnvSource::Faces(Box::new(paths.clone())), n)
        .unwrap_err()
        .to_string();
    assert!(err.contains("face3.exr") && err.contains("square"), "{err}");
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn bad_files_give_clear_errors() {
    let dir = temp_dir("bad");
    let studio = std::fs::read(&bundled_maps()[0]).unwrap();
    let cases: Vec<(&str, Vec<u8>, &str)> = vec![
        (
            "truncated.exr",
            studio[..studio.len() / 2].to_vec(),
            "OpenEXR",
        ),
        ("header-only.exr", studio[..40].to_vec(), "OpenEXR"),
        (
            "magic.exr",
            b"this is not an image at all".to_vec(),
            "unrecognised magic",
        ),
        ("empty.exr", Vec::new(), "unrecognised magic"),
        (
            "zero.hdr",
            b"#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n-Y 0 +X 0\n".to_vec(),
            "zero.hdr",
        ),
        (
            "garbage.hdr",
            b"#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n-Y 4 +X 4\n\x01\x02".to_vec(),
            "garbage.hdr",
        ),
    ];
    for (name, bytes, expect) in cases {
        let path = dir.join(name);
        std::fs::write(&path, bytes).unwrap();
        let err = load(EnvSource::Equirect(path), 8).unwrap_err().to_string();
        assert!(err.contains(name) && err.contains(expect), "{name}: {err}");
        assert!(!err.contains('\n'), "one line: {err}");
    }
    // NaN and Inf texels: an error naming the file and the count.
    let path = dir.join("nan.exr");
    write_exr(
        &path,
        8,
        4,
        |x, y| match (x, y) {
            (1, 1) => [f32::NAN, 0.0, 0.0],
            (2, 3) => [0.0, f32::INFINITY, f32::NAN],
            _ => [1.0; 3],
        },
        Compression::ZIP16,
        false,
    );
    let err = load(EnvSource::Equirect(path), 8).unwrap_err().to_string();
    assert!(
        err.contains("nan.exr") && err.contains("3 texel values are NaN or infinite"),
        "{err}"
    );
    // A missing file.
    let err = load(EnvSource::Equirect(dir.join("absent.exr")), 8)
        .unwrap_err()
        .to_string();
    assert!(err.contains("absent.exr"), "{err}");
    // Parameters out of range.
    assert!(load(EnvSource::Equirect(bundled_maps()[0].clone()), 0).is_err());
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn second_load_comes_from_the_cache_and_matches() {
    let dir = temp_dir("cache");
    let cache = Cache { dir: dir.clone() };
    let source = EnvSource::Equirect(bundled_maps()[1].clone());
    let first = Environment::load(&source, 16, Some(cache.clone()), &mut |_, _, _| {}).unwrap();
    assert!(!first.from_cache);
    let map_first = first.irradiance_map(8, &mut |_, _, _| {}).unwrap();
    let mut stages = Vec::new();
    let second = Environment::load(&source, 16, Some(cache.clone()), &mut |s, _, _| {
        stages.push(s.to_string())
    })
    .unwrap();
    assert!(second.from_cache);
    assert_eq!(
        stages,
        ["loaded from cache"],
        "no decode, resample, DCT or SH stage ran"
    );
    let mut irr_stages = Vec::new();
    let map_second = second
        .irradiance_map(8, &mut |s, _, _| irr_stages.push(s.to_string()))
        .unwrap();
    assert_eq!(irr_stages, ["irradiance map from cache"]);
    assert_eq!(map_first, map_second);
    assert_eq!(first.warnings, second.warnings);
    for method in [
        EnvMethod::Dct(4),
        EnvMethod::DctPlain(3),
        EnvMethod::Sh(8),
        EnvMethod::Reference,
    ] {
        let n = DVec3::new(0.3, -0.5, 0.8);
        assert_eq!(
            first.evaluate(method, n, 0).unwrap().rgb,
            second.evaluate(method, n, 0).unwrap().rgb
        );
    }
    // Another cube size is another key; a corrupt entry is recomputed.
    assert!(
        !Environment::load(&source, 8, Some(cache.clone()), &mut |_, _, _| {})
            .unwrap()
            .from_cache
    );
    for (p, _) in second.cache_files() {
        std::fs::write(p, b"CLCACHE\0junk").unwrap();
    }
    assert!(
        !Environment::load(&source, 16, Some(cache), &mut |_, _, _| {})
            .unwrap()
            .from_cache
    );
    std::fs::remove_dir_all(dir).unwrap();
}
