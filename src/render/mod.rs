//! The deferred renderer: a G-buffer pass (world position, normal, albedo,
//! specular + shininess, depth), a fullscreen lighting pass compiled for
//! exactly the methods and parameters a frame uses, and a tonemap pass;
//! everything read back for capture (EXR/PNG) and for the GPU-vs-oracle
//! tests, with GPU timestamps per pass.

pub mod capture;
pub mod cli;
pub mod layout;

use crate::env::{EnvMethod, Environment};
use crate::gpu::{
    Buffer, DescriptorPool, Gpu, GpuError, Image, Pipeline, PipelineDesc, QueryPool, Sampler,
    subresource,
};
use crate::scene::{Scene, Texture, Wrap};
use crate::shader_compiler::{Resolved, compile};
use crate::shading::env_dct::FaceCoefficients;
use crate::shading::{AreaMethod, DistanceModel};
use ash::vk;
use gpu_allocator::MemoryLocation;
use layout::*;
use std::collections::HashMap;
use std::sync::Arc;
use thiserror::Error;

#[derive(Debug, Error)]
pub enum RenderError {
    #[error(transparent)]
    Gpu(#[from] GpuError),
    #[error(transparent)]
    Env(#[from] crate::env::EnvError),
    #[error("{0}")]
    Unsupported(String),
}

const GBUFFER_VERT: &[u8] = include_bytes!(concat!(env!("OUT_DIR"), "/gbuffer.vert.spv"));
const GBUFFER_FRAG: &[u8] = include_bytes!(concat!(env!("OUT_DIR"), "/gbuffer.frag.spv"));
const FULLSCREEN_VERT: &[u8] = include_bytes!(concat!(env!("OUT_DIR"), "/fullscreen.vert.spv"));
const TONEMAP_FRAG: &[u8] = include_bytes!(concat!(env!("OUT_DIR"), "/tonemap.frag.spv"));
const LIGHTING_SRC: &str = include_str!(concat!(env!("OUT_DIR"), "/lighting.frag.glsl"));
const LIGHTING_LINES: &str = include_str!(concat!(env!("OUT_DIR"), "/lighting.frag.lines"));

fn words(bytes: &[u8]) -> Vec<u32> {
    bytes
        .chunks_exact(4)
        .map(|c| u32::from_le_bytes([c[0], c[1], c[2], c[3]]))
        .collect()
}

/// G-buffer formats: all RGBA32F so the AOVs hold exactly what lighting read.
const GBUF_FORMAT: vk::Format = vk::Format::R32G32B32A32_SFLOAT;
const DEPTH_FORMAT: vk::Format = vk::Format::D32_SFLOAT;
const HDR_FORMAT: vk::Format = vk::Format::R32G32B32A32_SFLOAT;
const LDR_FORMAT: vk::Format = vk::Format::R8G8B8A8_UNORM;

/// What one frame computes.
#[derive(Clone, Debug)]
pub struct RenderSettings {
    pub width: u32,
    pub height: u32,
    /// Closed-form area method (`None`: area lights off).
    pub area_method: Option<AreaMethod>,
    /// Environment method (`None`: environment off).
    pub env_method: Option<EnvMethod>,
    /// Tonemap exposure (PNG only).
    pub exposure: f32,
    /// Monte Carlo seed.
    pub seed: u32,
    /// Timing baseline: shade each light as a point light at its centre
    /// (`I = L A`) instead of `area_method`.
    pub point_baseline: bool,
}

/// The lighting-pass variant: the defines its shader is compiled with.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Variant {
    pub area: u32,
    pub env: u32,
    pub dct_k: usize,
    pub sh_order: usize,
    pub irr_size: usize,
    pub mc_n: usize,
    pub cube_size: usize,
    /// The scene has point lights (and area lighting is on).
    pub point_lights: bool,
}

impl Variant {
    /// Only what the scene uses: no area code without lights, no
    /// environment code without a map, parameters of unused methods fixed.
    pub fn for_frame(
        scene: &Scene,
        env: Option<&Environment>,
        s: &RenderSettings,
    ) -> Result<Variant, RenderError> {
        let no_lights = scene.lights.is_empty() && scene.point_lights.is_empty();
        let area = match (s.area_method, no_lights) {
            _ if s.point_baseline && !no_lights => AREA_POINT,
            (None, _) | (_, true) => AREA_NONE,
            (Some(m), false) => match m {
                AreaMethod::LambertExact => AREA_LAMBERT_EXACT,
                AreaMethod::LambertPaper(DistanceModel::Centre) => AREA_LAMBERT_PAPER_CENTRE,
                AreaMethod::LambertPaper(DistanceModel::Mean) => AREA_LAMBERT_PAPER_MEAN,
                AreaMethod::PhongExact => AREA_PHONG_EXACT,
                AreaMethod::PhongPaperStable(DistanceModel::Centre) => {
                    AREA_PHONG_PAPER_STABLE_CENTRE
                }
                AreaMethod::PhongPaperStable(DistanceModel::Mean) => AREA_PHONG_PAPER_STABLE_MEAN,
                AreaMethod::PhongPaperTrinomial(DistanceModel::Centre) => {
                    AREA_PHONG_PAPER_TRINOMIAL_CENTRE
                }
                AreaMethod::PhongPaperTrinomial(DistanceModel::Mean) => {
                    AREA_PHONG_PAPER_TRINOMIAL_MEAN
                }
                m => {
                    return Err(RenderError::Unsupported(format!(
                        "area method {m} has no GPU implementation (Monte Carlo area methods are CPU-only)"
                    )));
                }
            },
        };
        let mut v = Variant {
            area,
            env: ENV_NONE,
            dct_k: 1,
            sh_order: 0,
            irr_size: 1,
            mc_n: 1,
            cube_size: 1,
            point_lights: area != AREA_NONE && area != AREA_POINT && !scene.point_lights.is_empty(),
        };
        if let (Some(m), Some(env)) = (s.env_method, env) {
            let size = env.cube.size;
            match m {
                EnvMethod::Dct(k) => (v.env, v.dct_k) = (ENV_DCT, k),
                EnvMethod::DctPlain(k) => (v.env, v.dct_k) = (ENV_DCT_PAPER_CENTRE, k),
                EnvMethod::DctPaper(DistanceModel::Centre, k) => (v.env, v.dct_k) = (ENV_DCT_PAPER_CENTRE, k),
                EnvMethod::DctPaper(DistanceModel::Mean, k) => (v.env, v.dct_k) = (ENV_DCT_PAPER_MEAN, k),
                EnvMethod::Sh(l) => (v.env, v.sh_order) = (ENV_SH, l),
                EnvMethod::IrradianceMap(r) => (v.env, v.irr_size) = (ENV_IRRADIANCE_MAP, r),
                EnvMethod::Mc(n) => (v.env, v.mc_n, v.cube_size) = (ENV_MC, n, size),
                EnvMethod::Reference => return Err(RenderError::Unsupported("env-reference is CPU-only (the exact texel sum); use it through `closedlight eval`".into())),
            }
            if v.dct_k > size {
                return Err(RenderError::Unsupported(format!(
                    "DCT truncation K={} exceeds the cube face size {size}",
                    v.dct_k
                )));
            }
            if v.dct_k > 16 {
                return Err(RenderError::Unsupported(format!(
                    "the GPU DCT supports K <= 16, got {}",
                    v.dct_k
                )));
            }
        }
        Ok(v)
    }

    fn defines(&self) -> Vec<(String, String)> {
        [
            ("AREA_METHOD", self.area as usize),
            ("ENV_METHOD", self.env as usize),
            ("DCT_K", self.dct_k),
            ("SH_ORDER", self.sh_order),
            ("IRR_SIZE", self.irr_size),
            ("MC_N", self.mc_n),
            ("CUBE_SIZE", self.cube_size),
            ("POINT_LIGHTS", self.point_lights as usize),
        ]
        .iter()
        .map(|(k, v)| (k.to_string(), v.to_string()))
        .collect()
    }
}

/// Per-pass GPU times in milliseconds (timestamp queries).
#[derive(Clone, Copy, Debug, Default, serde::Serialize)]
pub struct Timings {
    pub gbuffer_ms: f64,
    pub lighting_ms: f64,
    pub tonemap_ms: f64,
    pub total_ms: f64,
}

/// A rendered frame, read back. Pixel `(x, y)` is index `y width + x`, row 0 at the top.
#[derive(Clone, Debug)]
pub struct Frame {
    pub width: u32,
    pub height: u32,
    /// Linear HDR radiance (alpha 0 for background).
    pub beauty: Vec<[f32; 4]>,
    /// Tonemapped sRGB, 8 bits.
    pub ldr: Vec<[u8; 4]>,
    pub position: Vec<[f32; 4]>,
    pub normal: Vec<[f32; 4]>,
    pub albedo: Vec<[f32; 4]>,
    /// Specular colour and shininess (w).
    pub specular: Vec<[f32; 4]>,
    pub timings: Option<Timings>,
    pub variant: Variant,
}

#[repr(C)]
#[derive(Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
struct FrameUniform {
    camera_position: [f32; 4],
    counts: [u32; 4],
    env_params: [f32; 4],
}

#[repr(C)]
#[derive(Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
struct DrawPush {
    world_to_clip: [f32; 16],
    albedo: [f32; 4],
    specular: [f32; 4],
}

const _: () = assert!(std::mem::size_of::<FrameUniform>() == 48);
const _: () = assert!(std::mem::size_of::<DrawPush>() == 96);

/// The environment data the lighting variant reads (`env_data`), as vec4s.
pub fn env_buffer_data(env: &Environment, method: EnvMethod) -> Result<Vec<[f32; 4]>, RenderError> {
    let rgb = |v: &[[f64; 3]]| -> Vec<[f32; 4]> {
        v.iter()
            .map(|c| [c[0] as f32, c[1] as f32, c[2] as f32, 0.0])
            .collect()
    };
    let coeffs = |c: FaceCoefficients| rgb(&c.c);
    use crate::env::dct::DctImage;
    Ok(match method {
        EnvMethod::Dct(k) => {
            let mut data = coeffs(env.dct(DctImage::FoldedResidual, k)?);
            data.extend(rgb(&env.exact.mean));
            for face in 0..6 {
                for ch in 0..3 {
                    let m = env.exact.moment[face][ch];
                    data.push([m.x as f32, m.y as f32, m.z as f32, 0.0]);
                }
            }
            data
        }
        EnvMethod::DctPlain(k) => {
            // env_dct_paper with d = 1 on the folded coefficients is the plain folded sum.
            coeffs(env.dct(DctImage::Folded, k)?)
        }
        EnvMethod::DctPaper(_, k) => coeffs(env.dct(DctImage::Radiance, k)?),
        EnvMethod::Sh(l) => rgb(&crate::shading::env_sh::sh_irradiance_gpu_coefficients(
            &env.sh, l,
        )),
        EnvMethod::IrradianceMap(r) => rgb(&env.irradiance_map(r, &mut |_, _, _| {})?),
        EnvMethod::Mc(_) => rgb(&env.cube.texels),
        EnvMethod::Reference => {
            return Err(RenderError::Unsupported("env-reference is CPU-only".into()));
        }
    })
}

/// A texture on the GPU: its image (all mip levels) and sampler.
struct GpuTexture {
    image: Image,
    sampler: Sampler,
    /// Keeps the CPU texture alive so its address stays a valid cache key.
    _source: Option<Arc<Texture>>,
}

pub struct Renderer {
    pub gpu: Arc<Gpu>,
    textures: HashMap<usize, GpuTexture>,
    white: GpuTexture,
    gbuffer: Pipeline,
    tonemap: Pipeline,
    lighting: HashMap<Variant, Pipeline>,
    sampler: Sampler,
    lighting_src: Resolved,
}

fn binding(b: u32, ty: vk::DescriptorType) -> vk::DescriptorSetLayoutBinding<'static> {
    vk::DescriptorSetLayoutBinding::default()
        .binding(b)
        .descriptor_type(ty)
        .descriptor_count(1)
        .stage_flags(vk::ShaderStageFlags::FRAGMENT)
}

fn lighting_bindings() -> [vk::DescriptorSetLayoutBinding<'static>; 8] {
    [
        binding(B_FRAME, vk::DescriptorType::UNIFORM_BUFFER),
        binding(B_GBUF_POSITION, vk::DescriptorType::SAMPLED_IMAGE),
        binding(B_GBUF_NORMAL, vk::DescriptorType::SAMPLED_IMAGE),
        binding(B_GBUF_ALBEDO, vk::DescriptorType::SAMPLED_IMAGE),
        binding(B_GBUF_SPECULAR, vk::DescriptorType::SAMPLED_IMAGE),
        binding(B_GBUF_SAMPLER, vk::DescriptorType::SAMPLER),
        binding(B_AREA_LIGHTS, vk::DescriptorType::STORAGE_BUFFER),
        binding(B_ENV_DATA, vk::DescriptorType::STORAGE_BUFFER),
    ]
}

/// Records a fullscreen-triangle pass into `target` (cleared to 0) with
/// `pipeline`, its descriptor set and optional push constants.
fn fullscreen_pass(
    gpu: &Gpu,
    cmd: vk::CommandBuffer,
    target: &Image,
    pipeline: &Pipeline,
    set: vk::DescriptorSet,
    area: vk::Rect2D,
    push: Option<&[u8]>,
) {
    let d = &gpu.device;
    let clear = vk::ClearValue {
        color: vk::ClearColorValue { float32: [0.0; 4] },
    };
    let att = [vk::RenderingAttachmentInfo::default()
        .image_view(target.view)
        .image_layout(vk::ImageLayout::COLOR_ATTACHMENT_OPTIMAL)
        .load_op(vk::AttachmentLoadOp::CLEAR)
        .store_op(vk::AttachmentStoreOp::STORE)
        .clear_value(clear)];
    let viewport = [vk::Viewport {
        x: 0.0,
        y: 0.0,
        width: area.extent.width as f32,
        height: area.extent.height as f32,
        min_depth: 0.0,
        max_depth: 1.0,
    }];
    // SAFETY: recording into a command buffer in the recording state; the
    // caller keeps every object alive until the submission completes.
    unsafe {
        d.cmd_begin_rendering(
            cmd,
            &vk::RenderingInfo::default()
                .render_area(area)
                .layer_count(1)
                .color_attachments(&att),
        );
        d.cmd_bind_pipeline(cmd, vk::PipelineBindPoint::GRAPHICS, pipeline.raw);
        d.cmd_set_viewport(cmd, 0, &viewport);
        d.cmd_set_scissor(cmd, 0, &[area]);
        d.cmd_bind_descriptor_sets(
            cmd,
            vk::PipelineBindPoint::GRAPHICS,
            pipeline.layout,
            0,
            &[set],
            &[],
        );
        if let Some(bytes) = push {
            d.cmd_push_constants(
                cmd,
                pipeline.layout,
                vk::ShaderStageFlags::VERTEX | vk::ShaderStageFlags::FRAGMENT,
                0,
                bytes,
            );
        }
        d.cmd_draw(cmd, 3, 1, 0, 0);
        d.cmd_end_rendering(cmd);
    }
}

/// A pipeline barrier for one image between layouts.
#[allow(clippy::too_many_arguments)]
fn transition(
    gpu: &Gpu,
    cmd: vk::CommandBuffer,
    image: &Image,
    aspect: vk::ImageAspectFlags,
    from: (vk::ImageLayout, vk::PipelineStageFlags2, vk::AccessFlags2),
    to: (vk::ImageLayout, vk::PipelineStageFlags2, vk::AccessFlags2),
) {
    let barrier = [vk::ImageMemoryBarrier2::default()
        .image(image.raw)
        .subresource_range(subresource(aspect))
        .old_layout(from.0)
        .src_stage_mask(from.1)
        .src_access_mask(from.2)
        .new_layout(to.0)
        .dst_stage_mask(to.1)
        .dst_access_mask(to.2)];
    // SAFETY: recording into a command buffer in the recording state.
    unsafe {
        gpu.device.cmd_pipeline_barrier2(
            cmd,
            &vk::DependencyInfo::default().image_memory_barriers(&barrier),
        )
    };
}

const UNDEFINED: (vk::ImageLayout, vk::PipelineStageFlags2, vk::AccessFlags2) = (
    vk::ImageLayout::UNDEFINED,
    vk::PipelineStageFlags2::TOP_OF_PIPE,
    vk::AccessFlags2::NONE,
);
const COLOR_WRITE: (vk::ImageLayout, vk::PipelineStageFlags2, vk::AccessFlags2) = (
    vk::ImageLayout::COLOR_ATTACHMENT_OPTIMAL,
    vk::PipelineStageFlags2::COLOR_ATTACHMENT_OUTPUT,
    vk::AccessFlags2::COLOR_ATTACHMENT_WRITE,
);
const DEPTH_WRITE: (vk::ImageLayout, vk::PipelineStageFlags2, vk::AccessFlags2) = (
    vk::ImageLayout::DEPTH_ATTACHMENT_OPTIMAL,
    vk::PipelineStageFlags2::from_raw(
        vk::PipelineStageFlags2::EARLY_FRAGMENT_TESTS.as_raw()
            | vk::PipelineStageFlags2::LATE_FRAGMENT_TESTS.as_raw(),
    ),
    vk::AccessFlags2::from_raw(
        vk::AccessFlags2::DEPTH_STENCIL_ATTACHMENT_WRITE.as_raw()
            | vk::AccessFlags2::DEPTH_STENCIL_ATTACHMENT_READ.as_raw(),
    ),
);
const SHADER_READ: (vk::ImageLayout, vk::PipelineStageFlags2, vk::AccessFlags2) = (
    vk::ImageLayout::SHADER_READ_ONLY_OPTIMAL,
    vk::PipelineStageFlags2::FRAGMENT_SHADER,
    vk::AccessFlags2::SHADER_SAMPLED_READ,
);
const TRANSFER_SRC: (vk::ImageLayout, vk::PipelineStageFlags2, vk::AccessFlags2) = (
    vk::ImageLayout::TRANSFER_SRC_OPTIMAL,
    vk::PipelineStageFlags2::COPY,
    vk::AccessFlags2::TRANSFER_READ,
);

/// Uploads all mip levels of `t` (sRGB format: the sampler decodes to linear).
fn upload_texture(
    gpu: &Arc<Gpu>,
    t: &Texture,
    source: Option<Arc<Texture>>,
) -> Result<GpuTexture, RenderError> {
    let (w, h, _) = t.levels[0];
    let mips = t.levels.len() as u32;
    let image = Image::with_mips(
        gpu,
        &t.name,
        w,
        h,
        mips,
        vk::Format::R8G8B8A8_SRGB,
        vk::ImageUsageFlags::SAMPLED | vk::ImageUsageFlags::TRANSFER_DST,
        vk::ImageAspectFlags::COLOR,
    )?;
    let bytes: Vec<u8> = t
        .levels
        .iter()
        .flat_map(|(_, _, d)| d.iter().copied())
        .collect();
    let staging = Buffer::with_data(
        gpu,
        &format!("{} staging", t.name),
        vk::BufferUsageFlags::TRANSFER_SRC,
        &bytes,
    )?;
    let mut range = subresource(vk::ImageAspectFlags::COLOR);
    range.level_count = mips;
    gpu.submit_and_wait(|cmd| unsafe {
        // SAFETY: the image and staging buffer outlive the wait.
        let to_dst = [vk::ImageMemoryBarrier2::default()
            .image(image.raw)
            .subresource_range(range)
            .old_layout(vk::ImageLayout::UNDEFINED)
            .new_layout(vk::ImageLayout::TRANSFER_DST_OPTIMAL)
            .src_stage_mask(vk::PipelineStageFlags2::TOP_OF_PIPE)
            .dst_stage_mask(vk::PipelineStageFlags2::COPY)
            .dst_access_mask(vk::AccessFlags2::TRANSFER_WRITE)];
        gpu.device.cmd_pipeline_barrier2(
            cmd,
            &vk::DependencyInfo::default().image_memory_barriers(&to_dst),
        );
        let mut offset = 0u64;
        let regions: Vec<vk::BufferImageCopy> = t
            .levels
            .iter()
            .enumerate()
            .map(|(level, (lw, lh, d))| {
                let r = vk::BufferImageCopy::default()
                    .buffer_offset(offset)
                    .image_subresource(vk::ImageSubresourceLayers {
                        aspect_mask: vk::ImageAspectFlags::COLOR,
                        mip_level: level as u32,
                        base_array_layer: 0,
                        layer_count: 1,
                    })
                    .image_extent(vk::Extent3D {
                        width: *lw,
                        height: *lh,
                        depth: 1,
                    });
                offset += d.len() as u64;
                r
            })
            .collect();
        gpu.device.cmd_copy_buffer_to_image(
            cmd,
            staging.raw,
            image.raw,
            vk::ImageLayout::TRANSFER_DST_OPTIMAL,
            &regions,
        );
        let to_read = [vk::ImageMemoryBarrier2::default()
            .image(image.raw)
            .subresource_range(range)
            .old_layout(vk::ImageLayout::TRANSFER_DST_OPTIMAL)
            .new_layout(vk::ImageLayout::SHADER_READ_ONLY_OPTIMAL)
            .src_stage_mask(vk::PipelineStageFlags2::COPY)
            .src_access_mask(vk::AccessFlags2::TRANSFER_WRITE)
            .dst_stage_mask(vk::PipelineStageFlags2::FRAGMENT_SHADER)
            .dst_access_mask(vk::AccessFlags2::SHADER_SAMPLED_READ)];
        gpu.device.cmd_pipeline_barrier2(
            cmd,
            &vk::DependencyInfo::default().image_memory_barriers(&to_read),
        );
    })?;
    let wrap = |w: Wrap| match w {
        Wrap::Repeat => vk::SamplerAddressMode::REPEAT,
        Wrap::ClampToEdge => vk::SamplerAddressMode::CLAMP_TO_EDGE,
        Wrap::MirroredRepeat => vk::SamplerAddressMode::MIRRORED_REPEAT,
    };
    let filter = |linear: bool| {
        if linear {
            vk::Filter::LINEAR
        } else {
            vk::Filter::NEAREST
        }
    };
    let s = t.sampler;
    let sampler = Sampler::new(
        gpu,
        &format!("{} sampler", t.name),
        wrap(s.wrap_s),
        wrap(s.wrap_t),
        filter(s.mag_linear),
        filter(s.min_linear),
        if s.mip_linear == Some(true) {
            vk::SamplerMipmapMode::LINEAR
        } else {
            vk::SamplerMipmapMode::NEAREST
        },
        if s.mip_linear.is_some() {
            (mips - 1) as f32
        } else {
            0.0
        },
    )?;
    Ok(GpuTexture {
        image,
        sampler,
        _source: source,
    })
}

impl Renderer {
    pub fn new(gpu: &Arc<Gpu>) -> Result<Renderer, RenderError> {
        let gbuffer = Pipeline::new(
            gpu,
            &PipelineDesc {
                name: "gbuffer",
                vertex_spv: &words(GBUFFER_VERT),
                fragment_spv: &words(GBUFFER_FRAG),
                color_formats: &[GBUF_FORMAT; 4],
                depth_format: Some(DEPTH_FORMAT),
                vertex: Some((
                    32,
                    &[
                        (0, vk::Format::R32G32B32_SFLOAT, 0),
                        (1, vk::Format::R32G32B32_SFLOAT, 12),
                        (2, vk::Format::R32G32_SFLOAT, 24),
                    ],
                )),
                bindings: &[
                    binding(B_GBUF_TEXTURE, vk::DescriptorType::SAMPLED_IMAGE),
                    binding(B_GBUF_TEXTURE_SAMPLER, vk::DescriptorType::SAMPLER),
                ],
                push_constant_bytes: 96,
            },
        )?;
        let tonemap = Pipeline::new(
            gpu,
            &PipelineDesc {
                name: "tonemap",
                vertex_spv: &words(FULLSCREEN_VERT),
                fragment_spv: &words(TONEMAP_FRAG),
                color_formats: &[LDR_FORMAT],
                depth_format: None,
                vertex: None,
                bindings: &[
                    binding(B_TONEMAP_HDR, vk::DescriptorType::SAMPLED_IMAGE),
                    binding(B_TONEMAP_SAMPLER, vk::DescriptorType::SAMPLER),
                ],
                push_constant_bytes: 16,
            },
        )?;
        let lighting_src = Resolved {
            text: LIGHTING_SRC.to_string(),
            lines: LIGHTING_LINES
                .lines()
                .map(|l| {
                    let (f, n) = l.rsplit_once(':').unwrap_or((l, "0"));
                    (f.to_string(), n.parse().unwrap_or(0))
                })
                .collect(),
            files: Vec::new(),
        };
        let white_tex = Texture::new(
            "white".into(),
            1,
            1,
            vec![255; 4],
            crate::scene::SamplerDesc {
                wrap_s: Wrap::Repeat,
                wrap_t: Wrap::Repeat,
                mag_linear: false,
                min_linear: false,
                mip_linear: None,
            },
        );
        let white = upload_texture(gpu, &white_tex, None)?;
        Ok(Renderer {
            gpu: gpu.clone(),
            textures: HashMap::new(),
            white,
            gbuffer,
            tonemap,
            lighting: HashMap::new(),
            sampler: Sampler::nearest(gpu, "gbuffer sampler")?,
            lighting_src,
        })
    }

    /// The lighting pipeline for `v`, compiled (naga, from the embedded
    /// include-resolved source) on first use.
    pub fn lighting_pipeline(&mut self, v: Variant) -> Result<&Pipeline, RenderError> {
        if !self.lighting.contains_key(&v) {
            let spv = compile(
                &self.lighting_src,
                naga::ShaderStage::Fragment,
                &v.defines(),
            )
            .map_err(|reason| GpuError::Shader {
                name: format!("lighting.frag {v:?}"),
                reason,
            })?;
            let p = Pipeline::new(
                &self.gpu,
                &PipelineDesc {
                    name: &format!(
                        "lighting area={} env={} K={} L={} R={} N={}",
                        v.area, v.env, v.dct_k, v.sh_order, v.irr_size, v.mc_n
                    ),
                    vertex_spv: &words(FULLSCREEN_VERT),
                    fragment_spv: &spv,
                    color_formats: &[HDR_FORMAT],
                    depth_format: None,
                    vertex: None,
                    bindings: &lighting_bindings(),
                    push_constant_bytes: 0,
                },
            )?;
            self.lighting.insert(v, p);
        }
        Ok(&self.lighting[&v])
    }

    /// Renders `scene` (with `env` loaded for its environment, if any).
    pub fn render(
        &mut self,
        scene: &Scene,
        env: Option<&Environment>,
        s: &RenderSettings,
    ) -> Result<Frame, RenderError> {
        let variant = Variant::for_frame(scene, env, s)?;
        if matches!(
            variant.area,
            AREA_PHONG_EXACT | AREA_PHONG_PAPER_TRINOMIAL_CENTRE | AREA_PHONG_PAPER_TRINOMIAL_MEAN
        ) {
            for o in &scene.objects {
                if o.material.shininess.fract() != 0.0 {
                    return Err(RenderError::Unsupported(format!(
                        "{}: shininess {} is not an integer, which {} needs",
                        o.name,
                        o.material.shininess,
                        s.area_method.map(|m| m.to_string()).unwrap_or_default()
                    )));
                }
            }
        }
        let light_count = scene.lights.len() + scene.point_lights.len();
        if light_count > MAX_AREA_LIGHTS as usize {
            return Err(RenderError::Unsupported(format!(
                "{light_count} lights; at most {MAX_AREA_LIGHTS}"
            )));
        }
        if s.width == 0 || s.height == 0 || s.width > 8192 || s.height > 8192 {
            return Err(RenderError::Unsupported(format!(
                "image size {}x{} outside 1..=8192",
                s.width, s.height
            )));
        }
        self.lighting_pipeline(variant)?;
        let gpu = self.gpu.clone();
        let (w, h) = (s.width, s.height);
        let color_usage = vk::ImageUsageFlags::COLOR_ATTACHMENT
            | vk::ImageUsageFlags::SAMPLED
            | vk::ImageUsageFlags::TRANSFER_SRC;
        let color = vk::ImageAspectFlags::COLOR;
        let gbuf: Vec<Image> = [
            "gbuffer position",
            "gbuffer normal",
            "gbuffer albedo",
            "gbuffer specular",
        ]
        .iter()
        .map(|n| Image::new(&gpu, n, w, h, GBUF_FORMAT, color_usage, color))
        .collect::<Result<_, _>>()?;
        let depth = Image::new(
            &gpu,
            "gbuffer depth",
            w,
            h,
            DEPTH_FORMAT,
            vk::ImageUsageFlags::DEPTH_STENCIL_ATTACHMENT,
            vk::ImageAspectFlags::DEPTH,
        )?;
        let hdr = Image::new(&gpu, "hdr", w, h, HDR_FORMAT, color_usage, color)?;
        let ldr = Image::new(&gpu, "ldr", w, h, LDR_FORMAT, color_usage, color)?;

        // Geometry: every object in one vertex and one index buffer.
        let mut vertices: Vec<[f32; 8]> = Vec::new();
        let mut indices: Vec<u32> = Vec::new();
        let mut draws = Vec::new();
        for o in &scene.objects {
            let base = vertices.len() as u32;
            let first = indices.len() as u32;
            vertices.extend(&o.mesh.vertices);
            indices.extend(o.mesh.indices.iter().map(|i| i + base));
            if let Some(t) = &o.material.base_color_texture {
                let key = Arc::as_ptr(t) as usize;
                if let std::collections::hash_map::Entry::Vacant(slot) = self.textures.entry(key) {
                    slot.insert(upload_texture(&gpu, t, Some(t.clone()))?);
                }
            }
            draws.push((first, o.mesh.indices.len() as u32, o.material.clone()));
        }
        let vbuf = Buffer::with_data(
            &gpu,
            "vertices",
            vk::BufferUsageFlags::VERTEX_BUFFER,
            if vertices.is_empty() {
                &[[0.0f32; 8]]
            } else {
                &vertices
            },
        )?;
        let ibuf = Buffer::with_data(
            &gpu,
            "indices",
            vk::BufferUsageFlags::INDEX_BUFFER,
            if indices.is_empty() {
                &[0u32]
            } else {
                &indices
            },
        )?;
        let mut lights: Vec<[f32; 4]> = Vec::new();
        for l in &scene.lights {
            let v4 = |v: glam::DVec3| [v.x as f32, v.y as f32, v.z as f32, 0.0];
            let rad = l.radiance().unwrap_or([0.0; 3]);
            lights.extend([
                v4(l.corner()),
                v4(l.edge1()),
                v4(l.edge2()),
                [rad[0] as f32, rad[1] as f32, rad[2] as f32, 0.0],
            ]);
        }
        for pl in &scene.point_lights {
            let (p, i) = (pl.position, pl.intensity);
            lights.extend([
                [p.x as f32, p.y as f32, p.z as f32, 0.0],
                [0.0; 4],
                [0.0; 4],
                [i[0] as f32, i[1] as f32, i[2] as f32, 0.0],
            ]);
        }
        if lights.is_empty() {
            lights.push([0.0; 4]);
        }
        let light_buf = Buffer::with_data(
            &gpu,
            "area lights",
            vk::BufferUsageFlags::STORAGE_BUFFER,
            &lights,
        )?;
        let env_data = match (env, s.env_method, variant.env) {
            (Some(e), Some(m), v) if v != ENV_NONE => env_buffer_data(e, m)?,
            _ => vec![[0.0; 4]],
        };
        let env_buf = Buffer::with_data(
            &gpu,
            "environment data",
            vk::BufferUsageFlags::STORAGE_BUFFER,
            &env_data,
        )?;
        let cam = scene.camera.position;
        let uniform = FrameUniform {
            camera_position: [cam.x as f32, cam.y as f32, cam.z as f32, 1.0],
            counts: [
                if variant.area == AREA_NONE {
                    0
                } else {
                    scene.lights.len() as u32
                },
                s.seed,
                w,
                if variant.point_lights {
                    scene.point_lights.len() as u32
                } else {
                    0
                },
            ],
            env_params: [
                scene
                    .environment
                    .as_ref()
                    .map_or(0.0, |e| e.intensity as f32),
                0.0,
                0.0,
                0.0,
            ],
        };
        let ubo = Buffer::with_data(
            &gpu,
            "frame uniforms",
            vk::BufferUsageFlags::UNIFORM_BUFFER,
            &[uniform],
        )?;
        let readback: Vec<Buffer> = [
            "readback position",
            "readback normal",
            "readback albedo",
            "readback specular",
            "readback hdr",
        ]
        .iter()
        .map(|n| {
            Buffer::new(
                &gpu,
                n,
                (w * h * 16) as u64,
                vk::BufferUsageFlags::TRANSFER_DST,
                MemoryLocation::GpuToCpu,
            )
        })
        .collect::<Result<_, _>>()?;
        let readback_ldr = Buffer::new(
            &gpu,
            "readback ldr",
            (w * h * 4) as u64,
            vk::BufferUsageFlags::TRANSFER_DST,
            MemoryLocation::GpuToCpu,
        )?;

        // Descriptor sets.
        let pool = DescriptorPool::new(&gpu, "frame descriptors", 2 + draws.len() as u32)?;
        let lighting = &self.lighting[&variant];
        let lset = pool.allocate(lighting.set_layout)?;
        let tset = pool.allocate(self.tonemap.set_layout)?;
        // One G-buffer set per draw: its material's texture (or white).
        let mut draw_sets = Vec::with_capacity(draws.len());
        for (_, _, m) in &draws {
            let t = match &m.base_color_texture {
                Some(t) => &self.textures[&(Arc::as_ptr(t) as usize)],
                None => &self.white,
            };
            let set = pool.allocate(self.gbuffer.set_layout)?;
            let ii = [vk::DescriptorImageInfo::default()
                .image_view(t.image.view)
                .image_layout(vk::ImageLayout::SHADER_READ_ONLY_OPTIMAL)];
            let si = [vk::DescriptorImageInfo::default().sampler(t.sampler.raw)];
            let w = [
                vk::WriteDescriptorSet::default()
                    .dst_set(set)
                    .dst_binding(B_GBUF_TEXTURE)
                    .descriptor_type(vk::DescriptorType::SAMPLED_IMAGE)
                    .image_info(&ii),
                vk::WriteDescriptorSet::default()
                    .dst_set(set)
                    .dst_binding(B_GBUF_TEXTURE_SAMPLER)
                    .descriptor_type(vk::DescriptorType::SAMPLER)
                    .image_info(&si),
            ];
            // SAFETY: the set is fresh and the texture outlives the frame.
            unsafe { gpu.device.update_descriptor_sets(&w, &[]) };
            draw_sets.push(set);
        }
        let img_info = |i: &Image| {
            [vk::DescriptorImageInfo::default()
                .image_view(i.view)
                .image_layout(vk::ImageLayout::SHADER_READ_ONLY_OPTIMAL)]
        };
        let sampler_info = [vk::DescriptorImageInfo::default().sampler(self.sampler.raw)];
        let buf_info = |b: &Buffer| {
            [vk::DescriptorBufferInfo::default()
                .buffer(b.raw)
                .offset(0)
                .range(vk::WHOLE_SIZE)]
        };
        let (g0, g1, g2, g3, hi) = (
            img_info(&gbuf[0]),
            img_info(&gbuf[1]),
            img_info(&gbuf[2]),
            img_info(&gbuf[3]),
            img_info(&hdr),
        );
        let (ub, lb, eb) = (buf_info(&ubo), buf_info(&light_buf), buf_info(&env_buf));
        let write = |set, b, ty| {
            vk::WriteDescriptorSet::default()
                .dst_set(set)
                .dst_binding(b)
                .descriptor_type(ty)
        };
        let writes = [
            write(lset, B_FRAME, vk::DescriptorType::UNIFORM_BUFFER).buffer_info(&ub),
            write(lset, B_GBUF_POSITION, vk::DescriptorType::SAMPLED_IMAGE).image_info(&g0),
            write(lset, B_GBUF_NORMAL, vk::DescriptorType::SAMPLED_IMAGE).image_info(&g1),
            write(lset, B_GBUF_ALBEDO, vk::DescriptorType::SAMPLED_IMAGE).image_info(&g2),
            write(lset, B_GBUF_SPECULAR, vk::DescriptorType::SAMPLED_IMAGE).image_info(&g3),
            write(lset, B_GBUF_SAMPLER, vk::DescriptorType::SAMPLER).image_info(&sampler_info),
            write(lset, B_AREA_LIGHTS, vk::DescriptorType::STORAGE_BUFFER).buffer_info(&lb),
            write(lset, B_ENV_DATA, vk::DescriptorType::STORAGE_BUFFER).buffer_info(&eb),
            write(tset, B_TONEMAP_HDR, vk::DescriptorType::SAMPLED_IMAGE).image_info(&hi),
            write(tset, B_TONEMAP_SAMPLER, vk::DescriptorType::SAMPLER).image_info(&sampler_info),
        ];
        // SAFETY: all referenced objects are alive and the sets are not in use.
        unsafe { gpu.device.update_descriptor_sets(&writes, &[]) };
        let queries = QueryPool::timestamps(&gpu, "pass timestamps", 4)?;
        let world_to_clip = scene
            .camera
            .world_to_clip(w as f64 / h as f64)
            .to_cols_array();
        let d = &gpu.device;
        let viewport = [vk::Viewport {
            x: 0.0,
            y: 0.0,
            width: w as f32,
            height: h as f32,
            min_depth: 0.0,
            max_depth: 1.0,
        }];
        let scissor = [vk::Rect2D {
            offset: vk::Offset2D { x: 0, y: 0 },
            extent: vk::Extent2D {
                width: w,
                height: h,
            },
        }];
        let area = scissor[0];
        let clear = vk::ClearValue {
            color: vk::ClearColorValue { float32: [0.0; 4] },
        };
        let tonemap = &self.tonemap;
        gpu.submit_and_wait(|cmd| unsafe {
            // SAFETY: every object used below outlives the submission (waited on).
            d.cmd_reset_query_pool(cmd, queries.raw, 0, 4);
            for img in gbuf.iter().chain([&hdr, &ldr]) {
                transition(&gpu, cmd, img, color, UNDEFINED, COLOR_WRITE);
            }
            transition(
                &gpu,
                cmd,
                &depth,
                vk::ImageAspectFlags::DEPTH,
                UNDEFINED,
                DEPTH_WRITE,
            );
            d.cmd_write_timestamp2(cmd, vk::PipelineStageFlags2::ALL_COMMANDS, queries.raw, 0);
            // G-buffer pass.
            let attachments: Vec<vk::RenderingAttachmentInfo> = gbuf
                .iter()
                .map(|i| {
                    vk::RenderingAttachmentInfo::default()
                        .image_view(i.view)
                        .image_layout(vk::ImageLayout::COLOR_ATTACHMENT_OPTIMAL)
                        .load_op(vk::AttachmentLoadOp::CLEAR)
                        .store_op(vk::AttachmentStoreOp::STORE)
                        .clear_value(clear)
                })
                .collect();
            let depth_att = vk::RenderingAttachmentInfo::default()
                .image_view(depth.view)
                .image_layout(vk::ImageLayout::DEPTH_ATTACHMENT_OPTIMAL)
                .load_op(vk::AttachmentLoadOp::CLEAR)
                .store_op(vk::AttachmentStoreOp::DONT_CARE)
                .clear_value(vk::ClearValue {
                    depth_stencil: vk::ClearDepthStencilValue {
                        depth: 1.0,
                        stencil: 0,
                    },
                });
            d.cmd_begin_rendering(
                cmd,
                &vk::RenderingInfo::default()
                    .render_area(area)
                    .layer_count(1)
                    .color_attachments(&attachments)
                    .depth_attachment(&depth_att),
            );
            d.cmd_bind_pipeline(cmd, vk::PipelineBindPoint::GRAPHICS, self.gbuffer.raw);
            d.cmd_set_viewport(cmd, 0, &viewport);
            d.cmd_set_scissor(cmd, 0, &scissor);
            d.cmd_bind_vertex_buffers(cmd, 0, &[vbuf.raw], &[0]);
            d.cmd_bind_index_buffer(cmd, ibuf.raw, 0, vk::IndexType::UINT32);
            for ((first, count, m), set) in draws.iter().zip(&draw_sets) {
                d.cmd_bind_descriptor_sets(
                    cmd,
                    vk::PipelineBindPoint::GRAPHICS,
                    self.gbuffer.layout,
                    0,
                    &[*set],
                    &[],
                );
                let push = DrawPush {
                    world_to_clip,
                    albedo: [
                        m.albedo[0] as f32,
                        m.albedo[1] as f32,
                        m.albedo[2] as f32,
                        1.0,
                    ],
                    specular: [
                        m.specular[0] as f32,
                        m.specular[1] as f32,
                        m.specular[2] as f32,
                        m.shininess as f32,
                    ],
                };
                d.cmd_push_constants(
                    cmd,
                    self.gbuffer.layout,
                    vk::ShaderStageFlags::VERTEX | vk::ShaderStageFlags::FRAGMENT,
                    0,
                    bytemuck::bytes_of(&push),
                );
                d.cmd_draw_indexed(cmd, *count, 1, *first, 0, 0);
            }
            d.cmd_end_rendering(cmd);
            d.cmd_write_timestamp2(cmd, vk::PipelineStageFlags2::ALL_COMMANDS, queries.raw, 1);
            for img in &gbuf {
                transition(&gpu, cmd, img, color, COLOR_WRITE, SHADER_READ);
            }
            // Lighting pass.
            fullscreen_pass(&gpu, cmd, &hdr, lighting, lset, area, None);
            d.cmd_write_timestamp2(cmd, vk::PipelineStageFlags2::ALL_COMMANDS, queries.raw, 2);
            transition(&gpu, cmd, &hdr, color, COLOR_WRITE, SHADER_READ);
            // Tonemap pass.
            let exposure = [s.exposure, 0.0f32, 0.0, 0.0];
            fullscreen_pass(
                &gpu,
                cmd,
                &ldr,
                tonemap,
                tset,
                area,
                Some(bytemuck::bytes_of(&exposure)),
            );
            d.cmd_write_timestamp2(cmd, vk::PipelineStageFlags2::ALL_COMMANDS, queries.raw, 3);
            // Read back.
            let region = [vk::BufferImageCopy::default()
                .image_subresource(vk::ImageSubresourceLayers {
                    aspect_mask: color,
                    mip_level: 0,
                    base_array_layer: 0,
                    layer_count: 1,
                })
                .image_extent(vk::Extent3D {
                    width: w,
                    height: h,
                    depth: 1,
                })];
            for (img, buf) in gbuf.iter().chain([&hdr]).zip(&readback) {
                transition(&gpu, cmd, img, color, SHADER_READ, TRANSFER_SRC);
                d.cmd_copy_image_to_buffer(
                    cmd,
                    img.raw,
                    vk::ImageLayout::TRANSFER_SRC_OPTIMAL,
                    buf.raw,
                    &region,
                );
            }
            transition(&gpu, cmd, &ldr, color, COLOR_WRITE, TRANSFER_SRC);
            d.cmd_copy_image_to_buffer(
                cmd,
                ldr.raw,
                vk::ImageLayout::TRANSFER_SRC_OPTIMAL,
                readback_ldr.raw,
                &region,
            );
            let host = [vk::MemoryBarrier2::default()
                .src_stage_mask(vk::PipelineStageFlags2::COPY)
                .src_access_mask(vk::AccessFlags2::TRANSFER_WRITE)
                .dst_stage_mask(vk::PipelineStageFlags2::HOST)
                .dst_access_mask(vk::AccessFlags2::HOST_READ)];
            d.cmd_pipeline_barrier2(cmd, &vk::DependencyInfo::default().memory_barriers(&host));
        })?;
        let ts = queries.read_ns()?;
        let timings = Some(Timings {
            gbuffer_ms: (ts[1] - ts[0]) * 1e-6,
            lighting_ms: (ts[2] - ts[1]) * 1e-6,
            tonemap_ms: (ts[3] - ts[2]) * 1e-6,
            total_ms: (ts[3] - ts[0]) * 1e-6,
        });
        let px = (w * h) as usize;
        let read4 = |b: &Buffer| -> Vec<[f32; 4]> {
            bytemuck::cast_slice::<u8, [f32; 4]>(&b.mapped()[..px * 16]).to_vec()
        };
        let ldr_px: Vec<[u8; 4]> = readback_ldr.mapped()[..px * 4]
            .chunks_exact(4)
            .map(|c| [c[0], c[1], c[2], c[3]])
            .collect();
        Ok(Frame {
            width: w,
            height: h,
            position: read4(&readback[0]),
            normal: read4(&readback[1]),
            albedo: read4(&readback[2]),
            specular: read4(&readback[3]),
            beauty: read4(&readback[4]),
            ldr: ldr_px,
            timings,
            variant,
        })
    }
}
