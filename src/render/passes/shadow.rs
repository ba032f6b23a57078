//! The shadow pass: per shadow-casting light, six faces of distances from
//! its centre ([`crate::render::shadow::ShadowAtlas`]); with no caster,
//! only the atlas's layout for the lighting pass's binding.

use super::{FrameCtx, PassInfo, Res, Stamp};
use ash::vk;

pub const INFO: PassInfo = PassInfo {
    name: "shadow",
    reads: &[Res::Geometry, Res::Lights],
    writes: &[Res::ShadowCubes],
    stamp: Some(Stamp::Shadow),
};

/// # Safety
/// As [`FrameCtx::record`].
pub(super) unsafe fn record(f: &FrameCtx, cmd: vk::CommandBuffer) {
    // SAFETY: the caller's contract.
    unsafe {
        f.atlas
            .record(f.d, cmd, f.shadow_pipeline, f.scene, f.casters)
    }
}
