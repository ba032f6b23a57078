//! What is copied over a preview frame: the text overlay and the error
//! view (each an image in a host buffer in the swapchain's byte order), and
//! writing what the window shows to a file (`--key-frames`).

use super::swapchain::swapchain_bytes;
use anyhow::{Context, Result};
use ash::vk;
use closedlight::env::Environment;
use closedlight::gpu::Gpu;
use closedlight::gpu::buffer::Buffer;
use closedlight::render::{Readback, RenderSettings, Renderer};
use closedlight::scene::Scene;
use std::sync::Arc;

/// An image copied over the frame, and the host buffer holding it in the
/// swapchain's byte order.
pub(super) struct Overlay {
    pub image: image::RgbaImage,
    buffer: Buffer,
}

impl Overlay {
    pub(super) fn new(gpu: &Arc<Gpu>, image: image::RgbaImage, bgra: bool) -> Result<Overlay> {
        let bytes = swapchain_bytes(&image, bgra);
        let mut buffer = Buffer::new(
            gpu,
            "preview overlay",
            bytes.len() as u64,
            vk::BufferUsageFlags::TRANSFER_SRC,
            gpu_allocator::MemoryLocation::CpuToGpu,
        )?;
        buffer.write(&bytes);
        Ok(Overlay { image, buffer })
    }

    /// What the copy into the swapchain image needs.
    pub(super) fn copy(&self) -> (vk::Buffer, u32, u32) {
        (self.buffer.raw, self.image.width(), self.image.height())
    }
}

/// Longest side of the error view's reference (pixels): the f64 exact
/// reference costs milliseconds a pixel with an environment.
pub const ERROR_VIEW_SIDE: u32 = 128;
/// The same where the frame has a glossy environment term: its reference
/// (every texel's lobe integral) costs about 3 ms a pixel on the forest
/// map, so that a 64-pixel view takes as long as a 128-pixel one without
/// it (about 9 s on 2 cores, `render --error-vs exact` at both sizes).
pub const ERROR_VIEW_GLOSSY_SIDE: u32 = 64;

/// The error view: the frame rendered at most [`ERROR_VIEW_SIDE`] on its
/// longer side, with the G-buffer read back, each pixel's relative error
/// against the f64 exact reference (the exact frame reference for area
/// lights, the texel sums for textured ones, `env-reference` for the
/// environment, `env-phong-reference` for its glossy term, at
/// [`ERROR_VIEW_GLOSSY_SIDE`] where there is one; shadows exact) from that
/// G-buffer, as
/// `render --error-out` draws it (colour bar below), enlarged to fill
/// `s`'s size; and a line with its rms error.
pub(super) fn error_view(
    renderer: &mut Renderer,
    scene: &Scene,
    env: Option<&Environment>,
    s: &RenderSettings,
) -> Result<(image::RgbaImage, String)> {
    use closedlight::reference::image::{error_image, frame_error, reference_image_textured};
    let bar = 28;
    let (w, h) = (s.width, s.height.saturating_sub(bar).max(1));
    let glossy = s
        .env_phong_method
        .filter(|_| env.is_some() && scene.objects.iter().any(|o| o.material.has_specular()));
    let side = if glossy.is_some() {
        ERROR_VIEW_GLOSSY_SIDE
    } else {
        ERROR_VIEW_SIDE
    };
    let k = (w.max(h) as f64 / side as f64).max(1.0);
    let mut small = s.clone();
    small.width = ((w as f64 / k) as u32).max(1);
    small.height = ((h as f64 / k) as u32).max(1);
    small.readback = Readback::ALL;
    // Shadows kept: the reference is then the exact shadowed one
    // (docs/math.md section 12.2), one frame of samples (no accumulation).
    small.accumulate = None;
    small.jitter = [0.0; 2];
    let frame = renderer.render(scene, env, &small)?;
    let area = s
        .area_method
        .map(|_| closedlight::technique::area::FRAME_REFERENCE);
    let env_ref = env.map(|e| closedlight::reference::image::EnvLight {
        env: e,
        diffuse: s
            .env_method
            .map(closedlight::technique::EnvMethod::reference),
        glossy: glossy.map(closedlight::technique::EnvPhongMethod::reference),
        turn: closedlight::env::rotation::rotation_cos_sin(s.env_rotation_deg),
    });
    let occluders = s
        .shadows
        .is_on()
        .then(|| closedlight::reference::visibility::Occluders::new(scene, env))
        .transpose()?;
    let turn = closedlight::env::rotation::rotation_cos_sin(s.env_rotation_deg);
    let occlusion = occluders.as_ref().map(|o| o.exact().turned(turn));
    // Textured lights against their texel sums (their method's quantity).
    let textured = s.textured_method.map(|m| m.reference());
    let methods = (area, textured);
    let reference = reference_image_textured(&frame, scene, methods, env_ref, occlusion, None);
    let (per_pixel, summary) = frame_error(&frame, &reference, "exact");
    let img = error_image(&per_pixel, small.width, small.height);
    let big = image::imageops::resize(
        &image::DynamicImage::ImageRgb8(img).to_rgba8(),
        s.width,
        s.height,
        image::imageops::FilterType::Nearest,
    );
    let note = format!(
        "error view ({}x{}, shadows {}{}): rel rms {:.2e}, max {:.2e} against f64 exact",
        small.width,
        small.height,
        s.shadows,
        if glossy.is_some() {
            ", glossy term"
        } else {
            ""
        },
        summary.rel_rms,
        summary.rel_max
    );
    Ok((big, note))
}

/// Writes what the window shows for frame `n` (the LDR image with the
/// overlays) to `dir/frame-NNN.png`: a frame the budget rendered smaller
/// than the window (`width`, `height`) is stretched to it on the CPU as the
/// blit stretches it (bilinearly where `linear`, else nearest; to within
/// the blit's rounding, not bit for bit).
pub(super) fn write_presented(
    dir: &std::path::Path,
    n: usize,
    frame: &closedlight::render::Frame,
    (width, height, linear): (u32, u32, bool),
    layers: &[&image::RgbaImage],
) -> Result<()> {
    let mut img = image::RgbaImage::from_fn(frame.width, frame.height, |x, y| {
        image::Rgba(frame.ldr[(y * frame.width + x) as usize])
    });
    if (frame.width, frame.height) != (width, height) {
        let filter = if linear {
            image::imageops::FilterType::Triangle
        } else {
            image::imageops::FilterType::Nearest
        };
        img = image::imageops::resize(&img, width, height, filter);
    }
    for l in layers {
        image::imageops::replace(&mut img, *l, 0, 0);
    }
    let path = dir.join(format!("frame-{n:03}.png"));
    img.save(&path)
        .with_context(|| format!("cannot write {}", path.display()))
}

/// The overlay's line on the frame budget: the size rendered against the
/// window's, the rate aimed at and the motion tier (none without a
/// budget, which turns the tier off too).
pub(super) fn budget_line(
    budget: &closedlight::render::budget::FrameBudget,
    (w, h): (u32, u32),
    extent: ash::vk::Extent2D,
) -> Option<String> {
    let budget_ms = budget.pass_budget_ms()?;
    let tier = budget
        .motion_p
        .map_or("no tier".to_string(), |p| format!("tier 1e-{p}"));
    Some(format!(
        "target {:.0} fps ({budget_ms:.1} ms of passes): {w}x{h} of {}x{} (moving: scale {:.2}, {tier})",
        budget.target_fps,
        extent.width,
        extent.height,
        budget.scale(),
    ))
}
