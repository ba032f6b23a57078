//! A frame is passes: [`shadow`] -> [`gbuffer`] -> [`lighting`] ->
//! [`denoise`] -> [`tonemap`] -> [`readback`], one file each, each declaring what it reads
//! and writes ([`PassInfo`], checked for order by the tests) and recording
//! itself from one [`FrameCtx`]. [`FrameCtx::record`] is the frame: the
//! passes in order, a named timestamp ([`Stamp`]) after each.
//! [`record`] holds what they record with (attachments, the fullscreen draw).

mod denoise;
mod gbuffer;
mod lighting;
mod readback;
mod record;
mod shadow;
mod tonemap;

pub(in crate::render) use record::{
    DrawPush, color_attachment, depth_attachment, fullscreen_pass, viewport,
};
pub(in crate::render) use tonemap::PUSH_BYTES as TONEMAP_PUSH_BYTES;

use super::denoise::gpu::DenoiseImages;
use super::frame_data::FrameSets;
use super::scene_gpu::SceneGpu;
use super::shadow::{ShadowAtlas, ShadowCaster};
use super::targets::Targets;
use super::{RenderSettings, Timings, Variant};
use crate::gpu::{Image, Pipeline};
use ash::vk;

/// The preview's commands, recorded after the readback copies with the
/// LDR image in `TRANSFER_SRC_OPTIMAL`.
pub(in crate::render) type PresentFn<'a> = &'a mut dyn FnMut(vk::CommandBuffer, &Image);

/// What a pass reads or writes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Res {
    /// Uploaded before the frame: vertices and indices, material records,
    /// textures, the light buffer, the environment method's data, the
    /// background cube, the frame block, the BVH (ray-traced shadows).
    Geometry,
    Materials,
    Textures,
    Lights,
    EnvData,
    Background,
    FrameData,
    Bvh,
    /// Made by the passes.
    ShadowCubes,
    Gbuffer,
    Depth,
    /// The stochastically shadowed terms with and without their ratios
    /// (ray-traced shadows with `--denoise`).
    RatioPair,
    Hdr,
    Ldr,
    Aov,
    /// The host-visible copies and the preview's swapchain image.
    Readback,
    Swapchain,
}

impl Res {
    /// Uploaded before any pass runs.
    pub fn uploaded(self) -> bool {
        matches!(
            self,
            Res::Geometry
                | Res::Materials
                | Res::Textures
                | Res::Lights
                | Res::EnvData
                | Res::Background
                | Res::FrameData
                | Res::Bvh
        )
    }
}

/// A pass's declaration: its name, what it reads and writes, and the
/// timestamp written after it (`None`: the last, untimed).
#[derive(Clone, Copy, Debug)]
pub struct PassInfo {
    pub name: &'static str,
    pub reads: &'static [Res],
    pub writes: &'static [Res],
    pub stamp: Option<Stamp>,
}

/// The passes of a frame, in recording order.
pub const PASSES: [PassInfo; 6] = [
    shadow::INFO,
    gbuffer::INFO,
    lighting::INFO,
    denoise::INFO,
    tonemap::INFO,
    readback::INFO,
];

/// The frame's timestamp slots: the start, then one after each timed pass.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Stamp {
    Start,
    Shadow,
    Gbuffer,
    Lighting,
    Denoise,
    Tonemap,
}

impl Stamp {
    /// Slots in the query pool.
    pub const COUNT: u32 = 6;

    pub fn slot(self) -> u32 {
        self as u32
    }

    /// Pass times from the slots' nanoseconds.
    pub fn timings(ns: &[f64]) -> Timings {
        let t = |s: Stamp| ns[s.slot() as usize];
        let ms = |a: Stamp, b: Stamp| (t(b) - t(a)) * 1e-6;
        Timings {
            shadow_ms: ms(Stamp::Start, Stamp::Shadow),
            gbuffer_ms: ms(Stamp::Shadow, Stamp::Gbuffer),
            lighting_ms: ms(Stamp::Gbuffer, Stamp::Lighting),
            denoise_ms: ms(Stamp::Lighting, Stamp::Denoise),
            tonemap_ms: ms(Stamp::Denoise, Stamp::Tonemap),
            total_ms: ms(Stamp::Start, Stamp::Tonemap),
        }
    }
}

/// Everything the passes of one frame record with, borrowed for the
/// recording (every object outlives the submission, which is waited on).
pub(in crate::render) struct FrameCtx<'a> {
    pub d: &'a ash::Device,
    pub t: &'a Targets,
    pub scene: &'a SceneGpu,
    pub sets: &'a FrameSets,
    pub atlas: &'a ShadowAtlas,
    pub casters: &'a [ShadowCaster],
    pub shadow_pipeline: &'a Pipeline,
    pub gbuffer_pipeline: &'a Pipeline,
    pub lighting_pipeline: &'a Pipeline,
    pub tonemap_pipeline: &'a Pipeline,
    pub variant: Variant,
    pub settings: &'a RenderSettings,
    pub world_to_clip: [f32; 16],
    pub queries: vk::QueryPool,
    /// With accumulation: the frames already averaged in the HDR target
    /// and the access it was left in (`None`: none, the pass clears it).
    pub accumulated: Option<(u32, crate::gpu::barrier::Access)>,
    /// With a denoised frame: its pipelines, images and levels.
    pub denoise: Option<DenoiseCtx<'a>>,
}

/// What the denoise pass records with.
pub(in crate::render) struct DenoiseCtx<'a> {
    pub level: &'a Pipeline,
    pub last: &'a Pipeline,
    pub images: &'a DenoiseImages,
    pub levels: u32,
    /// The frame block's `clip_to_camera` (the guides' positions).
    pub clip_to_camera: [f32; 16],
    /// Whether the levels run (the lighting pass writes the inputs always).
    pub filter: bool,
    /// Whether the pair averages more than one jittered sample (silhouette
    /// pixels then keep their own ratio).
    pub mixed: bool,
}

impl FrameCtx<'_> {
    /// The AOV targets the lighting pass writes in this frame.
    fn aovs(&self) -> Vec<&Image> {
        match (&self.t.aov, self.variant.aov) {
            (Some(a), true) => a.iter().collect(),
            _ => Vec::new(),
        }
    }

    /// Records the frame into `cmd`: the passes in order with a timestamp
    /// after each; `present` (the preview's commands) after the readback
    /// copies, with the LDR image in `TRANSFER_SRC_OPTIMAL`.
    ///
    /// # Safety
    /// `cmd` must be recording; every object in `self` must outlive the
    /// submission.
    pub unsafe fn record(&self, cmd: vk::CommandBuffer, present: Option<PresentFn>) {
        let stamp = |s: Stamp| {
            // SAFETY: the caller's contract.
            unsafe {
                self.d.cmd_write_timestamp2(
                    cmd,
                    vk::PipelineStageFlags2::ALL_COMMANDS,
                    self.queries,
                    s.slot(),
                )
            }
        };
        // SAFETY: the caller's contract.
        unsafe {
            self.d
                .cmd_reset_query_pool(cmd, self.queries, 0, Stamp::COUNT);
            stamp(Stamp::Start);
            shadow::record(self, cmd);
            stamp(Stamp::Shadow);
            gbuffer::record(self, cmd);
            stamp(Stamp::Gbuffer);
            lighting::record(self, cmd);
            stamp(Stamp::Lighting);
            denoise::record(self, cmd);
            stamp(Stamp::Denoise);
            tonemap::record(self, cmd);
            stamp(Stamp::Tonemap);
            readback::record(self, cmd, present);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_pass_reads_what_an_upload_or_an_earlier_pass_wrote() {
        let mut written: Vec<Res> = Vec::new();
        for p in PASSES {
            for r in p.reads {
                assert!(
                    r.uploaded() || written.contains(r),
                    "{} reads {r:?} before any pass writes it",
                    p.name
                );
            }
            written.extend(p.writes);
        }
    }

    #[test]
    fn every_intermediate_is_read_later_and_the_stamps_follow_the_passes() {
        let outputs = [Res::Hdr, Res::Ldr, Res::Aov, Res::Readback, Res::Swapchain];
        for (i, p) in PASSES.iter().enumerate() {
            for w in p.writes.iter().filter(|w| !outputs.contains(w)) {
                assert!(
                    PASSES[i + 1..].iter().any(|q| q.reads.contains(w)),
                    "{} writes {w:?}, which no later pass reads",
                    p.name
                );
            }
        }
        let stamps: Vec<Stamp> = PASSES.iter().filter_map(|p| p.stamp).collect();
        assert_eq!(
            stamps,
            [
                Stamp::Shadow,
                Stamp::Gbuffer,
                Stamp::Lighting,
                Stamp::Denoise,
                Stamp::Tonemap
            ]
        );
        assert_eq!(Stamp::COUNT as usize, stamps.len() + 1);
    }
}
