//! glTF textures: samplers, images (decoded, checked, mipmapped) as sRGB
//! colour or linear data.

use super::inputs::{decode_base64, percent_decode, read_file};
use super::{MAX_TEXTURE_SIDE, invalid};
use crate::scene::{SamplerDesc, SceneError, Texture, Wrap};
use std::path::Path;

pub(super) fn sampler_desc(s: gltf::texture::Sampler) -> SamplerDesc {
    use gltf::texture::{MagFilter, MinFilter, WrappingMode};
    let wrap = |w: WrappingMode| match w {
        WrappingMode::Repeat => Wrap::Repeat,
        WrappingMode::ClampToEdge => Wrap::ClampToEdge,
        WrappingMode::MirroredRepeat => Wrap::MirroredRepeat,
    };
    let (min_linear, mip_linear) = match s.min_filter() {
        Some(MinFilter::Nearest) => (false, None),
        Some(MinFilter::Linear) => (true, None),
        Some(MinFilter::NearestMipmapNearest) => (false, Some(false)),
        Some(MinFilter::LinearMipmapNearest) => (true, Some(false)),
        Some(MinFilter::NearestMipmapLinear) => (false, Some(true)),
        Some(MinFilter::LinearMipmapLinear) | None => (true, Some(true)),
    };
    SamplerDesc {
        wrap_s: wrap(s.wrap_s()),
        wrap_t: wrap(s.wrap_t()),
        mag_linear: !matches!(s.mag_filter(), Some(MagFilter::Nearest)),
        min_linear,
        mip_linear,
    }
}

/// Decodes texture `tex` (PNG or JPEG from a buffer view, a data URI or a
/// file next to the model) as sRGB colour (`srgb`) or linear data.
pub(super) fn load_texture(
    path: &Path,
    base: &Path,
    tex: &gltf::Texture,
    buffers: &[Vec<u8>],
    srgb: bool,
) -> Result<Texture, SceneError> {
    let what = format!("texture {}", tex.index());
    let bytes: Vec<u8> = match tex.source().source() {
        gltf::image::Source::View { view, .. } => {
            let buf = &buffers[view.buffer().index()];
            let end = view.offset() as u64 + view.length() as u64;
            if end > buf.len() as u64 {
                return Err(invalid(
                    path,
                    format!(
                        "{what}: image buffer view {} ends past its buffer",
                        view.index()
                    ),
                ));
            }
            buf[view.offset()..end as usize].to_vec()
        }
        gltf::image::Source::Uri { uri, .. } => {
            if let Some(rest) = uri.strip_prefix("data:") {
                let (_, b64) = rest.split_once(";base64,").ok_or_else(|| {
                    invalid(path, format!("{what}: only base64 data URIs are supported"))
                })?;
                decode_base64(b64)
                    .ok_or_else(|| invalid(path, format!("{what}: malformed base64 data URI")))?
            } else {
                let file = base.join(percent_decode(uri));
                read_file(&file).map_err(|e| invalid(path, format!("{what} ({uri}): {e}")))?
            }
        }
    };
    let reader = image::ImageReader::new(std::io::Cursor::new(&bytes))
        .with_guessed_format()
        .map_err(|e| invalid(path, format!("{what}: {e}")))?;
    let (w, h) = reader.into_dimensions().map_err(|e| {
        invalid(
            path,
            format!("{what}: not a readable PNG or JPEG image ({e})"),
        )
    })?;
    if w == 0 || h == 0 || w > MAX_TEXTURE_SIDE || h > MAX_TEXTURE_SIDE {
        return Err(invalid(
            path,
            format!(
                "{what} is {w}x{h}; textures of 1..={MAX_TEXTURE_SIDE} texels per side are supported"
            ),
        ));
    }
    let img = image::load_from_memory(&bytes).map_err(|e| {
        invalid(
            path,
            format!("{what}: not a readable PNG or JPEG image ({e})"),
        )
    })?;
    let rgba = img.to_rgba8();
    let name = format!("{} {what}", path.display());
    Ok(Texture::with_encoding(
        name,
        w,
        h,
        rgba.into_raw(),
        sampler_desc(tex.sampler()),
        srgb,
    ))
}
