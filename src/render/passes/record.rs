//! What the passes record with: attachments, the viewport, the per-draw
//! push constants, and the fullscreen-triangle draw (lighting, tonemap,
//! the probe).

use crate::gpu::{Image, Pipeline};
use ash::vk;

/// Per-draw push constants of the G-buffer and shadow passes: the
/// view-projection, then the first vec4 of the draw's material record
/// (G-buffer, in x) or the light's centre (shadow, xyz).
#[repr(C)]
#[derive(Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
pub(in crate::render) struct DrawPush {
    pub world_to_clip: [f32; 16],
    pub extra: [f32; 4],
}

const _: () = assert!(std::mem::size_of::<DrawPush>() == 80);

/// A colour attachment cleared to `clear` and stored.
pub(in crate::render) fn color_attachment(
    view: vk::ImageView,
    clear: [f32; 4],
) -> vk::RenderingAttachmentInfo<'static> {
    vk::RenderingAttachmentInfo::default()
        .image_view(view)
        .image_layout(vk::ImageLayout::COLOR_ATTACHMENT_OPTIMAL)
        .load_op(vk::AttachmentLoadOp::CLEAR)
        .store_op(vk::AttachmentStoreOp::STORE)
        .clear_value(vk::ClearValue {
            color: vk::ClearColorValue { float32: clear },
        })
}

/// A depth attachment cleared to 1 (far, for a `LESS` test) and not
/// stored: depth only orders the shadow pass's fragments.
pub(in crate::render) fn depth_attachment(
    view: vk::ImageView,
) -> vk::RenderingAttachmentInfo<'static> {
    vk::RenderingAttachmentInfo::default()
        .image_view(view)
        .image_layout(vk::ImageLayout::DEPTH_ATTACHMENT_OPTIMAL)
        .load_op(vk::AttachmentLoadOp::CLEAR)
        .store_op(vk::AttachmentStoreOp::DONT_CARE)
        .clear_value(vk::ClearValue {
            depth_stencil: vk::ClearDepthStencilValue {
                depth: 1.0,
                stencil: 0,
            },
        })
}

/// The G-buffer's depth: reversed Z (cleared to 0, the far plane, for a
/// `GREATER` test) and stored, since lighting reconstructs position from it.
pub(in crate::render) fn gbuffer_depth_attachment(
    view: vk::ImageView,
) -> vk::RenderingAttachmentInfo<'static> {
    depth_attachment(view)
        .store_op(vk::AttachmentStoreOp::STORE)
        .clear_value(vk::ClearValue {
            depth_stencil: vk::ClearDepthStencilValue {
                depth: 0.0,
                stencil: 0,
            },
        })
}

/// The viewport covering `area`, depth 0..1.
pub(in crate::render) fn viewport(area: vk::Rect2D) -> vk::Viewport {
    vk::Viewport {
        x: area.offset.x as f32,
        y: area.offset.y as f32,
        width: area.extent.width as f32,
        height: area.extent.height as f32,
        min_depth: 0.0,
        max_depth: 1.0,
    }
}

/// Records a fullscreen-triangle pass into `targets` (its colour
/// attachments in location order, cleared to 0) with `pipeline`, its
/// descriptor set and optional push constants. `blend`: `(load, a)` for a
/// pipeline made with a `blend` mask: its blend constant `a`, and the
/// attachments whose bit is in `load` loaded instead of cleared.
#[allow(clippy::too_many_arguments)]
pub(in crate::render) unsafe fn fullscreen_pass(
    d: &ash::Device,
    cmd: vk::CommandBuffer,
    targets: &[&Image],
    pipeline: &Pipeline,
    set: vk::DescriptorSet,
    area: vk::Rect2D,
    push: Option<&[u8]>,
    blend: Option<(u32, f32)>,
) {
    let att: Vec<vk::RenderingAttachmentInfo> = targets
        .iter()
        .enumerate()
        .map(|(i, target)| {
            let a = color_attachment(target.view, [0.0; 4]);
            if blend.is_some_and(|(load, _)| load & (1 << i) != 0) {
                a.load_op(vk::AttachmentLoadOp::LOAD)
            } else {
                a
            }
        })
        .collect();
    // SAFETY: the caller records into a command buffer in the recording
    // state and keeps every object alive until the submission completes.
    unsafe {
        begin_pass(d, cmd, area, &att, None, pipeline);
        if let Some((_, a)) = blend {
            d.cmd_set_blend_constants(cmd, &[0.0, 0.0, 0.0, a]);
        }
        d.cmd_bind_descriptor_sets(
            cmd,
            vk::PipelineBindPoint::GRAPHICS,
            pipeline.layout,
            0,
            &[set],
            &[],
        );
        if let Some(bytes) = push {
            d.cmd_push_constants(
                cmd,
                pipeline.layout,
                vk::ShaderStageFlags::VERTEX | vk::ShaderStageFlags::FRAGMENT,
                0,
                bytes,
            );
        }
        d.cmd_draw(cmd, 3, 1, 0, 0);
        d.cmd_end_rendering(cmd);
    }
}

/// Begins dynamic rendering into `colour` (and `depth`) over `area`, binds
/// `pipeline` and sets the viewport and scissor to `area`: what every
/// pass's draw starts with.
///
/// # Safety
/// `cmd` must be recording; every object must outlive the submission.
pub(in crate::render) unsafe fn begin_pass(
    d: &ash::Device,
    cmd: vk::CommandBuffer,
    area: vk::Rect2D,
    colour: &[vk::RenderingAttachmentInfo],
    depth: Option<&vk::RenderingAttachmentInfo>,
    pipeline: &Pipeline,
) {
    let mut info = vk::RenderingInfo::default()
        .render_area(area)
        .layer_count(1)
        .color_attachments(colour);
    if let Some(depth) = depth {
        info = info.depth_attachment(depth);
    }
    // SAFETY: the caller's contract.
    unsafe {
        d.cmd_begin_rendering(cmd, &info);
        d.cmd_bind_pipeline(cmd, vk::PipelineBindPoint::GRAPHICS, pipeline.raw);
        d.cmd_set_viewport(cmd, 0, &[viewport(area)]);
        d.cmd_set_scissor(cmd, 0, &[area]);
    }
}
