//! The lighting pass: fullscreen, the closed forms per pixel from the
//! G-buffer (`shaders/lighting.frag` in the frame's variant), into linear
//! HDR radiance or, fused, display values in the LDR image; and the AOVs
//! (what it read, decoded) when the frame reads the G-buffer back.

use super::record::fullscreen_pass;
use super::{FrameCtx, PassInfo, Res, Stamp};
use crate::gpu::Image;
use crate::gpu::barrier::{self, COLOR_BLEND, COLOR_WRITE, UNDEFINED, subresource};
use ash::vk;

pub const INFO: PassInfo = PassInfo {
    name: "lighting",
    reads: &[
        Res::Gbuffer,
        Res::Depth,
        Res::ShadowCubes,
        Res::Lights,
        Res::EnvData,
        Res::Background,
        Res::FrameData,
        Res::Bvh,
    ],
    writes: &[Res::Hdr, Res::Ldr, Res::Aov, Res::RatioPair],
    stamp: Some(Stamp::Lighting),
};

/// # Safety
/// As [`FrameCtx::record`].
pub(super) unsafe fn record(f: &FrameCtx, cmd: vk::CommandBuffer) {
    let t = f.t;
    // With the denoiser the image and the pair go to its inputs (after
    // the AOVs, as the shader's locations are), which it reads back into
    // the HDR target.
    let main = match (&f.denoise, f.variant.fused_tonemap) {
        (Some(dn), _) => &dn.images.lit,
        (None, true) => &t.ldr,
        (None, false) => &t.hdr,
    };
    let mut targets: Vec<&Image> = std::iter::once(main).chain(f.aovs()).collect();
    // The attachments that accumulate: the image, and the pair if any.
    let mut accumulating = 1u32;
    if let Some(dn) = &f.denoise {
        accumulating |= 3 << targets.len();
        targets.extend(&dn.images.pairs[0]);
    }
    let color = subresource(vk::ImageAspectFlags::COLOR);
    // SAFETY: the caller's contract.
    // Accumulation: the HDR target holds the mean of k frames; this one
    // blends in with weight 1/(k + 1), kept from the access it was left in.
    let blend = f.variant.accumulate.then(|| match f.accumulated {
        Some((k, _)) => (accumulating, 1.0 / (k as f32 + 1.0)),
        None => (0, 1.0),
    });
    unsafe {
        for (i, img) in targets.iter().enumerate() {
            // A loaded target is blended into: read as well as written.
            let (from, to) = match f.accumulated {
                Some((_, access)) if accumulating & (1 << i) != 0 && f.variant.accumulate => {
                    (access, COLOR_BLEND)
                }
                _ => (UNDEFINED, COLOR_WRITE),
            };
            barrier::transition(f.d, cmd, img.raw, color, from, to);
        }
        fullscreen_pass(
            f.d,
            cmd,
            &targets,
            f.lighting_pipeline,
            f.sets.lighting,
            t.hdr.rect(),
            None,
            blend,
        );
    }
}
