//! The lighting shader on inputs of the caller's choosing (`closedlight
//! eval --gpu`, `report gpu-stiff`): each input becomes one pixel of a
//! frame drawn by `shaders/probe.frag`, the lighting pass's own entry point
//! for this (the same includes, dispatch and per-light accumulate
//! functions, compiled in the same method variants), which reads the
//! pixel's position, normal, mirror direction, shininess and light from a
//! storage buffer in place of the G-buffer and writes `E`, `S` or the
//! environment's irradiance as the frame's pass computes it, before any
//! material factor.

use super::frame_data::FrameUniform;
use super::layout::*;
use super::passes::Stamp;
use super::renderer::Renderer;
use super::{RenderError, RenderSettings, Variant};
use crate::env::Environment;
use crate::gpu::barrier::{self, COLOR_WRITE, TRANSFER_SRC, UNDEFINED, subresource};
use crate::gpu::{Buffer, DescriptorPool, Gpu, Image, Pipeline, Resource, write_set};
use crate::shading::Emitter;
use crate::shading::light_texture::LightTexture;
use crate::technique::{AreaMethod, EnvMethod, EnvPhongMethod, TexturedMethod};
use ash::vk;
use glam::DVec3;
use std::sync::Arc;

/// Pixels a probe frame is wide (inputs fill rows of this many).
pub const PROBE_WIDTH: usize = 256;

/// A rectangle light of a probe input: corner, edges (`edge1 x edge2` its
/// emitting side) and radiance.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ProbeRect {
    pub corner: DVec3,
    pub edge1: DVec3,
    pub edge2: DVec3,
    pub radiance: [f64; 3],
}

/// One input: the surface point, its unit normal, and the lobe's mirror
/// direction and shininess (read only by methods with a lobe).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ProbeInput {
    pub p: DVec3,
    pub n: DVec3,
    pub r: DVec3,
    pub shininess: f64,
    /// The light of an area input (`None` for environment inputs).
    pub light: Option<ProbeRect>,
}

impl ProbeInput {
    /// An environment input: the irradiance at unit normal `n` (no light,
    /// no lobe).
    pub fn env(n: DVec3) -> ProbeInput {
        ProbeInput {
            p: DVec3::ZERO,
            n,
            r: n,
            shininess: 0.0,
            light: None,
        }
    }
}

/// What a probe frame evaluates, for every input alike.
#[derive(Clone, Copy, Debug)]
pub enum ProbeMethod<'a> {
    /// A rectangle-light method with a GPU form (`lambert-exact`, `point`,
    /// ...); `lobe` reads `S` (lobe methods) in place of `E`.
    Area { method: AreaMethod, lobe: bool },
    /// An environment method on a loaded map (its intensity is not applied).
    Env {
        method: EnvMethod,
        env: &'a Environment,
    },
    /// A glossy environment method on a loaded map: `S_env(n, r, s)`, the
    /// shininess rounded and clamped as the lighting pass does.
    EnvPhong {
        method: EnvPhongMethod,
        env: &'a Environment,
    },
    /// A textured-light method (docs/math.md section 17), every input's
    /// rectangle textured by `texture`; `lobe` reads `S` in place of `E`.
    Textured {
        method: TexturedMethod,
        texture: &'a Arc<LightTexture>,
        lobe: bool,
    },
}

/// The values a probe frame read back, in input order, and its lighting
/// pass's GPU time.
#[derive(Clone, Debug)]
pub struct ProbeOutput {
    pub values: Vec<[f32; 3]>,
    pub lighting_ms: f64,
}

/// The f32 inputs the shader reads, as the f64 values they round to: what an
/// oracle should be fed to measure the shader's error and not the rounding
/// of its inputs.
pub fn as_shader_sees(v: DVec3) -> DVec3 {
    v.as_vec3().as_dvec3()
}

/// What every pixel of a probe frame evaluates (`PROBE_*` of layout.txt).
#[derive(Clone, Copy, PartialEq, Eq)]
enum Kind {
    Area,
    Env,
    Lobe,
}

/// `base`: the textured data's first vec4 plus one, in every rectangle's
/// fourth `w` (0: untextured).
fn records(inputs: &[ProbeInput], lobe: bool, kind: Kind, base: u32) -> Vec<[f32; 4]> {
    let v4 = |v: DVec3, w: f32| [v.x as f32, v.y as f32, v.z as f32, w];
    let pixels = inputs.len().div_ceil(PROBE_WIDTH) * PROBE_WIDTH;
    let mut out = vec![[0.0f32; 4]; pixels.max(1) * PROBE_VEC4S as usize];
    for (i, input) in inputs.iter().enumerate() {
        let o = i * PROBE_VEC4S as usize;
        let kind = match (kind, input.light) {
            (Kind::Env, _) => PROBE_ENV,
            (Kind::Lobe, _) => PROBE_LOBE,
            (Kind::Area, Some(_)) => PROBE_RECT,
            (Kind::Area, None) => PROBE_NONE,
        };
        out[o] = v4(input.p, kind as f32);
        out[o + 1] = v4(input.n, input.shininess as f32);
        out[o + 2] = v4(input.r, if lobe { 1.0 } else { 0.0 });
        if let Some(l) = input.light {
            // One point: the budgets choose per pixel, as their f64 twins do.
            out[o + 3] = v4(
                l.corner,
                crate::technique::area::choice::LightChoice::PER_PIXEL.word(),
            );
            out[o + 4] = v4(l.edge1, 0.0);
            out[o + 5] = v4(l.edge2, 0.0);
            let r = l.radiance;
            out[o + 6] = [r[0] as f32, r[1] as f32, r[2] as f32, base as f32];
        }
    }
    out
}

impl Renderer {
    /// Evaluates `method` on every input through the lighting shader: one
    /// frame, `PROBE_WIDTH` pixels wide, one pixel per input.
    pub fn probe(
        &mut self,
        method: ProbeMethod,
        inputs: &[ProbeInput],
        seed: u32,
    ) -> Result<ProbeOutput, RenderError> {
        if let ProbeMethod::EnvPhong { method, .. } = method {
            method
                .check_driver(&self.gpu.device_name)
                .map_err(RenderError::Unsupported)?;
        }
        let (variant, settings, env) = probe_variant(method)?;
        if inputs.is_empty() {
            return Ok(ProbeOutput {
                values: Vec::new(),
                lighting_ms: 0.0,
            });
        }
        let (lobe, kind, rects) = probe_shape(&method)?;
        let (w, h) = (
            PROBE_WIDTH as u32,
            inputs.len().div_ceil(PROBE_WIDTH) as u32,
        );
        if h > 8192 {
            return Err(RenderError::Unsupported(format!(
                "{} probe inputs; at most {}",
                inputs.len(),
                8192 * PROBE_WIDTH
            )));
        }
        self.lighting_pipeline(variant)?;
        self.write_env(env, &settings, variant, &rects)?;
        let base = self.textured_bases.first().copied().unwrap_or(0);
        let data = records(inputs, lobe, kind, base);
        let gpu = self.gpu.clone();
        let records = Buffer::with_data(
            &gpu,
            "probe inputs",
            vk::BufferUsageFlags::STORAGE_BUFFER,
            &data,
        )?;
        let target = Image::new(
            &gpu,
            "probe values",
            w,
            h,
            super::targets::HDR_FORMAT,
            vk::ImageUsageFlags::COLOR_ATTACHMENT | vk::ImageUsageFlags::TRANSFER_SRC,
            vk::ImageAspectFlags::COLOR,
        )?;
        let px = (w * h) as usize;
        let readback = Buffer::new(
            &gpu,
            "probe readback",
            px as u64 * 16,
            vk::BufferUsageFlags::TRANSFER_DST,
            gpu_allocator::MemoryLocation::GpuToCpu,
        )?;
        let uniform = FrameUniform {
            shadow_params: [0; 4],
            camera_position: [0.0, 0.0, 0.0, 1.0],
            counts: [1, seed, w, 0],
            env_params: [1.0, 1.0, 0.0, 1.0], // w: opaque_one
            clip_to_camera: glam::Mat4::IDENTITY.to_cols_array(),
            background: [0.0; 4],
            cube_sizes: [1, 0, 0, 0],
            view_axis: [0.0; 4],
            data_base: self.data_base.map(|b| b.unwrap_or(0)),
            // The probe's directions are the map's own.
            env_rotation: [1.0, 0.0, 0.0, 0.0],
            area_forms: [0; 4],
        };
        self.uniforms.write(&[uniform]);
        let pool = DescriptorPool::new(&gpu, "probe descriptors", 1)?;
        let pipeline = &self.lighting[&variant];
        let set = pool.allocate(pipeline.set_layout)?;
        let env_buffer = self.env.as_ref().expect("written above").buffer.raw;
        let writes = ProbeBinding::ALL.map(|b| {
            let r = match b {
                ProbeBinding::Frame => Resource::Buffer(self.uniforms.raw),
                ProbeBinding::AreaLights => Resource::Buffer(records.raw),
                ProbeBinding::EnvData => Resource::Buffer(env_buffer),
            };
            (b.binding(), descriptor_type(b.kind()), r)
        });
        // SAFETY: a fresh set; every resource outlives the submission below.
        unsafe { write_set(&gpu, set, &writes) };
        record_probe(&gpu, self.queries.raw, &target, &readback, pipeline, set)?;
        let ts = self.queries.read_ns()?;
        let texels = bytemuck::cast_slice::<u8, [f32; 4]>(&readback.mapped()[..px * 16]);
        Ok(ProbeOutput {
            values: texels[..inputs.len()]
                .iter()
                .map(|t| [t[0], t[1], t[2]])
                .collect(),
            lighting_ms: super::passes::Stamp::timings(&ts).lighting_ms,
        })
    }
}

/// Whether `method` reads the lobe integral, its record kind, and a
/// textured probe's one light (its texture's data, as a frame's one
/// textured light).
fn probe_shape(method: &ProbeMethod) -> Result<(bool, Kind, Vec<Emitter>), RenderError> {
    let lobe = matches!(
        method,
        ProbeMethod::Area { lobe: true, .. } | ProbeMethod::Textured { lobe: true, .. }
    );
    let kind = match method {
        ProbeMethod::Area { .. } | ProbeMethod::Textured { .. } => Kind::Area,
        ProbeMethod::Env { .. } => Kind::Env,
        ProbeMethod::EnvPhong { .. } => Kind::Lobe,
    };
    let rects: Vec<Emitter> = match method {
        ProbeMethod::Textured { texture, .. } => {
            let l = Emitter::new(DVec3::ZERO, DVec3::X, DVec3::Y, [1.0; 3])
                .and_then(|l| l.with_texture((*texture).clone()))
                .map_err(|e| RenderError::Unsupported(e.to_string()))?;
            vec![l]
        }
        _ => Vec::new(),
    };
    Ok((lobe, kind, rects))
}

/// Records and runs the probe's one lighting pass into `target` and its
/// copy into `readback`, stamped as a frame (every other slot written
/// around it).
fn record_probe(
    gpu: &Gpu,
    queries: vk::QueryPool,
    target: &Image,
    readback: &Buffer,
    pipeline: &Pipeline,
    set: vk::DescriptorSet,
) -> Result<(), RenderError> {
    let d = &gpu.device;
    let color = subresource(vk::ImageAspectFlags::COLOR);
    gpu.submit_and_wait(|cmd| unsafe {
        // SAFETY: every object used outlives the submission (waited on).
        d.cmd_reset_query_pool(cmd, queries, 0, Stamp::COUNT);
        barrier::transition(d, cmd, target.raw, color, UNDEFINED, COLOR_WRITE);
        let stamp = |s: Stamp| {
            d.cmd_write_timestamp2(
                cmd,
                vk::PipelineStageFlags2::ALL_COMMANDS,
                queries,
                s.slot(),
            )
        };
        // The probe is one lighting pass: every other slot is written
        // around it (the pool's results are read all at once).
        stamp(Stamp::Start);
        stamp(Stamp::Shadow);
        stamp(Stamp::Gbuffer);
        super::passes::fullscreen_pass(d, cmd, &[target], pipeline, set, target.rect(), None, None);
        stamp(Stamp::Lighting);
        stamp(Stamp::Denoise);
        stamp(Stamp::Tonemap);
        barrier::transition(d, cmd, target.raw, color, COLOR_WRITE, TRANSFER_SRC);
        let region = [target.whole_copy()];
        d.cmd_copy_image_to_buffer(
            cmd,
            target.raw,
            vk::ImageLayout::TRANSFER_SRC_OPTIMAL,
            readback.raw,
            &region,
        );
        barrier::transfer_to_host(d, cmd);
    })?;
    Ok(())
}

/// The probe variant of `method`, with the settings (the method in its
/// kind's field, the others left out by the variant) and map its frame
/// data is written from.
fn probe_variant<'a>(
    method: ProbeMethod<'a>,
) -> Result<(Variant, RenderSettings, Option<&'a Environment>), RenderError> {
    let mut v = Variant {
        cube_size: 1,
        specular: true,
        early_out: true,
        planar: true,
        probe: true,
        ..Variant::default()
    };
    let mut settings = RenderSettings::default();
    let env = match method {
        ProbeMethod::Area { method, .. } => {
            settings.area_method = Some(method);
            (v.area, v.area_param) = super::variant::area_part(method)?;
            None
        }
        ProbeMethod::Env { method, env } => {
            settings.env_method = Some(method);
            (v.env, v.env_param, v.cube_size) = super::variant::env_variant(method, env)?;
            Some(env)
        }
        ProbeMethod::EnvPhong { method, env } => {
            settings.env_phong_method = Some(method);
            (v.env_phong, v.env_phong_param) = super::variant::env_phong_variant(method, env)?;
            v.cube_size = env.cube.size;
            Some(env)
        }
        ProbeMethod::Textured { method, .. } => {
            settings.textured_method = Some(method);
            (v.textured, v.textured_param) = super::variant::textured_part(method)?;
            None
        }
    };
    Ok((v, settings, env))
}
