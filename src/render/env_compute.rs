//! The environment's precomputes as GPU compute passes (docs/math.md
//! section 5.7), for a map that changes: each pass's f64 twin is its CPU
//! oracle (`tests/env_compute.rs`), and the CPU path stays for `eval`,
//! the references and the cache. So far: the cube from an equirect
//! (`shaders/cube_from_equirect.comp`, docs/math.md section 7.1), the
//! SH projection (`shaders/sh_project.comp`, `shaders/sh_reduce.comp`),
//! the glossy prefilter (`shaders/prefilter.comp`, section 14.2.1), the
//! irradiance cube by direct sum (`shaders/irradiance_map.comp`), the
//! faces' DCT tables ([`dct`]), the glossy blocks' means ([`blocks`]) and
//! the importance table of the shadow rays ([`alias`]).

mod alias;
mod blocks;
mod dct;

pub use alias::GpuAlias;

use super::layout::{
    AliasFixedBinding, AliasPrefixBinding, AliasSumsBinding, AliasTableBinding, BlockMeansBinding,
    CubeFromEquirectBinding, DctColsBinding, DctRowsBinding, IrradianceMapBinding,
    PrefilterBinding, ShProjectBinding, ShReduceBinding, stage_set_layout,
};
use super::shaders::spirv_words;
use crate::env::cubemap::Cubemap;
use crate::env::load::HdrImage;
use crate::env::prefilter_plan::{level_plans, mips, tile_chunks, tiles};
use crate::env::resample::gather_side;
use crate::gpu::{Buffer, DescriptorPool, Gpu, GpuError, Pipeline, QueryPool, Resource, write_set};
use crate::shading::env_phong::{PREFILTER_LEVELS, prefilter_level_offset};
use crate::shading::env_sh::{SH_MAX_ORDER, sh_count};
use crate::shading::quadrature::gauss_legendre;
use ash::vk;
use gpu_allocator::MemoryLocation;
use std::sync::Arc;

const SH_PROJECT_COMP: &[u8] = include_bytes!(concat!(env!("OUT_DIR"), "/sh_project.comp.spv"));
const SH_REDUCE_COMP: &[u8] = include_bytes!(concat!(env!("OUT_DIR"), "/sh_reduce.comp.spv"));
const PREFILTER_COMP: &[u8] = include_bytes!(concat!(env!("OUT_DIR"), "/prefilter.comp.spv"));
const IRRADIANCE_MAP_COMP: &[u8] =
    include_bytes!(concat!(env!("OUT_DIR"), "/irradiance_map.comp.spv"));
const BLOCK_MEANS_COMP: &[u8] = include_bytes!(concat!(env!("OUT_DIR"), "/block_means.comp.spv"));
const DCT_ROWS_COMP: &[u8] = include_bytes!(concat!(env!("OUT_DIR"), "/dct_rows.comp.spv"));
const DCT_COLS_COMP: &[u8] = include_bytes!(concat!(env!("OUT_DIR"), "/dct_cols.comp.spv"));
const ALIAS_SUMS_COMP: &[u8] = include_bytes!(concat!(env!("OUT_DIR"), "/alias_sums.comp.spv"));
const ALIAS_FIXED_COMP: &[u8] = include_bytes!(concat!(env!("OUT_DIR"), "/alias_fixed.comp.spv"));
const ALIAS_PREFIX_COMP: &[u8] = include_bytes!(concat!(env!("OUT_DIR"), "/alias_prefix.comp.spv"));
const ALIAS_TABLE_COMP: &[u8] = include_bytes!(concat!(env!("OUT_DIR"), "/alias_table.comp.spv"));
const CUBE_FROM_EQUIRECT_COMP: &[u8] =
    include_bytes!(concat!(env!("OUT_DIR"), "/cube_from_equirect.comp.spv"));
/// On lavapipe, the widest equirect the GPU gathers from, and the widest
/// in cube face sizes: sub-cells near the pole loop over much of a row
/// (a pole texel's loops grow with the width times the sub-cells a side),
/// and lavapipe ends an invocation's loops after 65535 iterations
/// (docs/math.md sections 7.1 and 14.2.1). The tests run 1024 and 2048
/// wide into faces of 64, 2:1 maps; anything else is resampled on the CPU
/// there. Other devices have no such limit.
pub const MAX_LAVAPIPE_WIDTH: usize = 2048;
pub const MAX_LAVAPIPE_WIDTH_PER_FACE: usize = 32;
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

/// One dispatch of [`EnvCompute::chain`]: a pipeline, its set, its
/// push constants and its invocations.
type Step<'a> = (&'a Pipeline, vk::DescriptorSet, &'a [i32], u32);

/// A pass's texels (rgb) and the GPU time of its dispatches.
pub type Made = (Vec<[f64; 3]>, ComputeTime);

/// The compute pipelines of the environment's precomputes, made once.
pub struct EnvCompute {
    gpu: Arc<Gpu>,
    sh_project: Pipeline,
    sh_reduce: Pipeline,
    cube_from_equirect: Pipeline,
    prefilter: Pipeline,
    irradiance_map: Pipeline,
    dct_rows: Pipeline,
    dct_cols: Pipeline,
    block_means: Pipeline,
    alias_sums: Pipeline,
    alias_fixed: Pipeline,
    alias_prefix: Pipeline,
    alias_table: Pipeline,
}

impl EnvCompute {
    pub fn new(gpu: &Arc<Gpu>) -> Result<EnvCompute, GpuError> {
        // One compute pipeline: its name, SPIR-V, binding enum (from
        // shaders/layout.txt) and push-constant bytes.
        macro_rules! pipeline {
            ($name:expr, $spv:expr, $bindings:ty, $push:expr) => {
                Pipeline::compute(
                    gpu,
                    $name,
                    &spirv_words($spv),
                    &stage_set_layout(
                        <$bindings>::ALL.map(|b| (b.binding(), b.kind())),
                        vk::ShaderStageFlags::COMPUTE,
                    ),
                    $push,
                )?
            };
        }
        let sh_project = pipeline!("sh project", SH_PROJECT_COMP, ShProjectBinding, 4);
        let sh_reduce = pipeline!("sh reduce", SH_REDUCE_COMP, ShReduceBinding, 4);
        let cube_from_equirect = pipeline!(
            "cube from equirect",
            CUBE_FROM_EQUIRECT_COMP,
            CubeFromEquirectBinding,
            16
        );
        let prefilter = pipeline!("prefilter", PREFILTER_COMP, PrefilterBinding, 40);
        let irradiance_map = pipeline!(
            "irradiance map",
            IRRADIANCE_MAP_COMP,
            IrradianceMapBinding,
            16
        );
        let dct_rows = pipeline!("dct rows", DCT_ROWS_COMP, DctRowsBinding, 4);
        let dct_cols = pipeline!("dct cols", DCT_COLS_COMP, DctColsBinding, 4);
        let block_means = pipeline!("block means", BLOCK_MEANS_COMP, BlockMeansBinding, 8);
        let alias_sums = pipeline!("alias sums", ALIAS_SUMS_COMP, AliasSumsBinding, 8);
        let alias_fixed = pipeline!("alias fixed", ALIAS_FIXED_COMP, AliasFixedBinding, 8);
        let alias_prefix = pipeline!("alias prefix", ALIAS_PREFIX_COMP, AliasPrefixBinding, 8);
        let alias_table = pipeline!("alias table", ALIAS_TABLE_COMP, AliasTableBinding, 8);
        Ok(EnvCompute {
            gpu: gpu.clone(),
            alias_sums,
            alias_fixed,
            alias_prefix,
            alias_table,
            dct_rows,
            dct_cols,
            block_means,
            sh_project,
            sh_reduce,
            cube_from_equirect,
            prefilter,
            irradiance_map,
        })
    }

    /// The `r`-sized irradiance cube of `cube` by direct sum
    /// (`crate::env::irradiance_direct`'s route in f32: every source
    /// texel's exact vector moment against each output texel's centre),
    /// and the GPU time of its dispatches. `None` where one dispatch's
    /// 65535 workgroups do not hold the output texels (`r` above 836), or
    /// the source texels (32 bytes each) are over the device's
    /// `maxStorageBufferRange`.
    pub fn irradiance_map(&self, cube: &Cubemap, r: usize) -> Result<Option<Made>, GpuError> {
        use crate::env::irradiance_direct::irradiance_chunks;
        let count = 6 * r * r;
        let input_bytes = (cube.texels.len() * 32) as u64;
        if count.div_ceil(WORKGROUP as usize) > 65535
            || input_bytes > self.gpu.max_storage_buffer_range
        {
            return Ok(None);
        }
        let gpu = &self.gpu;
        let texels: Vec<[f32; 4]> = cube
            .moment
            .iter()
            .zip(&cube.texels)
            .flat_map(|(m, l)| {
                [
                    [m.x as f32, m.y as f32, m.z as f32, 0.0],
                    [l[0] as f32, l[1] as f32, l[2] as f32, 0.0],
                ]
            })
            .collect();
        let storage = vk::BufferUsageFlags::STORAGE_BUFFER;
        let input = Buffer::with_data(gpu, "irradiance texels", storage, &texels)?;
        let out = self.readback("irradiance cube", count)?;
        let (_pool, set) = storage_set(
            gpu,
            "irradiance sets",
            &self.irradiance_map,
            &[
                (IrradianceMapBinding::IrradianceTexels.binding(), &input),
                (IrradianceMapBinding::IrradianceOut.binding(), &out),
            ],
        )?;
        let pushes: Vec<(Vec<i32>, u32)> = irradiance_chunks(cube.size)
            .into_iter()
            .map(|(t0, t1)| (vec![r as i32, t0 as i32, t1 as i32, 0], count as u32))
            .collect();
        let gpu_ms = self.dispatches(&self.irradiance_map, set, &pushes)?;
        Ok(Some((read_rgb(&out, count), ComputeTime { gpu_ms })))
    }

    /// `img` gathered into faces of `m` (`crate::env::resample`'s route in
    /// f32, at its `gather_side`), and the GPU time of the pass. `None`
    /// where the GPU does not take it: on lavapipe a map wider than
    /// [`MAX_LAVAPIPE_WIDTH`], or than [`MAX_LAVAPIPE_WIDTH_PER_FACE`] times
    /// `m`, or not 2:1; anywhere a map over the device's
    /// `maxStorageBufferRange`, or more texels than a dispatch's 65535
    /// workgroups hold (`m` above 836).
    pub fn cube_from_equirect(
        &self,
        img: &HdrImage,
        m: usize,
    ) -> Result<Option<(Cubemap, ComputeTime)>, GpuError> {
        let count = 6 * m * m;
        let (w, h) = (img.width, img.height);
        let lavapipe_limit =
            w > MAX_LAVAPIPE_WIDTH || w > MAX_LAVAPIPE_WIDTH_PER_FACE * m || 2 * h != w;
        let buffer = (w * h * 16) as u64 > self.gpu.max_storage_buffer_range;
        if (self.gpu.cpu_device && lavapipe_limit)
            || buffer
            || count.div_ceil(WORKGROUP as usize) > 65535
        {
            return Ok(None);
        }
        let gpu = &self.gpu;
        let n = gather_side(img.width, img.height, m);
        let texels: Vec<[f32; 4]> = img.texels.iter().map(|t| [t[0], t[1], t[2], 0.0]).collect();
        let storage = vk::BufferUsageFlags::STORAGE_BUFFER;
        let input = Buffer::with_data(gpu, "equirect", storage, &texels)?;
        let out = self.readback("equirect cube", count)?;
        let (_pool, set) = storage_set(
            gpu,
            "equirect sets",
            &self.cube_from_equirect,
            &[
                (CubeFromEquirectBinding::Equirect.binding(), &input),
                (CubeFromEquirectBinding::EquirectCube.binding(), &out),
            ],
        )?;
        let push = [m, n, img.width, img.height].map(|v| v as i32);
        let gpu_ms = self.dispatches(
            &self.cube_from_equirect,
            set,
            &[(push.to_vec(), count as u32)],
        )?;
        let cube = Cubemap::from_texels(m, read_rgb(&out, count));
        Ok(Some((cube, ComputeTime { gpu_ms })))
    }

    /// The data of `env-phong-prefiltered:R` for `cube`
    /// (`crate::env::prefilter_plan`'s rule in f32; the layout of
    /// `crate::env::prefilter::prefilter`), and the GPU time of its passes.
    pub fn prefilter(
        &self,
        cube: &Cubemap,
        r: usize,
    ) -> Result<(Vec<[f64; 3]>, ComputeTime), GpuError> {
        let gpu = &self.gpu;
        let plans = level_plans(cube.size, r);
        let mut sizes: Vec<usize> = plans.iter().map(|p| p.src).collect();
        sizes.dedup();
        let vec4 = |v: &[f64]| {
            [
                v[0] as f32,
                v[1] as f32,
                v[2] as f32,
                *v.get(3).unwrap_or(&0.0) as f32,
            ]
        };
        let (mut mip_data, mut mip_off) = (Vec::new(), Vec::new());
        for (size, mip) in sizes.iter().zip(mips(cube, &sizes)) {
            mip_off.push((*size, mip_data.len()));
            mip_data.extend(mip.iter().map(|t| vec4(t)));
        }
        let (mut tile_data, mut rule_data, mut push) = (Vec::new(), Vec::new(), Vec::new());
        for (j, plan) in plans.iter().enumerate() {
            let mip = mip_off
                .iter()
                .find(|(s, _)| *s == plan.src)
                .map_or(0, |m| m.1);
            for (k0, k1) in tile_chunks(plan) {
                let p = [
                    j,
                    plan.size,
                    plan.src,
                    plan.q,
                    mip,
                    tile_data.len(),
                    rule_data.len(),
                    prefilter_level_offset(r, j),
                    k0,
                    k1,
                ];
                push.push((p.map(|v| v as i32), 6 * plan.size * plan.size));
            }
            tile_data.extend(tiles(plan.src, plan.reach_cos).iter().map(|t| vec4(t)));
            rule_data.extend(
                gauss_legendre(plan.q)
                    .iter()
                    .map(|&(x, w)| vec4(&[x, w, 0.0])),
            );
        }
        let count = prefilter_level_offset(r, PREFILTER_LEVELS);
        let storage = vk::BufferUsageFlags::STORAGE_BUFFER;
        let mips_buf = Buffer::with_data(gpu, "prefilter mips", storage, &mip_data)?;
        let tiles_buf = Buffer::with_data(gpu, "prefilter tiles", storage, &tile_data)?;
        let rules_buf = Buffer::with_data(gpu, "prefilter rules", storage, &rule_data)?;
        let out = self.readback("prefiltered levels", count)?;
        let (_pool, set) = storage_set(
            gpu,
            "prefilter sets",
            &self.prefilter,
            &[
                (PrefilterBinding::PrefilterMips.binding(), &mips_buf),
                (PrefilterBinding::PrefilterTiles.binding(), &tiles_buf),
                (PrefilterBinding::PrefilterRules.binding(), &rules_buf),
                (PrefilterBinding::PrefilterOut.binding(), &out),
            ],
        )?;
        // A level's chunks add to what the one before wrote.
        let push: Vec<(Vec<i32>, u32)> =
            push.iter().map(|(p, n)| (p.to_vec(), *n as u32)).collect();
        let gpu_ms = self.dispatches(&self.prefilter, set, &push)?;
        let data = read_rgb(&out, count);
        Ok((data, ComputeTime { gpu_ms }))
    }

    /// Dispatches `pipeline` with `set` once per push (its constants and
    /// invocations, workgroups of [`WORKGROUP`]), each after the one
    /// before has written (a dispatch may add to what the last wrote),
    /// then makes the writes visible to the host; the GPU time, ms.
    fn dispatches(
        &self,
        pipeline: &Pipeline,
        set: vk::DescriptorSet,
        pushes: &[(Vec<i32>, u32)],
    ) -> Result<f64, GpuError> {
        let steps: Vec<Step> = pushes
            .iter()
            .map(|(p, n)| (pipeline, set, &p[..], *n))
            .collect();
        self.chain(&steps)
    }

    /// Dispatches each step (a pipeline, its set, its constants and
    /// invocations) after the one before has written, then makes the
    /// writes visible to the host; the GPU time, ms.
    fn chain(&self, steps: &[Step]) -> Result<f64, GpuError> {
        self.timed(|d, cmd| {
            // SAFETY: recording; the caller's sets and buffers outlive the
            // wait; a barrier between dispatches.
            unsafe {
                for &(pipeline, set, p, n) in steps {
                    dispatch(d, cmd, pipeline, set, p, (n, WORKGROUP));
                    shader_writes_visible(d, cmd, vk::PipelineStageFlags2::COMPUTE_SHADER);
                }
                shader_writes_visible(d, cmd, vk::PipelineStageFlags2::HOST);
            }
        })
    }

    /// A storage buffer of `count` vec4s the host reads back.
    fn readback(&self, name: &str, count: usize) -> Result<Buffer, GpuError> {
        Buffer::new(
            &self.gpu,
            name,
            (count * 16) as u64,
            vk::BufferUsageFlags::STORAGE_BUFFER,
            MemoryLocation::GpuToCpu,
        )
    }

    /// Records `record` between two timestamps, submits and waits; the
    /// GPU time between them, ms.
    fn timed(&self, record: impl FnOnce(&ash::Device, vk::CommandBuffer)) -> Result<f64, GpuError> {
        let gpu = &self.gpu;
        let queries = QueryPool::timestamps(gpu, "compute timestamps", 2)?;
        let d = &gpu.device;
        gpu.submit_and_wait(|cmd| {
            // SAFETY: the command buffer is recording; the pool lives until
            // the wait returns.
            unsafe {
                d.cmd_reset_query_pool(cmd, queries.raw, 0, 2);
                d.cmd_write_timestamp2(cmd, vk::PipelineStageFlags2::ALL_COMMANDS, queries.raw, 0);
            }
            record(d, cmd);
            // SAFETY: as above.
            unsafe {
                d.cmd_write_timestamp2(cmd, vk::PipelineStageFlags2::ALL_COMMANDS, queries.raw, 1);
            }
        })?;
        let ns = queries.read_ns()?;
        Ok((ns[1] - ns[0]) * 1e-6)
    }

    /// The SH coefficients of `cube` to [`SH_MAX_ORDER`] (index `l^2 + l +
    /// m`), the plain quadrature of `crate::env::sh::sh_project_row` and
    /// `sh_reduce` in f32, and the GPU time of the two passes.
    pub fn sh_project(&self, cube: &Cubemap) -> Result<(Vec<[f64; 3]>, ComputeTime), GpuError> {
        let gpu = &self.gpu;
        let m = cube.size;
        let n = sh_count(SH_MAX_ORDER);
        let rows = 6 * m;
        if (cube.texels.len() * 16) as u64 > gpu.max_storage_buffer_range {
            return Err(GpuError::Alloc {
                name: "sh cube".into(),
                reason: "over the device's maxStorageBufferRange".into(),
            });
        }
        let storage = vk::BufferUsageFlags::STORAGE_BUFFER;
        let input = Buffer::with_data(gpu, "sh cube", storage, &texel_vec4s(cube, None))?;
        let partial = Buffer::new(
            gpu,
            "sh rows",
            (rows * n * 16) as u64,
            storage,
            MemoryLocation::GpuOnly,
        )?;
        let out = self.readback("sh coefficients", n)?;
        let [(_p1, project_set), (_p2, reduce_set)] = chained_sets(
            gpu,
            "sh sets",
            (
                (
                    &self.sh_project,
                    [
                        ShProjectBinding::ShCube.binding(),
                        ShProjectBinding::ShRows.binding(),
                    ],
                ),
                (
                    &self.sh_reduce,
                    [
                        ShReduceBinding::ShRowsIn.binding(),
                        ShReduceBinding::ShCoeffs.binding(),
                    ],
                ),
            ),
            (&input, &partial, &out),
        )?;
        let (m_i, rows_i) = (m as i32, rows as i32);
        let gpu_ms = self.chain(&[
            (&self.sh_project, project_set, &[m_i], rows as u32),
            (&self.sh_reduce, reduce_set, &[rows_i], n as u32),
        ])?;
        let coeffs = read_rgb(&out, n);
        Ok((coeffs, ComputeTime { gpu_ms }))
    }
}

/// A set of `pipeline`'s layout from a pool of its own, its storage
/// bindings written: `(binding, buffer)`. The pool must outlive the set's
/// use.
fn storage_set(
    gpu: &Arc<Gpu>,
    name: &str,
    pipeline: &Pipeline,
    bindings: &[(u32, &Buffer)],
) -> Result<(DescriptorPool, vk::DescriptorSet), GpuError> {
    let pool = DescriptorPool::new(gpu, name, 1)?;
    let set = pool.allocate(pipeline.set_layout)?;
    let writes: Vec<_> = bindings
        .iter()
        .map(|(b, buf)| {
            (
                *b,
                vk::DescriptorType::STORAGE_BUFFER,
                Resource::Buffer(buf.raw),
            )
        })
        .collect();
    // SAFETY: a fresh set, not in use; the caller keeps the buffers alive
    // while it is.
    unsafe { write_set(gpu, set, &writes) };
    Ok((pool, set))
}

/// `cube`'s texels as the passes read them: RGB in f32, and `w`'s value
/// for each texel (or 0) in the fourth channel.
fn texel_vec4s(cube: &Cubemap, w: Option<&[f64]>) -> Vec<[f32; 4]> {
    let w = |i: usize| w.map_or(0.0, |w| w[i] as f32);
    cube.texels
        .iter()
        .enumerate()
        .map(|(i, t)| [t[0] as f32, t[1] as f32, t[2] as f32, w(i)])
        .collect()
}

/// A pass's pipeline and the bindings of what it reads and writes.
type PassBindings<'a> = (&'a Pipeline, [u32; 2]);

/// The sets of two passes chained through `mid`: the first reads `input`
/// and writes `mid`, the second reads `mid` and writes `out`. The pools
/// must outlive the sets' use.
fn chained_sets(
    gpu: &Arc<Gpu>,
    name: &str,
    (first, second): (PassBindings, PassBindings),
    (input, mid, out): (&Buffer, &Buffer, &Buffer),
) -> Result<[(DescriptorPool, vk::DescriptorSet); 2], GpuError> {
    let a = storage_set(
        gpu,
        &format!("{name} 1"),
        first.0,
        &[(first.1[0], input), (first.1[1], mid)],
    )?;
    let b = storage_set(
        gpu,
        &format!("{name} 2"),
        second.0,
        &[(second.1[0], mid), (second.1[1], out)],
    )?;
    Ok([a, b])
}

/// The first `n` vec4s a pass wrote to `out`, their RGB in f64.
fn read_rgb(out: &Buffer, n: usize) -> Vec<[f64; 3]> {
    let words: &[[f32; 4]] = bytemuck::cast_slice(&out.mapped()[..n * 16]);
    words
        .iter()
        .map(|c| [c[0] as f64, c[1] as f64, c[2] as f64])
        .collect()
}

/// Binds `pipeline` and `set`, pushes the `i32` constants and dispatches
/// enough workgroups of `workgroup` for `invocations`.
///
/// # Safety
/// `cmd` must be recording and everything bound must outlive it.
unsafe fn dispatch(
    d: &ash::Device,
    cmd: vk::CommandBuffer,
    pipeline: &Pipeline,
    set: vk::DescriptorSet,
    constants: &[i32],
    (invocations, workgroup): (u32, u32),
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
            bytemuck::cast_slice(constants),
        );
        d.cmd_dispatch(cmd, invocations.div_ceil(workgroup), 1, 1);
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
        // Read, and written again (the prefilter's chunks add in place).
        vk::AccessFlags2::SHADER_STORAGE_READ | vk::AccessFlags2::SHADER_STORAGE_WRITE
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
