//! [`Buffer`]: a `VkBuffer` with its gpu-allocator memory, freed in `Drop`.

use super::device::Gpu;
use super::error::{GpuError, VkContext};
use ash::vk;
use gpu_allocator::MemoryLocation;
use gpu_allocator::vulkan::Allocation;
use std::sync::Arc;

/// A buffer with its memory.
pub struct Buffer {
    gpu: Arc<Gpu>,
    pub raw: vk::Buffer,
    alloc: Option<Allocation>,
    pub size: u64,
}

impl Buffer {
    pub fn new(
        gpu: &Arc<Gpu>,
        name: &str,
        size: u64,
        usage: vk::BufferUsageFlags,
        location: MemoryLocation,
    ) -> Result<Buffer, GpuError> {
        let size = size.max(16);
        let info = vk::BufferCreateInfo::default()
            .size(size)
            .usage(usage)
            .sharing_mode(vk::SharingMode::EXCLUSIVE);
        // SAFETY: valid create info; from here on `buffer` owns the handle
        // and its Drop destroys it on every error path below.
        let raw = unsafe { gpu.device.create_buffer(&info, None) }.vk("vkCreateBuffer")?;
        let mut buffer = Buffer {
            gpu: gpu.clone(),
            raw,
            alloc: None,
            size,
        };
        // SAFETY: a live buffer.
        let req = unsafe { gpu.device.get_buffer_memory_requirements(raw) };
        let alloc = buffer
            .alloc
            .insert(gpu.allocate(name, req, location, true)?);
        // SAFETY: fresh memory of the required size, bound once.
        unsafe {
            gpu.device
                .bind_buffer_memory(raw, alloc.memory(), alloc.offset())
        }
        .vk("vkBindBufferMemory")?;
        gpu.name(raw, name);
        Ok(buffer)
    }

    /// A host-visible buffer holding `data`.
    pub fn with_data<T: bytemuck::Pod>(
        gpu: &Arc<Gpu>,
        name: &str,
        usage: vk::BufferUsageFlags,
        data: &[T],
    ) -> Result<Buffer, GpuError> {
        let bytes: &[u8] = bytemuck::cast_slice(data);
        let mut b = Buffer::new(
            gpu,
            name,
            bytes.len() as u64,
            usage,
            MemoryLocation::CpuToGpu,
        )?;
        b.mapped_mut()[..bytes.len()].copy_from_slice(bytes);
        Ok(b)
    }

    /// Overwrites the start of a host-visible buffer with `data` (which
    /// must fit; callers size the buffer for their largest upload).
    pub fn write<T: bytemuck::Pod>(&mut self, data: &[T]) {
        let bytes: &[u8] = bytemuck::cast_slice(data);
        self.mapped_mut()[..bytes.len()].copy_from_slice(bytes);
    }

    pub fn mapped(&self) -> &[u8] {
        self.alloc
            .as_ref()
            .and_then(|a| a.mapped_slice())
            .expect("host-visible buffer")
    }

    pub fn mapped_mut(&mut self) -> &mut [u8] {
        self.alloc
            .as_mut()
            .and_then(|a| a.mapped_slice_mut())
            .expect("host-visible buffer")
    }
}

impl Drop for Buffer {
    fn drop(&mut self) {
        // SAFETY: callers wait for the GPU before dropping resources in use.
        unsafe { self.gpu.device.destroy_buffer(self.raw, None) };
        if let Some(a) = self.alloc.take() {
            self.gpu.free(a);
        }
    }
}
