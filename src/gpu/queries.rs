//! [`QueryPool`]: GPU timestamps, read back in nanoseconds.

use super::device::Gpu;
use super::error::{GpuError, VkContext};
use ash::vk;
use std::sync::Arc;

/// A timestamp query pool of `count` queries.
pub struct QueryPool {
    gpu: Arc<Gpu>,
    pub raw: vk::QueryPool,
    pub count: u32,
}

impl QueryPool {
    pub fn timestamps(gpu: &Arc<Gpu>, name: &str, count: u32) -> Result<QueryPool, GpuError> {
        let info = vk::QueryPoolCreateInfo::default()
            .query_type(vk::QueryType::TIMESTAMP)
            .query_count(count);
        // SAFETY: valid create info; destroyed in Drop.
        let raw = unsafe { gpu.device.create_query_pool(&info, None) }.vk("vkCreateQueryPool")?;
        gpu.name(raw, name);
        Ok(QueryPool {
            gpu: gpu.clone(),
            raw,
            count,
        })
    }

    /// The timestamps in nanoseconds (after the commands that wrote them completed).
    pub fn read_ns(&self) -> Result<Vec<f64>, GpuError> {
        let mut data = vec![0u64; self.count as usize];
        // SAFETY: all queries were written by completed commands.
        unsafe {
            self.gpu.device.get_query_pool_results(
                self.raw,
                0,
                &mut data,
                vk::QueryResultFlags::TYPE_64 | vk::QueryResultFlags::WAIT,
            )
        }
        .vk("vkGetQueryPoolResults")?;
        Ok(data
            .iter()
            .map(|&t| t as f64 * self.gpu.timestamp_period_ns)
            .collect())
    }
}

impl Drop for QueryPool {
    fn drop(&mut self) {
        // SAFETY: callers wait for the GPU before dropping resources in use.
        unsafe { self.gpu.device.destroy_query_pool(self.raw, None) };
    }
}
