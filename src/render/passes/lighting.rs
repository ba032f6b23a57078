//! The lighting pass: fullscreen, the closed forms per pixel from the
//! G-buffer (`shaders/lighting.frag` in the frame's variant), into linear
//! HDR radiance or, fused, display values in the LDR image; and the AOVs
//! (what it read, decoded) when the frame reads the G-buffer back.

use super::record::fullscreen_pass;
use super::{FrameCtx, PassInfo, Res, Stamp};
use crate::gpu::Image;
use crate::gpu::barrier::{self, COLOR_WRITE, UNDEFINED, subresource};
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
    writes: &[Res::Hdr, Res::Ldr, Res::Aov],
    stamp: Some(Stamp::Lighting),
};

/// # Safety
/// As [`FrameCtx::record`].
pub(super) unsafe fn record(f: &FrameCtx, cmd: vk::CommandBuffer) {
    let t = f.t;
    let main = if f.variant.fused_tonemap {
        &t.ldr
    } else {
        &t.hdr
    };
    let targets: Vec<&Image> = std::iter::once(main).chain(f.aovs()).collect();
    let color = subresource(vk::ImageAspectFlags::COLOR);
    // SAFETY: the caller's contract.
    // Accumulation: the HDR target holds the mean of k frames; this one
    // blends in with weight 1/(k + 1), kept from the access it was left in.
    let blend = f.variant.accumulate.then(|| match f.accumulated {
        Some((k, _)) => (true, 1.0 / (k as f32 + 1.0)),
        None => (false, 1.0),
    });
    unsafe {
        for (i, img) in targets.iter().enumerate() {
            let from = match f.accumulated {
                Some((_, access)) if i == 0 && f.variant.accumulate => access,
                _ => UNDEFINED,
            };
            barrier::transition(f.d, cmd, img.raw, color, from, COLOR_WRITE);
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
