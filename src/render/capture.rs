//! Writing frames: PNG (the tonemapped image) and EXR (linear float RGB,
//! with `--aov` also world-space `normal.XYZ`, `position.XYZ`, `albedo.RGB`;
//! background pixels have a zero normal).

use super::Frame;
use exr::prelude::*;
use std::path::Path;

pub fn write_png(frame: &Frame, path: &Path) -> std::result::Result<(), String> {
    let bytes: Vec<u8> = frame
        .ldr
        .iter()
        .flat_map(|p| [p[0], p[1], p[2], 255])
        .collect();
    image::save_buffer_with_format(
        path,
        &bytes,
        frame.width,
        frame.height,
        image::ExtendedColorType::Rgba8,
        image::ImageFormat::Png,
    )
    .map_err(|e| format!("{}: {e}", path.display()))
}

pub fn write_exr(frame: &Frame, path: &Path, aov: bool) -> std::result::Result<(), String> {
    let channel = |name: &str, src: &[[f32; 4]], k: usize, mask: bool| {
        let data: Vec<f32> = if mask {
            src.iter()
                .zip(&frame.position)
                .map(|(p, pos)| if pos[3] == 0.0 { 0.0 } else { p[k] })
                .collect()
        } else {
            src.iter().map(|p| p[k]).collect()
        };
        AnyChannel::new(name, FlatSamples::F32(data))
    };
    let mut list: Vec<AnyChannel<FlatSamples>> = vec![
        channel("R", &frame.beauty, 0, false),
        channel("G", &frame.beauty, 1, false),
        channel("B", &frame.beauty, 2, false),
    ];
    if aov {
        for (prefix, src, names) in [
            ("normal", &frame.normal, ["X", "Y", "Z"]),
            ("position", &frame.position, ["X", "Y", "Z"]),
            ("albedo", &frame.albedo, ["R", "G", "B"]),
        ] {
            for (k, n) in names.iter().enumerate() {
                list.push(channel(&format!("{prefix}.{n}"), src, k, true));
            }
        }
    }
    let layer = Layer::new(
        (frame.width as usize, frame.height as usize),
        LayerAttributes::named("closedlight"),
        Encoding::SMALL_LOSSLESS,
        AnyChannels::sort(SmallVec::from_vec(list)),
    );
    Image::from_layer(layer)
        .write()
        .to_file(path)
        .map_err(|e| format!("{}: {e}", path.display()))
}
