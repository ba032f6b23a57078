//! The importance table of the environment's shadow rays on the GPU
//! (docs/math.md section 12.3.1): four passes over blocks of texels
//! (`shaders/alias_sums.comp`, `alias_fixed.comp`, `alias_prefix.comp`,
//! `alias_table.comp`; twins in `crate::env::alias`).

use super::{ComputeTime, EnvCompute, WORKGROUP, storage_set, texel_vec4s};
use crate::env::cubemap::Cubemap;
use crate::gpu::{Buffer, GpuError};
use crate::render::layout::{
    AliasFixedBinding, AliasPrefixBinding, AliasSumsBinding, AliasTableBinding,
};
use ash::vk;
use gpu_allocator::MemoryLocation;

/// The GPU's table in `EnvSampler::gpu_data`'s layout (what
/// `env_visibility` reads), and the fixed-point shares it was built from.
pub struct GpuAlias {
    pub data: Vec<[f32; 4]>,
    pub shares: Vec<u64>,
}

impl EnvCompute {
    /// The importance table of `cube`'s texels, and the GPU time of its
    /// passes (`None` for an empty cube). Blocks of `ceil(sqrt(n))` texels, so each invocation's loops
    /// run at most that many times a block and as many blocks. `None` where
    /// the `n` texels are over one dispatch's 65535 workgroups (`M` above
    /// 836) or their buffer over the device's `maxStorageBufferRange`, and
    /// where the weights' sum would overflow f32 (the passes add in f32;
    /// Vose's, in f64, takes such a map).
    pub fn alias_table(&self, cube: &Cubemap) -> Result<Option<(GpuAlias, ComputeTime)>, GpuError> {
        let gpu = &self.gpu;
        let n = cube.texels.len();
        if n == 0
            || n.div_ceil(WORKGROUP as usize) > 65535
            || (n * 32) as u64 > gpu.max_storage_buffer_range
        {
            return Ok(None);
        }
        // The f32 sums of a texel's channels and of the weights must stay
        // finite.
        let total: f64 = crate::env::importance::texel_weights(cube).iter().sum();
        let brightest = cube
            .texels
            .iter()
            .flatten()
            .fold(0.0, |a: f64, &b| a.max(b));
        if !(total < 1e37 && brightest < 1e37) {
            return Ok(None);
        }
        let block = (n as f64).sqrt().ceil() as usize;
        let blocks = n.div_ceil(block);
        let storage = vk::BufferUsageFlags::STORAGE_BUFFER;
        let texels = texel_vec4s(cube, Some(&cube.solid_angle));
        let input = Buffer::with_data(gpu, "alias texels", storage, &texels)?;
        let scratch = |name: &str, bytes: usize, at: MemoryLocation| {
            Buffer::new(gpu, name, bytes as u64, storage, at)
        };
        let sums = scratch("alias block sums", blocks * 16, MemoryLocation::GpuOnly)?;
        let shares = scratch("alias shares", n * 8, MemoryLocation::GpuToCpu)?;
        let parts = scratch("alias block parts", blocks * 16, MemoryLocation::GpuOnly)?;
        let prefix = scratch("alias prefix", n * 16, MemoryLocation::GpuOnly)?;
        let out = self.readback("alias table", 2 * n)?;
        let (_p1, sums_set) = storage_set(
            gpu,
            "alias sums set",
            &self.alias_sums,
            &[
                (AliasSumsBinding::AliasTexels.binding(), &input),
                (AliasSumsBinding::AliasBlockSums.binding(), &sums),
            ],
        )?;
        let (_p2, fixed_set) = storage_set(
            gpu,
            "alias fixed set",
            &self.alias_fixed,
            &[
                (AliasFixedBinding::AliasFixedTexels.binding(), &input),
                (AliasFixedBinding::AliasSumsIn.binding(), &sums),
                (AliasFixedBinding::AliasShares.binding(), &shares),
                (AliasFixedBinding::AliasBlockParts.binding(), &parts),
            ],
        )?;
        let (_p3, prefix_set) = storage_set(
            gpu,
            "alias prefix set",
            &self.alias_prefix,
            &[
                (AliasPrefixBinding::AliasSharesIn.binding(), &shares),
                (AliasPrefixBinding::AliasPartsIn.binding(), &parts),
                (AliasPrefixBinding::AliasPrefix.binding(), &prefix),
            ],
        )?;
        let (_p4, table_set) = storage_set(
            gpu,
            "alias table set",
            &self.alias_table,
            &[
                (AliasTableBinding::AliasTableTexels.binding(), &input),
                (AliasTableBinding::AliasTableShares.binding(), &shares),
                (AliasTableBinding::AliasTablePrefix.binding(), &prefix),
                (AliasTableBinding::AliasOut.binding(), &out),
            ],
        )?;
        let push = [n as i32, block as i32];
        let b = blocks as u32;
        let gpu_ms = self.chain(&[
            (&self.alias_sums, sums_set, &push, b),
            (&self.alias_fixed, fixed_set, &push, b),
            (&self.alias_prefix, prefix_set, &push, b),
            (&self.alias_table, table_set, &push, n as u32),
        ])?;
        let words: &[[u32; 2]] = bytemuck::cast_slice(&shares.mapped()[..n * 8]);
        let shares = words
            .iter()
            .map(|w| ((w[1] as u64) << 32) | w[0] as u64)
            .collect();
        let data = bytemuck::cast_slice(&out.mapped()[..2 * n * 16]).to_vec();
        Ok(Some((GpuAlias { data, shares }, ComputeTime { gpu_ms })))
    }
}
