//! Writing frames: PNG (the tonemapped image) and EXR (linear float RGB,
//! with `--aov` also world-space `normal.XYZ`, `position.XYZ`, `albedo.RGB`;
//! background pixels have a zero normal).

use super::Frame;
use exr::prelude::*;
use std::path::{Path, PathBuf};

/// A frame that could not be written.
#[derive(Debug, thiserror::Error)]
#[error("{}: {reason}", path.display())]
pub struct CaptureError {
    pub path: PathBuf,
    pub reason: String,
}

fn failed(path: &Path, e: impl std::fmt::Display) -> CaptureError {
    CaptureError {
        path: path.to_path_buf(),
        reason: e.to_string(),
    }
}

pub fn write_png(frame: &Frame, path: &Path) -> std::result::Result<(), CaptureError> {
    if frame.ldr.len() != (frame.width * frame.height) as usize {
        return Err(failed(
            path,
            "the frame has no LDR image (Readback::ldr was off)",
        ));
    }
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
    .map_err(|e| failed(path, e))
}

pub fn write_exr(frame: &Frame, path: &Path, aov: bool) -> std::result::Result<(), CaptureError> {
    let px = (frame.width * frame.height) as usize;
    if frame.beauty.len() != px || (aov && frame.position.len() != px) {
        return Err(failed(
            path,
            "the frame lacks the HDR image or the G-buffer (Readback::hdr / gbuffer was off)",
        ));
    }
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
            ("emission", &frame.emission, ["R", "G", "B"]),
        ] {
            for (k, n) in names.iter().enumerate() {
                list.push(channel(&format!("{prefix}.{n}"), src, k, true));
            }
        }
        list.push(channel("occlusion.Y", &frame.albedo, 3, true));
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
        .map_err(|e| failed(path, e))
}

/// What the CPU references read of a frame.
impl crate::reference::image::Aovs for super::Frame {
    fn width(&self) -> u32 {
        self.width
    }
    fn beauty(&self) -> &[[f32; 4]] {
        &self.beauty
    }
    fn position(&self) -> &[[f32; 4]] {
        &self.position
    }
    fn normal(&self) -> &[[f32; 4]] {
        &self.normal
    }
    fn albedo(&self) -> &[[f32; 4]] {
        &self.albedo
    }
    fn specular(&self) -> &[[f32; 4]] {
        &self.specular
    }
    fn emission(&self) -> &[[f32; 4]] {
        &self.emission
    }
}
