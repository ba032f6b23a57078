//! The Vulkan layer, one file per concept: [`device`] ([`Gpu`]: instance,
//! validation messenger, device, queue, command pool, allocator),
//! [`error`], [`buffer`], [`image`], [`sampler`], [`pipeline`],
//! [`descriptors`], [`queries`] (timestamps), [`barrier`] (layout
//! transitions) and [`commands`] (one-time submissions). Every object frees
//! itself in `Drop` and carries a debug name (to the allocator and to
//! `VK_EXT_debug_utils`); every creation path is leak-free on error. The
//! device is created without any window or surface, so capture, tests and
//! the preview share one path.
//!
//! With validation on, `VK_LAYER_KHRONOS_validation` is enabled and every
//! message of severity warning or error it reports is kept; callers (tests)
//! read them with [`Gpu::validation_messages`]. gpu-allocator's report of
//! allocations still alive when the device is destroyed goes to the same log.

pub mod barrier;
pub mod buffer;
pub mod commands;
pub mod descriptors;
pub mod device;
pub mod error;
pub mod image;
pub mod pipeline;
pub mod queries;
pub mod sampler;

pub use barrier::subresource;
pub use buffer::Buffer;
pub use descriptors::{DescriptorPool, Resource, fragment_binding, write_set};
pub use device::{CREATION_STEPS, Gpu, GpuOptions, MessageLog};
pub use error::{GpuError, VkContext};
pub use image::Image;
pub use pipeline::{Pipeline, PipelineDesc, VertexAttribute};
pub use queries::QueryPool;
pub use sampler::Sampler;
