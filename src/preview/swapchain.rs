//! The window's side of a frame: the surface, a FIFO swapchain (recreated
//! on resize), and the commands that blit the rendered image into a
//! swapchain image, copy the overlays over it and hand it to the
//! presentation engine.

use anyhow::{Result, anyhow, bail};
use ash::vk;
use closedlight::gpu::{Gpu, Image, VkContext, barrier, subresource};
use winit::window::Window;

pub(super) struct Swapchain {
    pub loader: ash::khr::swapchain::Device,
    pub raw: vk::SwapchainKHR,
    pub images: Vec<vk::Image>,
    pub extent: vk::Extent2D,
    /// Blue first (BGRA): images copied in are swizzled to match.
    pub bgra: bool,
    /// Whether the rendered image can be blitted with a linear filter
    /// (a frame rendered smaller than the window is stretched so).
    pub linear: bool,
}

pub(super) struct Surface {
    pub loader: ash::khr::surface::Instance,
    pub raw: vk::SurfaceKHR,
}

/// What lives as long as the window.
pub(super) struct State {
    pub window: Window,
    pub surface: Surface,
    pub swapchain: Option<Swapchain>,
    pub acquired: vk::Semaphore,
    pub copied: vk::Semaphore,
}

/// An RGBA image as the bytes of the swapchain's format.
pub(super) fn swapchain_bytes(img: &image::RgbaImage, bgra: bool) -> Vec<u8> {
    let mut b = img.as_raw().clone();
    if bgra {
        for p in b.chunks_exact_mut(4) {
            p.swap(0, 2);
        }
    }
    b
}

/// A swapchain of `surface` at `size` (the surface's own extent where it
/// has one), replacing `old`.
pub(super) fn create_swapchain(
    gpu: &Gpu,
    surface: &Surface,
    size: (u32, u32),
    old: vk::SwapchainKHR,
) -> Result<Swapchain> {
    // SAFETY: queries and creation on live objects of this instance/device.
    unsafe {
        if !surface
            .loader
            .get_physical_device_surface_support(gpu.physical, gpu.queue_family, surface.raw)
            .vk("vkGetPhysicalDeviceSurfaceSupportKHR")?
        {
            bail!("the Vulkan device cannot present to this window");
        }
        let caps = surface
            .loader
            .get_physical_device_surface_capabilities(gpu.physical, surface.raw)
            .vk("vkGetPhysicalDeviceSurfaceCapabilitiesKHR")?;
        if !caps
            .supported_usage_flags
            .contains(vk::ImageUsageFlags::TRANSFER_DST)
        {
            bail!("the window's swapchain images cannot be copied to (no TRANSFER_DST usage)");
        }
        let formats = surface
            .loader
            .get_physical_device_surface_formats(gpu.physical, surface.raw)
            .vk("vkGetPhysicalDeviceSurfaceFormatsKHR")?;
        // The frame is already sRGB-encoded by the tonemap pass: a UNORM
        // swapchain shows it unchanged.
        let format = formats
            .iter()
            .find(|f| {
                matches!(
                    f.format,
                    vk::Format::B8G8R8A8_UNORM | vk::Format::R8G8B8A8_UNORM
                )
            })
            .copied()
            .ok_or_else(|| anyhow!("no 8-bit UNORM swapchain format offered"))?;
        let supports = |f: vk::Format, what: vk::FormatFeatureFlags| {
            gpu.instance
                .get_physical_device_format_properties(gpu.physical, f)
                .optimal_tiling_features
                .contains(what)
        };
        let ldr = closedlight::render::targets::LDR_FORMAT;
        let blit_dst = supports(format.format, vk::FormatFeatureFlags::BLIT_DST);
        let blit_src = supports(ldr, vk::FormatFeatureFlags::BLIT_SRC);
        let linear = supports(ldr, vk::FormatFeatureFlags::SAMPLED_IMAGE_FILTER_LINEAR);
        if !(blit_dst && blit_src) {
            bail!("the Vulkan device cannot blit the rendered image into the window's swapchain");
        }
        let extent = if caps.current_extent.width != u32::MAX {
            caps.current_extent
        } else {
            vk::Extent2D {
                width: size.0,
                height: size.1,
            }
        };
        let count = if caps.max_image_count > 0 {
            (caps.min_image_count + 1).min(caps.max_image_count)
        } else {
            caps.min_image_count + 1
        };
        let loader = ash::khr::swapchain::Device::new(&gpu.instance, &gpu.device);
        let info = vk::SwapchainCreateInfoKHR::default()
            .surface(surface.raw)
            .min_image_count(count)
            .image_format(format.format)
            .image_color_space(format.color_space)
            .image_extent(extent)
            .image_array_layers(1)
            .image_usage(vk::ImageUsageFlags::TRANSFER_DST)
            .image_sharing_mode(vk::SharingMode::EXCLUSIVE)
            .pre_transform(caps.current_transform)
            .composite_alpha(vk::CompositeAlphaFlagsKHR::OPAQUE)
            .present_mode(vk::PresentModeKHR::FIFO)
            .clipped(true)
            .old_swapchain(old);
        let raw = loader
            .create_swapchain(&info, None)
            .vk("vkCreateSwapchainKHR")?;
        gpu.name(raw, "preview swapchain");
        let images = loader
            .get_swapchain_images(raw)
            .vk("vkGetSwapchainImagesKHR")?;
        Ok(Swapchain {
            loader,
            raw,
            images,
            extent,
            bgra: format.format == vk::Format::B8G8R8A8_UNORM,
            linear,
        })
    }
}

/// Records the blit of `ldr` into the acquired swapchain `image`
/// (stretched to the window where it is smaller, bilinearly if `linear`),
/// the overlay copies `copies` (buffer, row length, height) over it,
/// clipped to the window, and its transition for presenting.
pub(super) fn record_present(
    device: &ash::Device,
    cmd: vk::CommandBuffer,
    ldr: &Image,
    (image, extent, linear): (vk::Image, vk::Extent2D, bool),
    copies: &[(vk::Buffer, u32, u32)],
) {
    let range = subresource(vk::ImageAspectFlags::COLOR);
    let acquired = (
        vk::ImageLayout::UNDEFINED,
        vk::PipelineStageFlags2::BLIT,
        vk::AccessFlags2::NONE,
    );
    let layers = vk::ImageSubresourceLayers {
        aspect_mask: vk::ImageAspectFlags::COLOR,
        mip_level: 0,
        base_array_layer: 0,
        layer_count: 1,
    };
    let corner = vk::Offset3D {
        x: extent.width as i32,
        y: extent.height as i32,
        z: 1,
    };
    let src_corner = vk::Offset3D {
        x: ldr.width as i32,
        y: ldr.height as i32,
        z: 1,
    };
    let filter = if linear && src_corner != corner {
        vk::Filter::LINEAR
    } else {
        vk::Filter::NEAREST
    };
    // A blit, not a copy: it converts RGBA to the swapchain's BGRA order.
    let region = [vk::ImageBlit::default()
        .src_subresource(layers)
        .src_offsets([vk::Offset3D::default(), src_corner])
        .dst_subresource(layers)
        .dst_offsets([vk::Offset3D::default(), corner])];
    // SAFETY: recording; the swapchain image was acquired (the
    // submission waits on its semaphore before transfers).
    unsafe {
        barrier::transition(device, cmd, image, range, acquired, barrier::TRANSFER_DST);
        device.cmd_blit_image(
            cmd,
            ldr.raw,
            vk::ImageLayout::TRANSFER_SRC_OPTIMAL,
            image,
            vk::ImageLayout::TRANSFER_DST_OPTIMAL,
            &region,
            filter,
        );
        // The overlays, clipped to the window (each copy after the
        // previous one: transfer to transfer).
        for &(buf, full_w, h) in copies {
            let (w, h) = (full_w.min(extent.width), h.min(extent.height));
            if w == 0 || h == 0 {
                continue;
            }
            barrier::transition(
                device,
                cmd,
                image,
                range,
                barrier::TRANSFER_DST,
                barrier::TRANSFER_DST,
            );
            device.cmd_copy_buffer_to_image(
                cmd,
                buf,
                image,
                vk::ImageLayout::TRANSFER_DST_OPTIMAL,
                &[vk::BufferImageCopy::default()
                    .buffer_row_length(full_w)
                    .image_subresource(layers)
                    .image_extent(vk::Extent3D {
                        width: w,
                        height: h,
                        depth: 1,
                    })],
            );
        }
        barrier::transition(
            device,
            cmd,
            image,
            range,
            barrier::TRANSFER_DST,
            barrier::PRESENT,
        );
    }
}

/// Presents swapchain image `index` once `state.copied` is signalled, and
/// waits for the queue (so the semaphores can be reused).
pub(super) fn present(gpu: &Gpu, state: &State, index: u32) -> Result<()> {
    let sc = state.swapchain.as_ref().expect("swapchain");
    let swapchains = [sc.raw];
    let indices = [index];
    let waits = [state.copied];
    let present = vk::PresentInfoKHR::default()
        .wait_semaphores(&waits)
        .swapchains(&swapchains)
        .image_indices(&indices);
    // SAFETY: the image was acquired and transitioned to PRESENT_SRC.
    match unsafe { sc.loader.queue_present(gpu.queue, &present) } {
        Ok(_) | Err(vk::Result::ERROR_OUT_OF_DATE_KHR) | Err(vk::Result::SUBOPTIMAL_KHR) => {}
        Err(e) => return Err(anyhow!("vkQueuePresentKHR: {e}")),
    }
    // SAFETY: wait for the present to consume the semaphore before reuse.
    unsafe {
        gpu.device
            .queue_wait_idle(gpu.queue)
            .vk("vkQueueWaitIdle")?
    };
    Ok(())
}
