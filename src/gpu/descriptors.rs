//! Descriptor pools, set-layout bindings and descriptor writes.

use super::device::Gpu;
use super::error::{GpuError, VkContext};
use ash::vk;
use std::sync::Arc;

/// A fragment-stage binding of one descriptor.
pub fn fragment_binding(b: u32, ty: vk::DescriptorType) -> vk::DescriptorSetLayoutBinding<'static> {
    stage_binding(b, ty, vk::ShaderStageFlags::FRAGMENT)
}

/// A binding of one descriptor for the shader stages `stages`.
pub fn stage_binding(
    b: u32,
    ty: vk::DescriptorType,
    stages: vk::ShaderStageFlags,
) -> vk::DescriptorSetLayoutBinding<'static> {
    vk::DescriptorSetLayoutBinding::default()
        .binding(b)
        .descriptor_type(ty)
        .descriptor_count(1)
        .stage_flags(stages)
}

/// What one binding of a set points at.
pub enum Resource {
    Buffer(vk::Buffer),
    /// A sampled image view in `SHADER_READ_ONLY_OPTIMAL`.
    Image(vk::ImageView),
    Sampler(vk::Sampler),
}

/// Writes `resources` (binding number, descriptor type, resource) into `set`.
///
/// # Safety
/// `set` must not be in use by a pending command buffer, and every resource
/// must outlive the set's use.
pub unsafe fn write_set(
    gpu: &Gpu,
    set: vk::DescriptorSet,
    resources: &[(u32, vk::DescriptorType, Resource)],
) {
    let infos: Vec<(Vec<vk::DescriptorBufferInfo>, Vec<vk::DescriptorImageInfo>)> = resources
        .iter()
        .map(|(_, _, r)| match r {
            Resource::Buffer(b) => (
                vec![
                    vk::DescriptorBufferInfo::default()
                        .buffer(*b)
                        .offset(0)
                        .range(vk::WHOLE_SIZE),
                ],
                vec![],
            ),
            Resource::Image(v) => (
                vec![],
                vec![
                    vk::DescriptorImageInfo::default()
                        .image_view(*v)
                        .image_layout(vk::ImageLayout::SHADER_READ_ONLY_OPTIMAL),
                ],
            ),
            Resource::Sampler(s) => (vec![], vec![vk::DescriptorImageInfo::default().sampler(*s)]),
        })
        .collect();
    let writes: Vec<vk::WriteDescriptorSet> = resources
        .iter()
        .zip(&infos)
        .map(|((binding, ty, _), (bi, ii))| {
            let w = vk::WriteDescriptorSet::default()
                .dst_set(set)
                .dst_binding(*binding)
                .descriptor_type(*ty);
            if bi.is_empty() {
                w.image_info(ii)
            } else {
                w.buffer_info(bi)
            }
        })
        .collect();
    // SAFETY: the caller's contract.
    unsafe { gpu.device.update_descriptor_sets(&writes, &[]) };
}

/// A descriptor pool from which sets are allocated; frees them all in Drop.
pub struct DescriptorPool {
    gpu: Arc<Gpu>,
    pub raw: vk::DescriptorPool,
}

impl DescriptorPool {
    pub fn new(gpu: &Arc<Gpu>, name: &str, max_sets: u32) -> Result<DescriptorPool, GpuError> {
        let sizes = [
            vk::DescriptorPoolSize {
                ty: vk::DescriptorType::UNIFORM_BUFFER,
                descriptor_count: 4 * max_sets,
            },
            vk::DescriptorPoolSize {
                ty: vk::DescriptorType::SAMPLED_IMAGE,
                descriptor_count: 12 * max_sets,
            },
            vk::DescriptorPoolSize {
                ty: vk::DescriptorType::SAMPLER,
                descriptor_count: 8 * max_sets,
            },
            vk::DescriptorPoolSize {
                ty: vk::DescriptorType::STORAGE_BUFFER,
                descriptor_count: 4 * max_sets,
            },
        ];
        let info = vk::DescriptorPoolCreateInfo::default()
            .max_sets(max_sets)
            .pool_sizes(&sizes);
        // SAFETY: valid create info; destroyed in Drop.
        let raw = unsafe { gpu.device.create_descriptor_pool(&info, None) }
            .vk("vkCreateDescriptorPool")?;
        gpu.name(raw, name);
        Ok(DescriptorPool {
            gpu: gpu.clone(),
            raw,
        })
    }

    pub fn allocate(&self, layout: vk::DescriptorSetLayout) -> Result<vk::DescriptorSet, GpuError> {
        let layouts = [layout];
        let info = vk::DescriptorSetAllocateInfo::default()
            .descriptor_pool(self.raw)
            .set_layouts(&layouts);
        // SAFETY: a live pool and layout.
        Ok(unsafe { self.gpu.device.allocate_descriptor_sets(&info) }
            .vk("vkAllocateDescriptorSets")?[0])
    }
}

impl Drop for DescriptorPool {
    fn drop(&mut self) {
        // SAFETY: callers wait for the GPU before dropping resources in use.
        unsafe { self.gpu.device.destroy_descriptor_pool(self.raw, None) };
    }
}
