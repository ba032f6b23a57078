//! Image decoding, a leaf module (nothing of the crate below it): OpenEXR (any compression the `exr` crate reads: ZIP,
//! PIZ, DWAB, ...; half or float) and Radiance `.hdr` (through `image`), and
//! PNG (environment faces, light textures). The format is told by the
//! file's magic bytes, not its extension. Environments
//! ([`crate::env::load`]) and light textures
//! ([`crate::shading::light_texture`]) both read through it.
//!
//! Sanitising: a NaN or infinite texel is an error naming the file and the
//! count; negative texels (real Poly Haven maps carry a few, from DWAB's
//! lossy compression) are clamped to 0 and counted, so the caller can warn.

use std::io::Cursor;
use std::path::{Path, PathBuf};

/// Why an image could not be read; each names the file.
#[derive(Debug, thiserror::Error)]
pub enum ImageError {
    #[error("{}: {reason}", path.display())]
    Io { path: PathBuf, reason: String },
    #[error("{}: {reason}", path.display())]
    Decode { path: PathBuf, reason: String },
    #[error("{}: {count} texel values are NaN or infinite", path.display())]
    NonFinite { path: PathBuf, count: usize },
}

/// Largest accepted image side, in texels.
pub const MAX_SIDE: usize = 32768;
/// Largest accepted texel count: a 16k x 8k equirect (the largest Poly Haven
/// ships), 1.5 GiB as f32 RGB; a corrupt header cannot ask for more.
pub const MAX_TEXELS: usize = 16384 * 8192;

/// A linear RGB image, row-major, row 0 first (for an equirect: `v = 0`, the
/// `+Y` pole).
#[derive(Clone, Debug)]
pub struct HdrImage {
    pub width: usize,
    pub height: usize,
    pub texels: Vec<[f32; 3]>,
    /// Negative channel values that were clamped to 0.
    pub clamped_negative: usize,
}

impl HdrImage {
    pub fn at(&self, x: usize, y: usize) -> [f32; 3] {
        self.texels[y * self.width + x]
    }
}

const EXR_MAGIC: [u8; 4] = [0x76, 0x2f, 0x31, 0x01];

/// Reads an EXR, Radiance HDR or PNG file from `bytes` (`path` names it in
/// errors) and sanitises it.
pub fn decode_hdr_image(path: &Path, bytes: &[u8]) -> Result<HdrImage, ImageError> {
    let bad = |reason: String| ImageError::Decode {
        path: path.to_path_buf(),
        reason,
    };
    let (width, height, texels) = if bytes.starts_with(&EXR_MAGIC) {
        decode_exr(bytes).map_err(bad)?
    } else if bytes.starts_with(b"#?") {
        decode_with_image(bytes, image::ImageFormat::Hdr).map_err(bad)?
    } else if bytes.starts_with(b"\x89PNG") {
        decode_with_image(bytes, image::ImageFormat::Png).map_err(bad)?
    } else {
        return Err(bad(
            "not an OpenEXR, Radiance HDR or PNG file (unrecognised magic bytes)".into(),
        ));
    };
    if width == 0 || height == 0 {
        return Err(bad(format!("image is empty ({width}x{height})")));
    }
    sanitize(path, width, height, texels)
}

fn decode_exr(bytes: &[u8]) -> Result<(usize, usize, Vec<[f32; 3]>), String> {
    use exr::prelude::*;
    // Size check on the headers before any pixel block is decompressed: the
    // exr crate allocates each block's output from the header's sizes
    // (found by fuzzing: a crafted DWAB file asked for 4.4 GB).
    let meta = exr::meta::MetaData::read_from_buffered(Cursor::new(bytes), false)
        .map_err(|e| format!("not a readable OpenEXR file ({e})"))?;
    for h in meta.headers.iter() {
        let (w, hh) = (h.layer_size.width(), h.layer_size.height());
        if w > MAX_SIDE || hh > MAX_SIDE || w.saturating_mul(hh) > MAX_TEXELS {
            return Err(format!(
                "image is {w}x{hh}; at most {MAX_SIDE} per side and {MAX_TEXELS} texels are accepted"
            ));
        }
    }
    let image = read()
        .no_deep_data()
        .largest_resolution_level()
        .rgba_channels(
            |resolution, _| {
                let (w, h) = (resolution.width(), resolution.height());
                // Refuse before allocating: the header alone sets the size.
                if w > MAX_SIDE || h > MAX_SIDE || w * h > MAX_TEXELS {
                    (w, h, Vec::new())
                } else {
                    (w, h, vec![[0.0f32; 3]; w * h])
                }
            },
            |img: &mut (usize, usize, Vec<[f32; 3]>),
             pos: Vec2<usize>,
             (r, g, b, _a): (f32, f32, f32, f32)| {
                if !img.2.is_empty() {
                    img.2[pos.y() * img.0 + pos.x()] = [r, g, b];
                }
            },
        )
        .first_valid_layer()
        .all_attributes()
        .from_buffered(Cursor::new(bytes))
        .map_err(|e| format!("not a readable OpenEXR file ({e})"))?;
    let (w, h, texels) = image.layer_data.channel_data.pixels;
    if w > MAX_SIDE || h > MAX_SIDE {
        return Err(format!(
            "image is {w}x{h}; the largest side accepted is {MAX_SIDE}"
        ));
    }
    Ok((w, h, texels))
}

fn decode_with_image(
    bytes: &[u8],
    format: image::ImageFormat,
) -> Result<(usize, usize, Vec<[f32; 3]>), String> {
    let mut reader = image::ImageReader::with_format(Cursor::new(bytes), format);
    let mut limits = image::Limits::default();
    limits.max_image_width = Some(MAX_SIDE as u32);
    limits.max_image_height = Some(MAX_SIDE as u32);
    limits.max_alloc = Some((MAX_TEXELS * 16) as u64);
    reader.limits(limits);
    let img = reader
        .decode()
        .map_err(|e| format!("not a readable {} file ({e})", format_name(format)))?;
    let (w, h) = (img.width() as usize, img.height() as usize);
    let rgb = img.into_rgb32f();
    let texels = rgb.pixels().map(|p| p.0).collect();
    Ok((w, h, texels))
}

fn sanitize(
    path: &Path,
    width: usize,
    height: usize,
    mut texels: Vec<[f32; 3]>,
) -> Result<HdrImage, ImageError> {
    let non_finite = texels.iter().flatten().filter(|x| !x.is_finite()).count();
    if non_finite > 0 {
        return Err(ImageError::NonFinite {
            path: path.to_path_buf(),
            count: non_finite,
        });
    }
    let mut clamped_negative = 0;
    for x in texels.iter_mut().flatten() {
        if *x < 0.0 {
            *x = 0.0;
            clamped_negative += 1;
        }
    }
    Ok(HdrImage {
        width,
        height,
        texels,
        clamped_negative,
    })
}

/// Reads and decodes `path`; returns the image and the file's bytes (for the
/// content hash).
pub fn read_hdr_image(path: &Path) -> Result<(HdrImage, Vec<u8>), ImageError> {
    let bytes = std::fs::read(path).map_err(|e| ImageError::Io {
        path: path.to_path_buf(),
        reason: e.to_string(),
    })?;
    Ok((decode_hdr_image(path, &bytes)?, bytes))
}

fn format_name(format: image::ImageFormat) -> &'static str {
    match format {
        image::ImageFormat::Hdr => "Radiance HDR",
        image::ImageFormat::Png => "PNG",
        _ => "image",
    }
}
