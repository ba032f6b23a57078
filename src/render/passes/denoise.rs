//! The denoise pass (docs/math.md section 12.4): with ray-traced shadows
//! and `--denoise`, the levels of the a-trous filter over the pair the
//! lighting pass wrote, each into the next pair, the last combining the
//! filtered ratio with the lighting pass's image into the HDR target;
//! nothing otherwise (the lighting pass then wrote the HDR target itself).

use super::record::fullscreen_pass;
use super::{FrameCtx, PassInfo, Res, Stamp};
use crate::gpu::barrier::{self, Access, COLOR_WRITE, SHADER_READ, UNDEFINED, subresource};
use crate::render::denoise::gpu::{DenoiseImages, DenoisePush};
use ash::vk;

pub const INFO: PassInfo = PassInfo {
    name: "denoise",
    reads: &[Res::RatioPair, Res::Gbuffer, Res::Depth],
    writes: &[Res::Hdr],
    stamp: Some(Stamp::Denoise),
};

/// A level's destination, its contents discarded, after an earlier
/// level's fragment shader read it (level 1 reads `pairs[1]`, level 2
/// writes it): the layout change waits for those reads.
const AFTER_READS: Access = (
    vk::ImageLayout::UNDEFINED,
    vk::PipelineStageFlags2::FRAGMENT_SHADER,
    vk::AccessFlags2::NONE,
);

/// # Safety
/// As [`FrameCtx::record`].
pub(super) unsafe fn record(f: &FrameCtx, cmd: vk::CommandBuffer) {
    let Some(dn) = &f.denoise else {
        return;
    };
    let (d, t, im) = (f.d, f.t, dn.images);
    let color = subresource(vk::ImageAspectFlags::COLOR);
    // SAFETY: the caller's contract.
    unsafe {
        // Read by the levels, and left so for the next frame's accumulation
        // whether they run or not.
        for img in [&im.lit, &im.pairs[0][0], &im.pairs[0][1]] {
            barrier::transition(d, cmd, img.raw, color, COLOR_WRITE, SHADER_READ);
        }
        if !dn.filter {
            // Nothing reads the image: the tonemap pass finds the target
            // in the layout it expects, its contents undefined.
            barrier::transition(d, cmd, t.hdr.raw, color, UNDEFINED, COLOR_WRITE);
            return;
        }
        for i in 0..dn.levels {
            let last = i + 1 == dn.levels;
            let push = DenoisePush {
                clip_to_camera: dn.clip_to_camera,
                step: [1 << i, dn.mixed as i32, 0, 0],
            };
            let dst = &im.pairs[DenoiseImages::destination(i)];
            let targets = if last {
                vec![&t.hdr]
            } else {
                vec![&dst[0], &dst[1]]
            };
            for img in &targets {
                barrier::transition(d, cmd, img.raw, color, AFTER_READS, COLOR_WRITE);
            }
            fullscreen_pass(
                d,
                cmd,
                &targets,
                if last { dn.last } else { dn.level },
                im.sets[i as usize],
                t.hdr.rect(),
                Some(bytemuck::bytes_of(&push)),
                None,
            );
            if !last {
                for img in &targets {
                    barrier::transition(d, cmd, img.raw, color, COLOR_WRITE, SHADER_READ);
                }
            }
        }
    }
}
