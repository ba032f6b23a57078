//! The GPU layer's one error type.

use ash::vk;
use thiserror::Error;

#[derive(Debug, Error)]
pub enum GpuError {
    #[error(
        "cannot load the Vulkan loader ({0}); install a Vulkan driver: on Debian/Ubuntu without a GPU, `apt-get install mesa-vulkan-drivers` (lavapipe, Mesa's CPU Vulkan)"
    )]
    NoLoader(String),
    #[error(
        "no usable Vulkan 1.3 device ({0}); on Debian/Ubuntu without a GPU, `apt-get install mesa-vulkan-drivers` (lavapipe, Mesa's CPU Vulkan)"
    )]
    NoDevice(String),
    #[error(
        "validation was requested but VK_LAYER_KHRONOS_validation is not installed; on Debian/Ubuntu: `apt-get install vulkan-validationlayers`"
    )]
    NoValidationLayer,
    #[error("Vulkan call {what} failed: {result}")]
    Vk {
        what: &'static str,
        result: vk::Result,
    },
    #[error("GPU memory allocation for {name} failed: {reason}")]
    Alloc { name: String, reason: String },
    #[error("shader {name}: {reason}")]
    Shader { name: String, reason: String },
    /// A failure injected by a test (see [`crate::gpu::GpuOptions::fail_after`]).
    #[error("injected failure after {0}")]
    Injected(&'static str),
}

/// `result.map_err` for a Vulkan call named `what`.
pub trait VkContext<T> {
    fn vk(self, what: &'static str) -> Result<T, GpuError>;
}

impl<T> VkContext<T> for Result<T, vk::Result> {
    fn vk(self, what: &'static str) -> Result<T, GpuError> {
        self.map_err(|result| GpuError::Vk { what, result })
    }
}
