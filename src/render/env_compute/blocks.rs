//! The glossy blocks' means on the GPU (`shaders/block_means.comp`,
//! docs/math.md section 5.7; twin `crate::shading::env_phong::block_mean`).

use super::{ComputeTime, EnvCompute, read_rgb, storage_set, texel_vec4s};
use crate::env::cubemap::Cubemap;
use crate::gpu::{Buffer, GpuError};
use crate::render::layout::BlockMeansBinding;
use ash::vk;

impl EnvCompute {
    /// `env-phong-blocks:K`'s block means of `cube` (the order of
    /// `crate::shading::env_phong::block_means`), each the solid-angle-
    /// weighted mean of its texels in f32, and the GPU time of the pass.
    /// `None` where `k` does not divide the face size, a block's `(M/K)^2`
    /// texels are over lavapipe's 65535 loop iterations, the `6 K^2`
    /// blocks over one dispatch's 65535 workgroups, or the texels over the
    /// device's `maxStorageBufferRange`.
    pub fn block_means(&self, cube: &Cubemap, k: usize) -> Result<Option<super::Made>, GpuError> {
        let m = cube.size;
        let bytes = (cube.texels.len() * 16) as u64;
        if k == 0
            || !m.is_multiple_of(k)
            || (m / k) * (m / k) > 65535
            || (6 * k * k).div_ceil(super::WORKGROUP as usize) > 65535
            || bytes > self.gpu.max_storage_buffer_range
        {
            return Ok(None);
        }
        let gpu = &self.gpu;
        // Each texel's exact solid angle in w (the cube's geometry).
        let texels = texel_vec4s(cube, Some(&cube.solid_angle));
        let storage = vk::BufferUsageFlags::STORAGE_BUFFER;
        let input = Buffer::with_data(gpu, "block cube", storage, &texels)?;
        let n = 6 * k * k;
        let out = self.readback("block means", n)?;
        let (_pool, set) = storage_set(
            gpu,
            "block means set",
            &self.block_means,
            &[
                (BlockMeansBinding::BlockCube.binding(), &input),
                (BlockMeansBinding::BlockOut.binding(), &out),
            ],
        )?;
        let gpu_ms = self.dispatches(
            &self.block_means,
            set,
            &[(vec![m as i32, k as i32], n as u32)],
        )?;
        Ok(Some((read_rgb(&out, n), ComputeTime { gpu_ms })))
    }
}
