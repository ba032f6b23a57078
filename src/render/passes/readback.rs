//! The readback pass: copies of what the caller asked for (the AOVs, the
//! HDR image, the LDR image) into host-visible buffers, the preview's
//! commands (a blit of the LDR image into its swapchain image), and the
//! barrier that makes the copies visible to the host.

use super::{FrameCtx, PassInfo, PresentFn, Res};
use crate::gpu::barrier::{self, COLOR_WRITE, SHADER_READ, TRANSFER_SRC, subresource};
use crate::gpu::{Buffer, Image};
use ash::vk;

pub const INFO: PassInfo = PassInfo {
    name: "readback",
    reads: &[Res::Hdr, Res::Ldr, Res::Aov, Res::RatioPair],
    writes: &[Res::Readback, Res::Swapchain],
    stamp: None,
};

/// # Safety
/// As [`FrameCtx::record`].
pub(super) unsafe fn record(f: &FrameCtx, cmd: vk::CommandBuffer, present: Option<PresentFn>) {
    let (d, t, s) = (f.d, f.t, f.settings);
    let color = subresource(vk::ImageAspectFlags::COLOR);
    // Every target has the frame's size.
    let region = [t.hdr.whole_copy()];
    let copy = |img: &Image, buf: &Buffer, from| {
        // SAFETY: the caller's contract.
        unsafe {
            barrier::transition(d, cmd, img.raw, color, from, TRANSFER_SRC);
            d.cmd_copy_image_to_buffer(
                cmd,
                img.raw,
                vk::ImageLayout::TRANSFER_SRC_OPTIMAL,
                buf.raw,
                &region,
            );
        }
    };
    if s.readback.gbuffer {
        let bufs = t.readback_gbuffer.as_ref().expect("ensured");
        for (img, buf) in f.aovs().into_iter().zip(bufs) {
            copy(img, buf, COLOR_WRITE);
        }
    }
    // The denoiser's input pair with the AOVs, left as the next frame's
    // accumulation expects it.
    if let (Some(dn), true) = (&f.denoise, s.readback.gbuffer) {
        let bufs = dn.images.readback.as_ref().expect("ensured with the AOVs");
        for (img, buf) in dn.images.pairs[0].iter().zip(bufs) {
            copy(img, buf, SHADER_READ);
            // SAFETY: the caller's contract.
            unsafe { barrier::transition(d, cmd, img.raw, color, TRANSFER_SRC, SHADER_READ) };
        }
    }
    if s.readback.hdr {
        copy(
            &t.hdr,
            t.readback_hdr.as_ref().expect("ensured"),
            SHADER_READ,
        );
    }
    // SAFETY: the caller's contract.
    unsafe {
        if s.readback.ldr || present.is_some() {
            barrier::transition(d, cmd, t.ldr.raw, color, COLOR_WRITE, TRANSFER_SRC);
        }
        if s.readback.ldr {
            d.cmd_copy_image_to_buffer(
                cmd,
                t.ldr.raw,
                vk::ImageLayout::TRANSFER_SRC_OPTIMAL,
                t.readback_ldr.as_ref().expect("ensured").raw,
                &region,
            );
        }
        if let Some(rec) = present {
            rec(cmd, &t.ldr);
        }
        barrier::transfer_to_host(d, cmd);
    }
}
