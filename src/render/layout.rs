//! The generated GPU layout ([`crate::layout`]) with what Vulkan needs of
//! it: each binding kind's descriptor type and a set's layout bindings.

use ash::vk;

pub use crate::layout::*;

/// The Vulkan descriptor type of a binding kind.
pub const fn descriptor_type(k: BindingKind) -> vk::DescriptorType {
    match k {
        BindingKind::Storage => vk::DescriptorType::STORAGE_BUFFER,
        BindingKind::Texture | BindingKind::TextureArray => vk::DescriptorType::SAMPLED_IMAGE,
        BindingKind::Sampler => vk::DescriptorType::SAMPLER,
    }
}

/// A set's layout bindings (fragment stage), from its `ALL` list.
pub fn set_layout(
    bindings: impl IntoIterator<Item = (u32, BindingKind)>,
) -> Vec<vk::DescriptorSetLayoutBinding<'static>> {
    stage_set_layout(bindings, vk::ShaderStageFlags::FRAGMENT)
}

/// A set's layout bindings for the shader stages `stages`.
pub fn stage_set_layout(
    bindings: impl IntoIterator<Item = (u32, BindingKind)>,
    stages: vk::ShaderStageFlags,
) -> Vec<vk::DescriptorSetLayoutBinding<'static>> {
    bindings
        .into_iter()
        .map(|(b, k)| crate::gpu::descriptors::stage_binding(b, descriptor_type(k), stages))
        .collect()
}
