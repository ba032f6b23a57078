//! The faces' DCT tables on the GPU (docs/math.md section 5.7): the three
//! images `env-dct`, `env-dct-plain` and `env-dct-paper` read, by two
//! separable passes (`shaders/dct_rows.comp`, `shaders/dct_cols.comp`;
//! twins `crate::env::dct::{dct_row_sums, dct_col_sums}`).

use super::{ComputeTime, EnvCompute, WORKGROUP, chained_sets, texel_vec4s};
use crate::env::cubemap::Cubemap;
use crate::env::dct::from_separable;
use crate::gpu::{Buffer, GpuError};
use crate::render::layout::{DctColsBinding, DctRowsBinding};
use crate::shading::env_dct::FaceCoefficients;
use ash::vk;
use gpu_allocator::MemoryLocation;

impl EnvCompute {
    /// The full `M x M` tables of `cube`'s three images in
    /// [`crate::env::dct::all_images`]'s order (radiance, folded, folded
    /// residual), the two passes in f32 and the residual formed from the
    /// folded and weight tables on the CPU
    /// ([`crate::env::dct::from_separable`]: the faces' means, one pass
    /// over the texels); and the GPU time of the passes. `None` where the
    /// `6 M^2` invocations do not fit one dispatch's 65535 workgroups (`M`
    /// above 836) or a buffer is over the device's `maxStorageBufferRange`.
    /// Each invocation loops `M` times, within lavapipe's 65535.
    pub fn dct_tables(
        &self,
        cube: &Cubemap,
    ) -> Result<Option<([FaceCoefficients; 3], ComputeTime)>, GpuError> {
        let gpu = &self.gpu;
        let m = cube.size;
        let cells = 6 * m * m;
        let bytes = (cells * 3 * 16) as u64;
        if cells.div_ceil(WORKGROUP as usize) > 65535 || bytes > gpu.max_storage_buffer_range {
            return Ok(None);
        }
        let storage = vk::BufferUsageFlags::STORAGE_BUFFER;
        let input = Buffer::with_data(gpu, "dct cube", storage, &texel_vec4s(cube, None))?;
        let rows = Buffer::new(gpu, "dct rows", bytes, storage, MemoryLocation::GpuOnly)?;
        let out = self.readback("dct tables", cells * 3)?;
        let [(_p1, rows_set), (_p2, cols_set)] = chained_sets(
            gpu,
            "dct sets",
            (
                (
                    &self.dct_rows,
                    [
                        DctRowsBinding::DctCube.binding(),
                        DctRowsBinding::DctRows.binding(),
                    ],
                ),
                (
                    &self.dct_cols,
                    [
                        DctColsBinding::DctRowsIn.binding(),
                        DctColsBinding::DctOut.binding(),
                    ],
                ),
            ),
            (&input, &rows, &out),
        )?;
        let (n, m_i) = (cells as u32, m as i32);
        let gpu_ms = self.chain(&[
            (&self.dct_rows, rows_set, &[m_i], n),
            (&self.dct_cols, cols_set, &[m_i], n),
        ])?;
        let words: &[[f32; 4]] = bytemuck::cast_slice(&out.mapped()[..cells * 3 * 16]);
        let rgb = |w: &[f32; 4]| [w[0] as f64, w[1] as f64, w[2] as f64];
        let tables: Vec<[[f64; 3]; 3]> = words
            .chunks_exact(3)
            .map(|t| [rgb(&t[0]), rgb(&t[1]), rgb(&t[2])])
            .collect();
        Ok(Some((
            from_separable(cube, &tables),
            ComputeTime { gpu_ms },
        )))
    }
}
