//! The tonemap pass: the display transform (exposure, operator, sRGB) of
//! the HDR image into the LDR one; nothing when the lighting pass fused it.

use super::record::fullscreen_pass;
use super::{FrameCtx, PassInfo, Res, Stamp};
use crate::gpu::barrier::{self, COLOR_WRITE, SHADER_READ, UNDEFINED, subresource};
use ash::vk;

pub const INFO: PassInfo = PassInfo {
    name: "tonemap",
    reads: &[Res::Hdr],
    writes: &[Res::Ldr],
    stamp: Some(Stamp::Tonemap),
};

/// The tonemap pass's push constants (`shaders/tonemap.frag`).
#[repr(C)]
#[derive(Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
struct TonemapPush {
    /// x: the linear exposure scale `2^EV`.
    exposure: [f32; 4],
    /// x: the operator's `TONEMAP_*` id.
    op: [i32; 4],
}

pub(in crate::render) const PUSH_BYTES: u32 = std::mem::size_of::<TonemapPush>() as u32;
const _: () = assert!(PUSH_BYTES == 32);

/// # Safety
/// As [`FrameCtx::record`].
pub(super) unsafe fn record(f: &FrameCtx, cmd: vk::CommandBuffer) {
    if f.variant.fused_tonemap {
        return;
    }
    let t = f.t;
    let color = subresource(vk::ImageAspectFlags::COLOR);
    let s = f.settings;
    let push = TonemapPush {
        exposure: [2f32.powf(s.exposure_ev), 0.0, 0.0, 0.0],
        op: [s.tonemap.id() as i32, 0, 0, 0],
    };
    // SAFETY: the caller's contract.
    unsafe {
        barrier::transition(f.d, cmd, t.hdr.raw, color, COLOR_WRITE, SHADER_READ);
        barrier::transition(f.d, cmd, t.ldr.raw, color, UNDEFINED, COLOR_WRITE);
        fullscreen_pass(
            f.d,
            cmd,
            &[&t.ldr],
            f.tonemap_pipeline,
            f.sets.tonemap,
            t.hdr.rect(),
            Some(bytemuck::bytes_of(&push)),
            None,
        );
    }
}
