//! [`Image`]: a 2D `VkImage` with its memory and one view, freed in `Drop`.

use super::barrier::subresource;
use super::device::Gpu;
use super::error::{GpuError, VkContext};
use ash::vk;
use gpu_allocator::MemoryLocation;
use gpu_allocator::vulkan::Allocation;
use std::sync::Arc;

/// A 2D image with one view.
pub struct Image {
    gpu: Arc<Gpu>,
    pub raw: vk::Image,
    pub view: vk::ImageView,
    alloc: Option<Allocation>,
    pub format: vk::Format,
    pub width: u32,
    pub height: u32,
    /// Array layers (1 for a plain 2D image).
    pub layers: u32,
    /// For an array image: one 2D view per layer (render targets); empty otherwise.
    pub layer_views: Vec<vk::ImageView>,
}

impl Image {
    /// The copy of this image's whole first layer (colour, mip 0) to a
    /// tightly packed buffer.
    pub fn whole_copy(&self) -> vk::BufferImageCopy {
        vk::BufferImageCopy::default()
            .image_subresource(vk::ImageSubresourceLayers {
                aspect_mask: vk::ImageAspectFlags::COLOR,
                mip_level: 0,
                base_array_layer: 0,
                layer_count: 1,
            })
            .image_extent(vk::Extent3D {
                width: self.width,
                height: self.height,
                depth: 1,
            })
    }

    pub fn new(
        gpu: &Arc<Gpu>,
        name: &str,
        width: u32,
        height: u32,
        format: vk::Format,
        usage: vk::ImageUsageFlags,
        aspect: vk::ImageAspectFlags,
    ) -> Result<Image, GpuError> {
        Self::with_mips(gpu, name, width, height, 1, format, usage, aspect)
    }

    /// An image with `mips` mip levels (the view covers all of them).
    #[allow(clippy::too_many_arguments)]
    pub fn with_mips(
        gpu: &Arc<Gpu>,
        name: &str,
        width: u32,
        height: u32,
        mips: u32,
        format: vk::Format,
        usage: vk::ImageUsageFlags,
        aspect: vk::ImageAspectFlags,
    ) -> Result<Image, GpuError> {
        Self::create(
            gpu,
            name,
            (width, height),
            mips,
            None,
            format,
            usage,
            aspect,
        )
    }

    /// A 2D array image of `layers` layers: `view` is a 2D-array view of all
    /// of them, `layer_views` one 2D view per layer.
    #[allow(clippy::too_many_arguments)]
    pub fn array(
        gpu: &Arc<Gpu>,
        name: &str,
        width: u32,
        height: u32,
        layers: u32,
        format: vk::Format,
        usage: vk::ImageUsageFlags,
        aspect: vk::ImageAspectFlags,
    ) -> Result<Image, GpuError> {
        Self::create(
            gpu,
            name,
            (width, height),
            1,
            Some(layers.max(1)),
            format,
            usage,
            aspect,
        )
    }

    #[allow(clippy::too_many_arguments)]
    fn create(
        gpu: &Arc<Gpu>,
        name: &str,
        (width, height): (u32, u32),
        mips: u32,
        array_layers: Option<u32>,
        format: vk::Format,
        usage: vk::ImageUsageFlags,
        aspect: vk::ImageAspectFlags,
    ) -> Result<Image, GpuError> {
        let arrayed = array_layers.is_some();
        let layers = array_layers.unwrap_or(1);
        let info = vk::ImageCreateInfo::default()
            .image_type(vk::ImageType::TYPE_2D)
            .format(format)
            .extent(vk::Extent3D {
                width,
                height,
                depth: 1,
            })
            .mip_levels(mips)
            .array_layers(layers)
            .samples(vk::SampleCountFlags::TYPE_1)
            .tiling(vk::ImageTiling::OPTIMAL)
            .usage(usage)
            .initial_layout(vk::ImageLayout::UNDEFINED);
        // SAFETY: valid create info; from here on `image` owns the handles
        // and its Drop destroys them on every error path below.
        let raw = unsafe { gpu.device.create_image(&info, None) }.vk("vkCreateImage")?;
        let mut image = Image {
            gpu: gpu.clone(),
            raw,
            view: vk::ImageView::null(),
            alloc: None,
            format,
            width,
            height,
            layers,
            layer_views: Vec::new(),
        };
        // SAFETY: a live image.
        let req = unsafe { gpu.device.get_image_memory_requirements(raw) };
        let alloc = image
            .alloc
            .insert(gpu.allocate(name, req, MemoryLocation::GpuOnly, false)?);
        // SAFETY: fresh memory of the required size, bound once.
        unsafe {
            gpu.device
                .bind_image_memory(raw, alloc.memory(), alloc.offset())
        }
        .vk("vkBindImageMemory")?;
        let view_info = vk::ImageViewCreateInfo::default()
            .image(raw)
            .view_type(if arrayed {
                vk::ImageViewType::TYPE_2D_ARRAY
            } else {
                vk::ImageViewType::TYPE_2D
            })
            .format(format)
            .subresource_range(vk::ImageSubresourceRange {
                level_count: mips,
                layer_count: layers,
                ..subresource(aspect)
            });
        // SAFETY: a live image with bound memory.
        image.view =
            unsafe { gpu.device.create_image_view(&view_info, None) }.vk("vkCreateImageView")?;
        if arrayed {
            for layer in 0..layers {
                let info = vk::ImageViewCreateInfo::default()
                    .image(raw)
                    .view_type(vk::ImageViewType::TYPE_2D)
                    .format(format)
                    .subresource_range(vk::ImageSubresourceRange {
                        base_array_layer: layer,
                        ..subresource(aspect)
                    });
                // SAFETY: as above; each view is destroyed in Drop.
                let v =
                    unsafe { gpu.device.create_image_view(&info, None) }.vk("vkCreateImageView")?;
                image.layer_views.push(v);
            }
        }
        gpu.name(raw, name);
        gpu.name(image.view, &format!("{name} view"));
        Ok(image)
    }

    /// The whole image as a render area.
    pub fn rect(&self) -> vk::Rect2D {
        vk::Rect2D {
            offset: vk::Offset2D { x: 0, y: 0 },
            extent: vk::Extent2D {
                width: self.width,
                height: self.height,
            },
        }
    }
}

impl Drop for Image {
    fn drop(&mut self) {
        // SAFETY: callers wait for the GPU before dropping resources in use.
        unsafe {
            for &v in &self.layer_views {
                self.gpu.device.destroy_image_view(v, None);
            }
            if self.view != vk::ImageView::null() {
                self.gpu.device.destroy_image_view(self.view, None);
            }
            self.gpu.device.destroy_image(self.raw, None);
        }
        if let Some(a) = self.alloc.take() {
            self.gpu.free(a);
        }
    }
}
