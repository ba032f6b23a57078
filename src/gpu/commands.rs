//! One-time command buffers: record, submit, wait.

use super::device::Gpu;
use super::error::{GpuError, VkContext};
use ash::vk;

impl Gpu {
    /// Records commands with `f` into a one-time command buffer, submits it
    /// and waits for completion.
    pub fn submit_and_wait(&self, f: impl FnOnce(vk::CommandBuffer)) -> Result<(), GpuError> {
        self.submit_and_wait_with(&[], &[], f)
    }

    /// [`Gpu::submit_and_wait`] that also waits on `wait` semaphores (at
    /// their stages) and signals `signal` (the preview's swapchain).
    pub fn submit_and_wait_with(
        &self,
        wait: &[(vk::Semaphore, vk::PipelineStageFlags)],
        signal: &[vk::Semaphore],
        f: impl FnOnce(vk::CommandBuffer),
    ) -> Result<(), GpuError> {
        let d = &self.device;
        let alloc = vk::CommandBufferAllocateInfo::default()
            .command_pool(self.command_pool)
            .level(vk::CommandBufferLevel::PRIMARY)
            .command_buffer_count(1);
        // SAFETY: commands recorded and submitted on this device; the fence
        // wait ends their use before the buffer is freed, and every early
        // return frees what was made.
        unsafe {
            let cmd = d
                .allocate_command_buffers(&alloc)
                .vk("vkAllocateCommandBuffers")?[0];
            let cmds = [cmd];
            let free = || d.free_command_buffers(self.command_pool, &cmds);
            self.name(cmd, "one-time commands");
            if let Err(e) = d
                .begin_command_buffer(
                    cmd,
                    &vk::CommandBufferBeginInfo::default()
                        .flags(vk::CommandBufferUsageFlags::ONE_TIME_SUBMIT),
                )
                .vk("vkBeginCommandBuffer")
            {
                free();
                return Err(e);
            }
            f(cmd);
            let fence = d
                .end_command_buffer(cmd)
                .vk("vkEndCommandBuffer")
                .and_then(|_| {
                    d.create_fence(&vk::FenceCreateInfo::default(), None)
                        .vk("vkCreateFence")
                });
            let fence = match fence {
                Ok(f) => f,
                Err(e) => {
                    free();
                    return Err(e);
                }
            };
            let (wait_sems, wait_stages): (Vec<vk::Semaphore>, Vec<vk::PipelineStageFlags>) =
                wait.iter().copied().unzip();
            let submit = [vk::SubmitInfo::default()
                .command_buffers(&cmds)
                .wait_semaphores(&wait_sems)
                .wait_dst_stage_mask(&wait_stages)
                .signal_semaphores(signal)];
            let r = d
                .queue_submit(self.queue, &submit, fence)
                .vk("vkQueueSubmit")
                .and_then(|_| {
                    d.wait_for_fences(&[fence], true, u64::MAX)
                        .vk("vkWaitForFences")
                });
            d.destroy_fence(fence, None);
            free();
            r
        }
    }
}
