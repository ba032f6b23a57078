//! The denoiser on the GPU: its two pipelines (a level of the filter, and
//! the last level that writes the frame's image), and per target size the
//! images it filters through and one descriptor set per level.

use crate::gpu::{Buffer, DescriptorPool, Gpu, Image, Pipeline, PipelineDesc, Resource, write_set};
use crate::render::RenderError;
use crate::render::layout::*;
use crate::render::shaders::{FULLSCREEN_VERT, spirv_words};
use crate::render::targets::{HDR_FORMAT, Targets};
use ash::vk;
use gpu_allocator::MemoryLocation;
use std::sync::Arc;

const LEVEL_FRAG: &[u8] = include_bytes!(concat!(env!("OUT_DIR"), "/denoise.frag.spv"));
const FINAL_FRAG: &[u8] = include_bytes!(concat!(env!("OUT_DIR"), "/denoise_final.frag.spv"));

/// The pair's format: f32, so that a fully lit neighbourhood's two sums
/// stay equal bit for bit through every level.
pub const RATIO_FORMAT: vk::Format = vk::Format::R32G32B32A32_SFLOAT;

/// The levels' push constants (`shaders/denoise.frag`'s `Push`).
#[repr(C)]
#[derive(Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
pub(in crate::render) struct DenoisePush {
    pub clip_to_camera: [f32; 16],
    /// x: the taps' spacing; y: 1 when the image averages jittered samples.
    pub step: [i32; 4],
}

const _: () = assert!(DENOISE_MAX_LEVELS == crate::technique::shadows::denoise::DENOISE_MAX_LEVELS);

const PUSH_BYTES: u32 = std::mem::size_of::<DenoisePush>() as u32;
const _: () = assert!(PUSH_BYTES == 80);

/// The images of one target size: the lighting pass's image (`lit`) and
/// pair (`pairs[0]`: shadowed, unshadowed), two pairs the levels write in
/// turn, the pair's read-back buffers, and each level's set.
pub(in crate::render) struct DenoiseImages {
    /// The targets' generation they were made for.
    pub generation: u64,
    pub lit: Image,
    pub pairs: [[Image; 2]; 3],
    /// The pair's read-back buffers, made when a frame reads the AOVs.
    pub readback: Option<[Buffer; 2]>,
    _pool: DescriptorPool,
    pub sets: Vec<vk::DescriptorSet>,
}

impl DenoiseImages {
    /// Level `i`'s source pair and the pair it writes (the last level
    /// writes the HDR target instead).
    pub fn source(i: u32) -> usize {
        if i == 0 {
            0
        } else {
            1 + ((i - 1) % 2) as usize
        }
    }
    pub fn destination(i: u32) -> usize {
        1 + (i % 2) as usize
    }
}

/// The two pipelines, made on the first denoised frame, and the images of
/// the current size.
pub(in crate::render) struct Denoiser {
    pub level: Pipeline,
    pub last: Pipeline,
    pub images: Option<DenoiseImages>,
}

impl Denoiser {
    pub fn new(gpu: &Arc<Gpu>) -> Result<Denoiser, RenderError> {
        let bindings = set_layout(DenoiseBinding::ALL.map(|b| (b.binding(), b.kind())));
        let make = |name: &str, spv: &[u8], formats: &[vk::Format]| {
            Pipeline::new(
                gpu,
                &PipelineDesc {
                    name,
                    vertex_spv: &spirv_words(FULLSCREEN_VERT),
                    fragment_spv: &spirv_words(spv),
                    color_formats: formats,
                    depth_format: None,
                    depth_compare: vk::CompareOp::LESS,
                    vertex: None,
                    bindings: &bindings,
                    push_constant_bytes: PUSH_BYTES,
                    blend: 0,
                },
            )
        };
        Ok(Denoiser {
            level: make("denoise level", LEVEL_FRAG, &[RATIO_FORMAT; 2])?,
            last: make("denoise last level", FINAL_FRAG, &[HDR_FORMAT])?,
            images: None,
        })
    }

    /// Makes the images and sets for `t` (generation `generation`) unless
    /// they are made, and the pair's read-back buffers if `readback`;
    /// `sampler` is the G-buffer's nearest sampler.
    pub fn ensure(
        &mut self,
        gpu: &Arc<Gpu>,
        t: &Targets,
        generation: u64,
        sampler: vk::Sampler,
        readback: bool,
    ) -> Result<(), RenderError> {
        let bytes = t.width as u64 * t.height as u64 * 16;
        let rb = |name: &str| {
            Buffer::new(
                gpu,
                name,
                bytes,
                vk::BufferUsageFlags::TRANSFER_DST,
                MemoryLocation::GpuToCpu,
            )
        };
        let pair_readback = || -> Result<[Buffer; 2], crate::gpu::GpuError> {
            Ok([
                rb("readback ratio shadowed")?,
                rb("readback ratio unshadowed")?,
            ])
        };
        if let Some(im) = self.images.as_mut().filter(|i| i.generation == generation) {
            if readback && im.readback.is_none() {
                im.readback = Some(pair_readback()?);
            }
            return Ok(());
        }
        self.images = None;
        let usage = vk::ImageUsageFlags::COLOR_ATTACHMENT
            | vk::ImageUsageFlags::SAMPLED
            | vk::ImageUsageFlags::TRANSFER_SRC;
        let img = |name: &str, format| {
            Image::new(
                gpu,
                name,
                t.width,
                t.height,
                format,
                usage,
                vk::ImageAspectFlags::COLOR,
            )
        };
        let pair = |k: usize| -> Result<[Image; 2], crate::gpu::GpuError> {
            Ok([
                img(&format!("ratio shadowed {k}"), RATIO_FORMAT)?,
                img(&format!("ratio unshadowed {k}"), RATIO_FORMAT)?,
            ])
        };
        let pool = DescriptorPool::new(gpu, "denoise descriptors", DENOISE_MAX_LEVELS)?;
        let lit = img("lit (before denoising)", HDR_FORMAT)?;
        let pairs = [pair(0)?, pair(1)?, pair(2)?];
        let mut sets = Vec::new();
        for i in 0..DENOISE_MAX_LEVELS {
            let set = pool.allocate(self.level.set_layout)?;
            let src = &pairs[DenoiseImages::source(i)];
            let writes = DenoiseBinding::ALL.map(|b| {
                use DenoiseBinding as D;
                let r = match b {
                    D::DenoiseShadowed => Resource::Image(src[0].view),
                    D::DenoiseUnshadowed => Resource::Image(src[1].view),
                    D::DenoiseBaseShadowed => Resource::Image(pairs[0][0].view),
                    D::DenoiseBaseUnshadowed => Resource::Image(pairs[0][1].view),
                    D::DenoiseLit => Resource::Image(lit.view),
                    D::DenoiseDepth => Resource::Image(t.depth.view),
                    D::DenoiseNormal => Resource::Image(t.gbuffer[0].view),
                    D::DenoiseSampler => Resource::Sampler(sampler),
                };
                (b.binding(), descriptor_type(b.kind()), r)
            });
            // SAFETY: a fresh set; the images live as long as it (dropped
            // together), the targets' views longer (a new generation
            // remakes these first).
            unsafe { write_set(gpu, set, &writes) };
            sets.push(set);
        }
        self.images = Some(DenoiseImages {
            generation,
            lit,
            pairs,
            readback: if readback {
                Some(pair_readback()?)
            } else {
                None
            },
            _pool: pool,
            sets,
        });
        Ok(())
    }
}
