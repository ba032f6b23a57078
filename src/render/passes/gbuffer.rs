//! The G-buffer pass: every draw into the G-buffer targets the frame
//! uses (normal, albedo + occlusion; specular + shininess with a specular
//! material, emission with an emissive one) and the reversed-Z depth;
//! then every target and the depth are made readable by the lighting pass.

use super::record::{DrawPush, begin_pass, color_attachment, gbuffer_depth_attachment};
use super::{FrameCtx, PassInfo, Res, Stamp};
use crate::gpu::Pipeline;
use crate::gpu::barrier::{self, COLOR_WRITE, DEPTH_WRITE, SHADER_READ, UNDEFINED, subresource};
use crate::render::layout::MATERIAL_VEC4S;
use crate::render::scene_gpu::SceneGpu;
use crate::render::shaders::gbuffer_channels;
use crate::render::targets::Targets;
use ash::vk;

pub const INFO: PassInfo = PassInfo {
    name: "gbuffer",
    reads: &[Res::Geometry, Res::Materials, Res::Textures],
    writes: &[Res::Gbuffer, Res::Depth],
    stamp: Some(Stamp::Gbuffer),
};

/// # Safety
/// As [`FrameCtx::record`].
pub(super) unsafe fn record(f: &FrameCtx, cmd: vk::CommandBuffer) {
    let (d, t) = (f.d, f.t);
    let color = subresource(vk::ImageAspectFlags::COLOR);
    let depth = subresource(vk::ImageAspectFlags::DEPTH);
    // Without a specular (emissive) material the pass writes no specular
    // (emission) channel; every target is transitioned all the same, since
    // the lighting set binds them all.
    let channels = gbuffer_channels(f.variant.specular, f.variant.emissive);
    // SAFETY: the caller's contract.
    unsafe {
        for img in &t.gbuffer {
            barrier::transition(d, cmd, img.raw, color, UNDEFINED, COLOR_WRITE);
        }
        barrier::transition(d, cmd, t.depth.raw, depth, UNDEFINED, DEPTH_WRITE);
        draws(
            d,
            cmd,
            t,
            &channels,
            f.scene,
            &f.sets.draws,
            f.gbuffer_pipeline,
            f.world_to_clip,
        );
        for img in &t.gbuffer {
            barrier::transition(d, cmd, img.raw, color, COLOR_WRITE, SHADER_READ);
        }
        barrier::transition(d, cmd, t.depth.raw, depth, DEPTH_WRITE, SHADER_READ);
    }
}

/// Every draw with the offset of its material record in push constants,
/// into the G-buffer targets `channels` (indices into [`Targets::gbuffer`]).
#[allow(clippy::too_many_arguments)]
unsafe fn draws(
    d: &ash::Device,
    cmd: vk::CommandBuffer,
    t: &Targets,
    channels: &[usize],
    g: &SceneGpu,
    sets: &[vk::DescriptorSet],
    pipeline: &Pipeline,
    world_to_clip: [f32; 16],
) {
    let attachments: Vec<vk::RenderingAttachmentInfo> = channels
        .iter()
        .map(|&i| color_attachment(t.gbuffer[i].view, [0.0; 4]))
        .collect();
    let depth_att = gbuffer_depth_attachment(t.depth.view);
    // SAFETY: the caller records into a command buffer in the recording
    // state and keeps every object alive until the submission completes.
    unsafe {
        begin_pass(
            d,
            cmd,
            t.hdr.rect(),
            &attachments,
            Some(&depth_att),
            pipeline,
        );
        d.cmd_bind_vertex_buffers(cmd, 0, &[g.vertices.raw], &[0]);
        d.cmd_bind_index_buffer(cmd, g.indices.raw, 0, vk::IndexType::UINT32);
        for ((first, count, object), set) in g.draws.iter().zip(sets) {
            d.cmd_bind_descriptor_sets(
                cmd,
                vk::PipelineBindPoint::GRAPHICS,
                pipeline.layout,
                0,
                &[*set],
                &[],
            );
            let push = DrawPush {
                world_to_clip,
                extra: [(*object * MATERIAL_VEC4S as usize) as f32, 0.0, 0.0, 0.0],
            };
            d.cmd_push_constants(
                cmd,
                pipeline.layout,
                vk::ShaderStageFlags::VERTEX | vk::ShaderStageFlags::FRAGMENT,
                0,
                bytemuck::bytes_of(&push),
            );
            d.cmd_draw_indexed(cmd, *count, 1, *first, 0, 0);
        }
        d.cmd_end_rendering(cmd);
    }
}
