//! The environment's precomputes as GPU compute passes (docs/math.md
//! section 5.7), for a map that changes: each pass's f64 twin is its CPU
//! oracle (`tests/env_compute.rs`), and the CPU path stays for `eval`,
//! the references and the cache. So far: the SH projection
//! (`shaders/sh_project.comp`, `shaders/sh_reduce.comp`).

use super::layout::{ShProjectBinding, ShReduceBinding, stage_set_layout};
use super::shaders::spirv_words;
use crate::env::cubemap::Cubemap;
use crate::gpu::{Buffer, DescriptorPool, Gpu, GpuError, Pipeline, QueryPool, Resource, write_set};
use crate::shading::env_sh::{SH_MAX_ORDER, sh_count};
use ash::vk;
use gpu_allocator::MemoryLocation;
use std::sync::Arc;

const SH_PROJECT_COMP: &[u8] = include_bytes!(concat!(env!("OUT_DIR"), "/sh_project.comp.spv"));
const SH_REDUCE_COMP: &[u8] = include_bytes!(concat!(env!("OUT_DIR"), "/sh_reduce.comp.spv"));
/// Invocations a workgroup (`local_size_x` of the shaders).
const WORKGROUP: u32 = 64;

/// What a compute precompute returns beside its data: the GPU time of its
/// passes (timestamps), ms. On lavapipe these read the work on a device's
/// first call only (1.1 ms on later calls that take 50 ms): time the call
/// where the cost of a change matters (`report dynamic-env` does).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ComputeTime {
    pub gpu_ms: f64,
}

/// The compute pipelines of the environment's precomputes, made once.
pub struct EnvCompute {
    gpu: Arc<Gpu>,
    sh_project: Pipeline,
    sh_reduce: Pipeline,
}

impl EnvCompute {
    pub fn new(gpu: &Arc<Gpu>) -> Result<EnvCompute, GpuError> {
        let stage = vk::ShaderStageFlags::COMPUTE;
        let sh_project = Pipeline::compute(
            gpu,
            "sh project",
            &spirv_words(SH_PROJECT_COMP),
            &stage_set_layout(
                ShProjectBinding::ALL.map(|b| (b.binding(), b.kind())),
                stage,
            ),
            4,
        )?;
        let sh_reduce = Pipeline::compute(
            gpu,
            "sh reduce",
            &spirv_words(SH_REDUCE_COMP),
            &stage_set_layout(ShReduceBinding::ALL.map(|b| (b.binding(), b.kind())), stage),
            4,
        )?;
        Ok(EnvCompute {
            gpu: gpu.clone(),
            sh_project,
            sh_reduce,
        })
    }

    /// The SH coefficients of `cube` to [`SH_MAX_ORDER`] (index `l^2 + l +
    /// m`), the plain quadrature of `crate::env::sh::sh_project_row` and
    /// `sh_reduce` in f32, and the GPU time of the two passes.
    pub fn sh_project(&self, cube: &Cubemap) -> Result<(Vec<[f64; 3]>, ComputeTime), GpuError> {
        let gpu = &self.gpu;
        let m = cube.size;
        let n = sh_count(SH_MAX_ORDER);
        let rows = 6 * m;
        let texels: Vec<[f32; 4]> = cube
            .texels
            .iter()
            .map(|t| [t[0] as f32, t[1] as f32, t[2] as f32, 0.0])
            .collect();
        let storage = vk::BufferUsageFlags::STORAGE_BUFFER;
        let input = Buffer::with_data(gpu, "sh cube", storage, &texels)?;
        let partial = Buffer::new(
            gpu,
            "sh rows",
            (rows * n * 16) as u64,
            storage,
            MemoryLocation::GpuOnly,
        )?;
        let out = Buffer::new(
            gpu,
            "sh coefficients",
            (n * 16) as u64,
            storage,
            MemoryLocation::GpuToCpu,
        )?;
        let pool = DescriptorPool::new(gpu, "sh sets", 2)?;
        let project_set = pool.allocate(self.sh_project.set_layout)?;
        let reduce_set = pool.allocate(self.sh_reduce.set_layout)?;
        let ty = vk::DescriptorType::STORAGE_BUFFER;
        // SAFETY: fresh sets, not in use; the buffers outlive the submission.
        unsafe {
            write_set(
                gpu,
                project_set,
                &[
                    (
                        ShProjectBinding::ShCube.binding(),
                        ty,
                        Resource::Buffer(input.raw),
                    ),
                    (
                        ShProjectBinding::ShRows.binding(),
                        ty,
                        Resource::Buffer(partial.raw),
                    ),
                ],
            );
            write_set(
                gpu,
                reduce_set,
                &[
                    (
                        ShReduceBinding::ShRowsIn.binding(),
                        ty,
                        Resource::Buffer(partial.raw),
                    ),
                    (
                        ShReduceBinding::ShCoeffs.binding(),
                        ty,
                        Resource::Buffer(out.raw),
                    ),
                ],
            );
        }
        let queries = QueryPool::timestamps(gpu, "sh timestamps", 2)?;
        let d = &gpu.device;
        gpu.submit_and_wait(|cmd| {
            // SAFETY: the command buffer is recording; every object used
            // lives until the wait returns.
            unsafe {
                d.cmd_reset_query_pool(cmd, queries.raw, 0, 2);
                d.cmd_write_timestamp2(cmd, vk::PipelineStageFlags2::ALL_COMMANDS, queries.raw, 0);
                dispatch(d, cmd, &self.sh_project, project_set, m as i32, rows as u32);
                shader_writes_visible(d, cmd, vk::PipelineStageFlags2::COMPUTE_SHADER);
                dispatch(d, cmd, &self.sh_reduce, reduce_set, rows as i32, n as u32);
                shader_writes_visible(d, cmd, vk::PipelineStageFlags2::HOST);
                d.cmd_write_timestamp2(cmd, vk::PipelineStageFlags2::ALL_COMMANDS, queries.raw, 1);
            }
        })?;
        let ns = queries.read_ns()?;
        let words: &[[f32; 4]] = bytemuck::cast_slice(&out.mapped()[..n * 16]);
        let coeffs = words
            .iter()
            .map(|c| [c[0] as f64, c[1] as f64, c[2] as f64])
            .collect();
        Ok((
            coeffs,
            ComputeTime {
                gpu_ms: (ns[1] - ns[0]) * 1e-6,
            },
        ))
    }
}

/// Binds `pipeline` and `set`, pushes the one `i32` constant and dispatches
/// enough workgroups for `invocations`.
///
/// # Safety
/// `cmd` must be recording and everything bound must outlive it.
unsafe fn dispatch(
    d: &ash::Device,
    cmd: vk::CommandBuffer,
    pipeline: &Pipeline,
    set: vk::DescriptorSet,
    constant: i32,
    invocations: u32,
) {
    // SAFETY: the caller's contract.
    unsafe {
        d.cmd_bind_pipeline(cmd, vk::PipelineBindPoint::COMPUTE, pipeline.raw);
        d.cmd_bind_descriptor_sets(
            cmd,
            vk::PipelineBindPoint::COMPUTE,
            pipeline.layout,
            0,
            &[set],
            &[],
        );
        d.cmd_push_constants(
            cmd,
            pipeline.layout,
            vk::ShaderStageFlags::COMPUTE,
            0,
            &constant.to_le_bytes(),
        );
        d.cmd_dispatch(cmd, invocations.div_ceil(WORKGROUP), 1, 1);
    }
}

/// Makes the compute shaders' writes visible to the stage `next` (the next
/// pass's shaders, or the host's reads).
///
/// # Safety
/// `cmd` must be recording.
unsafe fn shader_writes_visible(
    d: &ash::Device,
    cmd: vk::CommandBuffer,
    next: vk::PipelineStageFlags2,
) {
    let access = if next == vk::PipelineStageFlags2::HOST {
        vk::AccessFlags2::HOST_READ
    } else {
        vk::AccessFlags2::SHADER_STORAGE_READ
    };
    let barrier = [vk::MemoryBarrier2::default()
        .src_stage_mask(vk::PipelineStageFlags2::COMPUTE_SHADER)
        .src_access_mask(vk::AccessFlags2::SHADER_STORAGE_WRITE)
        .dst_stage_mask(next)
        .dst_access_mask(access)];
    // SAFETY: the caller's contract.
    unsafe {
        d.cmd_pipeline_barrier2(
            cmd,
            &vk::DependencyInfo::default().memory_barriers(&barrier),
        )
    };
}
