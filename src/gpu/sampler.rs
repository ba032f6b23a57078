//! [`Sampler`]: a `VkSampler`, destroyed in `Drop`.

use super::device::Gpu;
use super::error::{GpuError, VkContext};
use ash::vk;
use std::sync::Arc;

pub struct Sampler {
    gpu: Arc<Gpu>,
    pub raw: vk::Sampler,
}

impl Sampler {
    /// A nearest-filtering, clamped sampler (the G-buffer and HDR reads use texelFetch).
    pub fn nearest(gpu: &Arc<Gpu>, name: &str) -> Result<Sampler, GpuError> {
        Self::new(
            gpu,
            name,
            vk::SamplerAddressMode::CLAMP_TO_EDGE,
            vk::SamplerAddressMode::CLAMP_TO_EDGE,
            vk::Filter::NEAREST,
            vk::Filter::NEAREST,
            vk::SamplerMipmapMode::NEAREST,
            0.0,
        )
    }

    /// A sampler with the given wrap modes and filters; `max_lod` limits
    /// the mip levels used (0: base level only).
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        gpu: &Arc<Gpu>,
        name: &str,
        wrap_u: vk::SamplerAddressMode,
        wrap_v: vk::SamplerAddressMode,
        mag: vk::Filter,
        min: vk::Filter,
        mip: vk::SamplerMipmapMode,
        max_lod: f32,
    ) -> Result<Sampler, GpuError> {
        let info = vk::SamplerCreateInfo::default()
            .mag_filter(mag)
            .min_filter(min)
            .mipmap_mode(mip)
            .address_mode_u(wrap_u)
            .address_mode_v(wrap_v)
            .address_mode_w(vk::SamplerAddressMode::CLAMP_TO_EDGE)
            .min_lod(0.0)
            .max_lod(max_lod);
        // SAFETY: valid create info; destroyed in Drop.
        let raw = unsafe { gpu.device.create_sampler(&info, None) }.vk("vkCreateSampler")?;
        gpu.name(raw, name);
        Ok(Sampler {
            gpu: gpu.clone(),
            raw,
        })
    }
}

impl Drop for Sampler {
    fn drop(&mut self) {
        // SAFETY: callers wait for the GPU before dropping resources in use.
        unsafe { self.gpu.device.destroy_sampler(self.raw, None) };
    }
}
