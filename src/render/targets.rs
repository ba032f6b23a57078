//! The render targets of one image size (G-buffer, depth, HDR, LDR, AOVs) and the
//! host-visible buffers that read them back, recreated only on resize.

use super::RenderError;
use crate::gpu::{Buffer, Gpu, Image};
use ash::vk;
use gpu_allocator::MemoryLocation;
use std::sync::Arc;

/// G-buffer formats, in binding order: the octahedral shading and
/// geometric normals, albedo and occlusion, specular colour and
/// shininess, emission. A frame writes the last two only if its scene
/// needs them: 16 bytes a pixel besides depth, plus 8 with a specular term
/// and 8 with emission ([`gbuffer_bytes`]).
pub const GBUF_FORMATS: [vk::Format; 4] = [
    vk::Format::R16G16B16A16_SNORM,
    vk::Format::R16G16B16A16_UNORM,
    vk::Format::R16G16B16A16_SFLOAT,
    vk::Format::R16G16B16A16_SFLOAT,
];
/// Bytes a texel of the G-buffer formats takes.
const fn texel_bytes(f: vk::Format) -> u32 {
    match f {
        vk::Format::R16G16B16A16_SNORM
        | vk::Format::R16G16B16A16_UNORM
        | vk::Format::R16G16B16A16_SFLOAT => 8,
        _ => panic!("not a G-buffer format"),
    }
}

/// G-buffer bytes a pixel (besides the 4-byte depth) for a frame with or
/// without the specular and emission targets.
pub const fn gbuffer_bytes(specular: bool, emissive: bool) -> u32 {
    texel_bytes(GBUF_FORMATS[0])
        + texel_bytes(GBUF_FORMATS[1])
        + if specular {
            texel_bytes(GBUF_FORMATS[2])
        } else {
            0
        }
        + if emissive {
            texel_bytes(GBUF_FORMATS[3])
        } else {
            0
        }
}

pub const DEPTH_FORMAT: vk::Format = vk::Format::D32_SFLOAT;
pub const HDR_FORMAT: vk::Format = vk::Format::R32G32B32A32_SFLOAT;
pub const LDR_FORMAT: vk::Format = vk::Format::R8G8B8A8_UNORM;
/// The AOVs the lighting pass writes when asked (position, normal,
/// albedo, specular: what it read, decoded).
pub const AOV_FORMAT: vk::Format = vk::Format::R32G32B32A32_SFLOAT;

/// G-buffer attachments in binding order.
pub const GBUF_NAMES: [&str; 4] = [
    "gbuffer normal",
    "gbuffer albedo",
    "gbuffer specular",
    "gbuffer emission",
];

/// AOV attachments (lighting locations 1..5).
pub const AOV_NAMES: [&str; 5] = [
    "aov position",
    "aov normal",
    "aov albedo",
    "aov specular",
    "aov emission",
];

pub(super) struct Targets {
    pub width: u32,
    pub height: u32,
    pub gbuffer: [Image; 4],
    /// Reversed-Z depth, sampled by lighting (position reconstruction).
    pub depth: Image,
    pub hdr: Image,
    pub ldr: Image,
    /// The AOV targets, made on first use at this size.
    pub aov: Option<[Image; 5]>,
    /// Read-back buffers, made on first use at this size: AOVs (5), HDR, LDR.
    pub readback_gbuffer: Option<[Buffer; 5]>,
    pub readback_hdr: Option<Buffer>,
    pub readback_ldr: Option<Buffer>,
}

impl Targets {
    pub fn new(gpu: &Arc<Gpu>, width: u32, height: u32) -> Result<Targets, RenderError> {
        let usage = vk::ImageUsageFlags::COLOR_ATTACHMENT
            | vk::ImageUsageFlags::SAMPLED
            | vk::ImageUsageFlags::TRANSFER_SRC;
        let color = vk::ImageAspectFlags::COLOR;
        let img = |name: &str, format| Image::new(gpu, name, width, height, format, usage, color);
        let [a, b, c, e] = GBUF_NAMES;
        let [fa, fb, fc, fe] = GBUF_FORMATS;
        Ok(Targets {
            width,
            height,
            gbuffer: [img(a, fa)?, img(b, fb)?, img(c, fc)?, img(e, fe)?],
            depth: Image::new(
                gpu,
                "gbuffer depth",
                width,
                height,
                DEPTH_FORMAT,
                vk::ImageUsageFlags::DEPTH_STENCIL_ATTACHMENT | vk::ImageUsageFlags::SAMPLED,
                vk::ImageAspectFlags::DEPTH,
            )?,
            hdr: img("hdr", HDR_FORMAT)?,
            ldr: img("ldr", LDR_FORMAT)?,
            aov: None,
            readback_gbuffer: None,
            readback_hdr: None,
            readback_ldr: None,
        })
    }

    fn readback(gpu: &Arc<Gpu>, name: &str, bytes: u64) -> Result<Buffer, RenderError> {
        Ok(Buffer::new(
            gpu,
            name,
            bytes,
            vk::BufferUsageFlags::TRANSFER_DST,
            MemoryLocation::GpuToCpu,
        )?)
    }

    /// Makes the read-back buffers a frame asks for (once per size).
    pub fn ensure_readback(
        &mut self,
        gpu: &Arc<Gpu>,
        what: super::Readback,
    ) -> Result<(), RenderError> {
        let px = self.width as u64 * self.height as u64;
        if what.gbuffer && self.aov.is_none() {
            let usage = vk::ImageUsageFlags::COLOR_ATTACHMENT | vk::ImageUsageFlags::TRANSFER_SRC;
            let img = |name: &str| {
                Image::new(
                    gpu,
                    name,
                    self.width,
                    self.height,
                    AOV_FORMAT,
                    usage,
                    vk::ImageAspectFlags::COLOR,
                )
            };
            self.aov = Some([
                img(AOV_NAMES[0])?,
                img(AOV_NAMES[1])?,
                img(AOV_NAMES[2])?,
                img(AOV_NAMES[3])?,
                img(AOV_NAMES[4])?,
            ]);
        }
        if what.gbuffer && self.readback_gbuffer.is_none() {
            let rb = |i: usize| Self::readback(gpu, &format!("readback {}", AOV_NAMES[i]), px * 16);
            self.readback_gbuffer = Some([rb(0)?, rb(1)?, rb(2)?, rb(3)?, rb(4)?]);
        }
        if what.hdr && self.readback_hdr.is_none() {
            self.readback_hdr = Some(Self::readback(gpu, "readback hdr", px * 16)?);
        }
        if what.ldr && self.readback_ldr.is_none() {
            self.readback_ldr = Some(Self::readback(gpu, "readback ldr", px * 4)?);
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_gbuffer_sizes_the_docs_quote_are_the_formats() {
        // README/docs/rendering.md: "16 bytes a pixel besides depth, plus 8
        // with a specular term and 8 with emission".
        assert_eq!(gbuffer_bytes(false, false), 16);
        assert_eq!(gbuffer_bytes(true, false), 24);
        assert_eq!(gbuffer_bytes(true, true), 32);
    }
}
