//! [`Renderer`]: the pipelines (the lighting pass compiled and cached per
//! [`Variant`]), the scene's GPU data, the environment data, the frame
//! uniforms, the render targets and the descriptor sets, all kept across
//! frames, and the ratio's denoiser, made on first use. A frame writes the
//! uniforms and lights, records its passes (shadow cubes, G-buffer,
//! lighting, denoise, tonemap), submits, and copies back only what
//! [`super::Readback`] asks for.

use super::denoise::gpu::{Denoiser, RATIO_FORMAT};
use super::frame_data::{EnvGpu, EnvKey, FrameSets, FrameUniform, frame_uniform};
use super::layout::*;
use super::passes::{DenoiseCtx, DrawPush, FrameCtx, Stamp};
use super::scene_gpu::{GpuTexture, SceneGpu, fingerprint, material_records, upload_texture};
use super::shaders::*;
use super::shadow::{SHADOW_DEPTH_FORMAT, SHADOW_FORMAT, ShadowAtlas, casters};
use super::targets::{AOV_FORMAT, DEPTH_FORMAT, GBUF_FORMATS, HDR_FORMAT, LDR_FORMAT, Targets};
use super::{Frame, RenderError, RenderSettings, Variant};
use crate::env::Environment;
use crate::gpu::barrier::{self, SHADER_READ};
use crate::gpu::{Buffer, Gpu, GpuError, Image, Pipeline, PipelineDesc, QueryPool, Sampler};
use crate::methods::table::DATA_ENV_SAMPLER;
use crate::scene::{Scene, Texture, Wrap};
use crate::shader_compiler::{Resolved, compile};
use crate::technique::data::DataBases;
use ash::vk;
use std::collections::HashMap;
use std::sync::Arc;

mod lights;

/// vec4s in the light buffer: room for every light the shader accepts.
pub(super) const LIGHT_VEC4S: usize = (MAX_AREA_LIGHTS * AREA_LIGHT_VEC4S) as usize;

/// What the preview adds to a frame's command buffer: semaphores to wait
/// on and signal, and commands recorded after the tonemap pass with the
/// LDR image in `TRANSFER_SRC_OPTIMAL` (a blit into the swapchain image).
pub struct Present<'a> {
    pub wait: &'a [(vk::Semaphore, vk::PipelineStageFlags)],
    pub signal: &'a [vk::Semaphore],
    pub record: &'a mut dyn FnMut(vk::CommandBuffer, &Image),
}

/// Counts of the renderer's (re)built state, see [`Renderer::stats`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RendererStats {
    /// Render targets made (first frame, then on every resize).
    pub target_builds: u64,
    /// Geometry and texture uploads (first frame, then when the scene's data changed).
    pub scene_uploads: u64,
    /// Environment buffers made (first frame, then when the data outgrew it).
    pub env_buffer_builds: u64,
    /// Descriptor-set rebuilds (when one of the above was replaced).
    pub descriptor_set_builds: u64,
    /// Lighting pipelines compiled.
    pub lighting_variants: usize,
    /// The current scene's BVH, once a frame traced shadow rays.
    pub bvh: Option<crate::bvh::BvhStats>,
    /// Frames the HDR image averages after an accumulating frame (0: none).
    pub accumulated_frames: u32,
}

pub struct Renderer {
    pub gpu: Arc<Gpu>,
    /// The G-buffer pass in each variant ([`gbuffer_variant`]), made on
    /// first use.
    pub(super) gbuffer: [Option<Pipeline>; 8],
    pub(super) tonemap: Pipeline,
    pub(super) lighting: HashMap<Variant, Pipeline>,
    pub(super) lighting_src: Resolved,
    /// `shaders/probe.frag`, compiled for a variant with `probe` set.
    pub(super) probe_src: Resolved,
    pub(super) sampler: Sampler,
    pub(super) white: GpuTexture,
    pub(super) scene: Option<SceneGpu>,
    pub(super) lights: Buffer,
    pub(super) env: Option<EnvGpu>,
    pub(super) uniforms: Buffer,
    pub(super) queries: QueryPool,
    pub(super) targets: Option<Targets>,
    pub(super) sets: Option<FrameSets>,
    /// Generations of the targets, the scene upload, the environment
    /// buffer, the background buffer, the shadow cubes and the BVH (the
    /// sets' key).
    pub(super) generation: (u64, u64, u64, u64, u64, u64),
    /// The shadow pass and the distance cubes.
    shadow_pipeline: Pipeline,
    pub(super) shadow: Option<ShadowAtlas>,
    /// The background cube's buffer, its face size, and what it was made from.
    pub(super) background: Option<EnvGpu>,
    pub(super) background_size: u32,
    pub(super) background_key: Option<(u64, u32)>,
    /// What the environment buffer was made from (see [`EnvKey`]).
    pub(super) env_key: EnvKey,
    /// Per shaded rectangle, its textured data's first vec4 in the
    /// environment buffer plus one (0: untextured, or textured lights off).
    pub(super) textured_bases: Vec<u32>,
    /// Each frame-data slot's first vec4 in the environment buffer, where
    /// laid out (`technique::data`).
    pub(super) data_base: DataBases,
    /// Descriptor-set rebuilds so far (see [`Renderer::stats`]).
    pub(super) set_builds: u64,
    /// The current frame's near and far planes (fit to the scene's box).
    depth_range: (f64, f64),
    /// After an accumulating frame: the targets' generation, the frames
    /// the HDR image (or the denoiser's inputs) averages, the access it was
    /// left in, and whether the frame was denoised (which images hold it).
    accumulated: Option<(u64, u32, crate::gpu::barrier::Access, bool)>,
    /// The ratio's denoiser, made on the first denoised frame.
    denoiser: Option<Denoiser>,
}

impl Renderer {
    pub fn new(gpu: &Arc<Gpu>) -> Result<Renderer, RenderError> {
        let tonemap = Pipeline::new(
            gpu,
            &PipelineDesc {
                name: "tonemap",
                vertex_spv: &spirv_words(FULLSCREEN_VERT),
                fragment_spv: &spirv_words(TONEMAP_FRAG),
                color_formats: &[LDR_FORMAT],
                depth_format: None,
                depth_compare: vk::CompareOp::LESS,
                vertex: None,
                bindings: &set_layout(TonemapBinding::ALL.map(|b| (b.binding(), b.kind()))),
                push_constant_bytes: super::passes::TONEMAP_PUSH_BYTES,
                blend: 0,
            },
        )?;
        let shadow_pipeline = Pipeline::new(
            gpu,
            &PipelineDesc {
                name: "shadow cubes",
                vertex_spv: &spirv_words(GBUFFER_VERT),
                fragment_spv: &spirv_words(SHADOW_FRAG),
                color_formats: &[SHADOW_FORMAT],
                depth_format: Some(SHADOW_DEPTH_FORMAT),
                depth_compare: vk::CompareOp::LESS,
                vertex: Some((VERTEX_STRIDE, &VERTEX_ATTRIBUTES)),
                bindings: &[],
                push_constant_bytes: std::mem::size_of::<DrawPush>() as u32,
                blend: 0,
            },
        )?;
        let lighting_src = resolved(LIGHTING_SRC, LIGHTING_LINES);
        let probe_src = resolved(PROBE_SRC, PROBE_LINES);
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
            gbuffer: Default::default(),
            tonemap,
            lighting: HashMap::new(),
            lighting_src,
            probe_src,
            sampler: Sampler::nearest(gpu, "gbuffer sampler")?,
            white,
            scene: None,
            lights: Buffer::with_data(
                gpu,
                "lights",
                vk::BufferUsageFlags::STORAGE_BUFFER,
                &vec![[0.0f32; 4]; LIGHT_VEC4S],
            )?,
            env: None,
            uniforms: Buffer::with_data(
                gpu,
                "frame uniforms",
                vk::BufferUsageFlags::STORAGE_BUFFER,
                &[FrameUniform::zeroed()],
            )?,
            queries: QueryPool::timestamps(gpu, "pass timestamps", Stamp::COUNT)?,
            targets: None,
            sets: None,
            generation: (0, 0, 0, 0, 0, 0),
            shadow_pipeline,
            shadow: None,
            background: None,
            background_size: 1,
            background_key: None,
            env_key: (None, Vec::new(), None),
            textured_bases: Vec::new(),
            data_base: [None; 4],
            set_builds: 0,
            depth_range: crate::scene::camera::DEFAULT_DEPTH_RANGE,
            accumulated: None,
            denoiser: None,
        })
    }

    /// Whether the device blends each attachment on its own: accumulating
    /// frames with AOVs needs it ([`RenderSettings::accumulate`]).
    pub fn independent_blend(&self) -> bool {
        self.gpu.independent_blend
    }

    /// How often the persistent state was (re)made: what a test of "nothing
    /// is recreated that did not change" reads.
    pub fn stats(&self) -> RendererStats {
        RendererStats {
            target_builds: self.generation.0,
            scene_uploads: self.generation.1,
            env_buffer_builds: self.generation.2,
            descriptor_set_builds: self.set_builds,
            lighting_variants: self.lighting.len(),
            bvh: self
                .scene
                .as_ref()
                .and_then(|g| g.bvh.as_ref())
                .map(|b| b.stats),
            accumulated_frames: self.accumulated.map_or(0, |a| a.1),
        }
    }

    /// The G-buffer pipeline of variant `i` ([`gbuffer_variant`]), made on
    /// first use and kept (every variant has the same set layout).
    pub(super) fn gbuffer_pipeline(&mut self, i: usize) -> Result<&Pipeline, RenderError> {
        if self.gbuffer[i].is_none() {
            let (specular, emissive) = (i & 1 == 1, i & 2 == 2);
            let formats: Vec<vk::Format> = gbuffer_channels(specular, emissive)
                .into_iter()
                .map(|c| GBUF_FORMATS[c])
                .collect();
            let p = Pipeline::new(
                &self.gpu,
                &PipelineDesc {
                    name: &format!("gbuffer variant {i}"),
                    vertex_spv: &spirv_words(GBUFFER_VERT),
                    fragment_spv: &spirv_words(GBUFFER_FRAGS[i]),
                    color_formats: &formats,
                    depth_format: Some(DEPTH_FORMAT),
                    depth_compare: vk::CompareOp::GREATER,
                    vertex: Some((VERTEX_STRIDE, &VERTEX_ATTRIBUTES)),
                    bindings: &gbuffer_bindings(),
                    push_constant_bytes: std::mem::size_of::<DrawPush>() as u32,
                    blend: 0,
                },
            )?;
            self.gbuffer[i] = Some(p);
        }
        Ok(self.gbuffer[i].as_ref().expect("made above"))
    }

    /// The lighting pipeline for `v` (the probe's, `shaders/probe.frag`,
    /// if `v.probe`), compiled (naga, from the embedded include-resolved
    /// source) on first use and kept.
    pub fn lighting_pipeline(&mut self, v: Variant) -> Result<&Pipeline, RenderError> {
        if !self.lighting.contains_key(&v) {
            let (src, file, bindings) = if v.probe {
                (&self.probe_src, "probe.frag", probe_bindings())
            } else {
                (&self.lighting_src, "lighting.frag", lighting_bindings())
            };
            let spv =
                compile(src, naga::ShaderStage::Fragment, &v.defines()).map_err(|reason| {
                    GpuError::Shader {
                        name: format!("{file} {v:?}"),
                        reason,
                    }
                })?;
            let mut formats = vec![if v.fused_tonemap && !v.probe {
                LDR_FORMAT
            } else {
                HDR_FORMAT
            }];
            if v.aov && !v.probe {
                formats.extend([AOV_FORMAT; 5]);
            }
            // The denoiser's pair after the AOVs, accumulated as the image is.
            let mut blend = v.accumulate as u32;
            if v.denoise && !v.probe {
                blend |= (v.accumulate as u32 * 3) << formats.len();
                formats.extend([RATIO_FORMAT; 2]);
            }
            let p = Pipeline::new(
                &self.gpu,
                &PipelineDesc {
                    name: &format!("lighting {}", v.label()),
                    vertex_spv: &spirv_words(FULLSCREEN_VERT),
                    fragment_spv: &spv,
                    color_formats: &formats,
                    depth_format: None,
                    depth_compare: vk::CompareOp::LESS,
                    vertex: None,
                    bindings: &bindings,
                    push_constant_bytes: 0,
                    blend,
                },
            )?;
            self.lighting.insert(v, p);
        }
        Ok(&self.lighting[&v])
    }

    /// Renders `scene` (with `env` loaded for its environment, if any) and
    /// reads back what `s.readback` asks for.
    pub fn render(
        &mut self,
        scene: &Scene,
        env: Option<&Environment>,
        s: &RenderSettings,
    ) -> Result<Frame, RenderError> {
        self.render_and_present(scene, env, s, None)
    }

    /// [`Renderer::render`], with the preview's commands added to the same
    /// submission (see [`Present`]).
    pub fn render_and_present(
        &mut self,
        scene: &Scene,
        env: Option<&Environment>,
        s: &RenderSettings,
        present: Option<Present>,
    ) -> Result<Frame, RenderError> {
        let mut variant = self.frame_variant(scene, env, s)?;
        let gbuffer_variant = gbuffer_variant(scene, variant);
        self.gbuffer_pipeline(gbuffer_variant)?;
        let gpu = self.gpu.clone();
        let (w, h) = (s.width, s.height);
        // Targets: recreated only when the size changes.
        if self
            .targets
            .as_ref()
            .is_none_or(|t| (t.width, t.height) != (w, h))
        {
            self.targets = None;
            self.targets = Some(Targets::new(&gpu, w, h)?);
            self.generation.0 += 1;
        }
        self.targets
            .as_mut()
            .expect("made above")
            .ensure_readback(&gpu, s.readback)?;
        // Geometry and textures: uploaded again only when they changed.
        let scene_fingerprint = fingerprint(scene);
        if self
            .scene
            .as_ref()
            .is_none_or(|g| g.fingerprint != scene_fingerprint)
        {
            let keep = self.scene.take().map(|g| g.textures).unwrap_or_default();
            self.sets = None;
            self.scene = Some(SceneGpu::upload(&gpu, scene, keep, scene_fingerprint)?);
            self.generation.1 += 1;
        }
        // The BVH: built once per scene upload, when a frame first traces rays.
        let shadow_mode = crate::technique::shadows::by_id(variant.shadows);
        if shadow_mode.traces_rays()
            && self
                .scene
                .as_mut()
                .expect("uploaded above")
                .ensure_bvh(&gpu, scene)?
        {
            self.sets = None;
            self.generation.5 += 1;
        }
        let depth = scene.camera.depth_range(super::scene_gpu::union(
            &self.scene.as_ref().expect("uploaded").bounds,
        ));
        // Materials: rewritten every frame (the previous frame finished).
        if let Some(g) = self.scene.as_mut() {
            g.materials.write(&material_records(scene));
        }
        let (shaded, (lights, records, area_forms)) = self.light_order(scene, s, &mut variant)?;
        self.write_env(env, s, variant, &lights)?;
        let baseline = s
            .area_method
            .is_some_and(crate::technique::AreaMethod::is_baseline);
        self.write_lights(&lights, &scene.punctual_lights, baseline, &records);
        self.write_background(env, s)?;
        let mut uniform = frame_uniform(
            scene,
            env.is_some(),
            s,
            variant,
            lights.len(),
            [self.background_size, env.map_or(0, |e| e.cube.size as u32)],
            self.data_base,
            depth,
        );
        uniform.area_forms = [area_forms[0], area_forms[1], 0, 0];
        if let (Some(b), n @ 1.., true) = (
            self.scene.as_ref().and_then(|g| g.bvh.as_ref()),
            s.shadows.rays(),
            shadow_mode.traces_rays(),
        ) {
            // Environment rays where the map's sampling table is laid out.
            let env_rays = n * self.data_base[DATA_ENV_SAMPLER.index].is_some() as u32;
            uniform.shadow_params = [n, b.first_triangle, b.triangles, env_rays];
        }
        self.uniforms.write(&[uniform]);
        let shadow_casters = if shadow_mode.renders_cubes() {
            casters(&shaded, &scene.punctual_lights)
        } else {
            Vec::new()
        };
        self.ensure_shadow_atlas(&shadow_casters)?;
        self.ensure_sets(gbuffer_variant)?;
        if variant.denoise {
            self.ensure_denoiser(s.readback.gbuffer)?;
        }
        self.depth_range = depth;
        let clip_to_camera = uniform.clip_to_camera;
        self.record_and_submit(
            scene,
            s,
            (variant, gbuffer_variant, clip_to_camera),
            &shadow_casters,
            present,
        )?;
        self.shadows_made();
        self.read_frame(s, variant)
    }

    /// The denoiser's pipelines (first use) and its images for the
    /// current targets, with the pair's read-back buffers if `readback`.
    fn ensure_denoiser(&mut self, readback: bool) -> Result<(), RenderError> {
        let gpu = self.gpu.clone();
        let dn = match &mut self.denoiser {
            Some(dn) => dn,
            none => none.insert(Denoiser::new(&gpu)?),
        };
        let t = self.targets.as_ref().expect("made before the denoiser");
        dn.ensure(&gpu, t, self.generation.0, self.sampler.raw, readback)
    }

    /// Records the frame's passes ([`FrameCtx::record`]) and submits them,
    /// with the preview's commands and semaphores if given, and waits.
    fn record_and_submit(
        &mut self,
        scene: &Scene,
        s: &RenderSettings,
        (variant, gbuffer_variant, clip_to_camera): (Variant, usize, [f32; 16]),
        shadow_casters: &[super::shadow::ShadowCaster],
        present: Option<Present>,
    ) -> Result<(), RenderError> {
        let t = self.targets.as_ref().expect("made before recording");
        let accumulated = match (s.accumulate, self.accumulated) {
            // The mean of the k frames the caller counts, or of the
            // fewer the image holds when something in between reset it
            // (the mean then restarts and grows again instead of
            // staying one frame); more once the caller's count stops
            // growing: a mean over its last frames then.
            (Some(k), Some((generation, done, access, denoised)))
                if k > 0 && generation == self.generation.0 && denoised == variant.denoise =>
            {
                Some((k.min(done), access))
            }
            _ => None,
        };
        let ctx = FrameCtx {
            d: &self.gpu.device,
            t,
            scene: self.scene.as_ref().expect("made before recording"),
            sets: self.sets.as_ref().expect("made before recording"),
            atlas: self.shadow.as_ref().expect("made before recording"),
            casters: shadow_casters,
            shadow_pipeline: &self.shadow_pipeline,
            gbuffer_pipeline: self.gbuffer[gbuffer_variant]
                .as_ref()
                .expect("made before recording"),
            lighting_pipeline: &self.lighting[&variant],
            tonemap_pipeline: &self.tonemap,
            variant,
            settings: s,
            world_to_clip: scene
                .camera
                .world_to_clip_jittered((t.width, t.height), self.depth_range, s.jitter)
                .as_mat4()
                .to_cols_array(),
            queries: self.queries.raw,
            accumulated,
            denoise: match (&self.denoiser, variant.denoise) {
                (Some(dn), true) => Some(DenoiseCtx {
                    level: &dn.level,
                    last: &dn.last,
                    images: dn.images.as_ref().expect("made before recording"),
                    levels: s.denoise.levels().min(DENOISE_MAX_LEVELS),
                    clip_to_camera,
                    // A frame that shows or reads back no image (one of
                    // `render --spp`'s first samples) has nothing to filter.
                    filter: s.readback.ldr || s.readback.hdr || present.is_some(),
                    mixed: accumulated.is_some(),
                }),
                _ => None,
            },
        };
        // What the HDR image holds after this frame, for the next one.
        let next = variant.accumulate.then(|| {
            let done = ctx.accumulated.map_or(1, |(k, _)| k + 1);
            // The denoiser read the accumulated images; else the readback
            // may have copied the HDR target.
            let access = if variant.denoise {
                SHADER_READ
            } else if s.readback.hdr {
                barrier::TRANSFER_SRC
            } else {
                SHADER_READ
            };
            (self.generation.0, done, access, variant.denoise)
        });
        let (wait, signal) = present
            .as_ref()
            .map_or((&[][..], &[][..]), |p| (p.wait, p.signal));
        let present_record = present.map(|p| p.record);
        self.gpu.submit_and_wait_with(wait, signal, move |cmd| {
            // SAFETY: every object in `ctx` outlives the submission (waited on).
            unsafe { ctx.record(cmd, present_record) }
        })?;
        self.accumulated = next;
        Ok(())
    }

    fn read_frame(&self, s: &RenderSettings, variant: Variant) -> Result<Frame, RenderError> {
        let t = self.targets.as_ref().expect("rendered");
        let timings = Some(Stamp::timings(&self.queries.read_ns()?));
        let px = (t.width * t.height) as usize;
        let read4 = |b: Option<&Buffer>| -> Vec<[f32; 4]> {
            b.map(|b| bytemuck::cast_slice::<u8, [f32; 4]>(&b.mapped()[..px * 16]).to_vec())
                .unwrap_or_default()
        };
        let gbuf = |i: usize| {
            if s.readback.gbuffer {
                read4(t.readback_gbuffer.as_ref().map(|b| &b[i]))
            } else {
                Vec::new()
            }
        };
        let pair = |i: usize| match (&self.denoiser, variant.denoise && s.readback.gbuffer) {
            (Some(dn), true) => read4(
                dn.images
                    .as_ref()
                    .and_then(|im| im.readback.as_ref())
                    .map(|b| &b[i]),
            ),
            _ => Vec::new(),
        };
        let ldr = match (&t.readback_ldr, s.readback.ldr) {
            (Some(b), true) => b.mapped()[..px * 4]
                .chunks_exact(4)
                .map(|c| [c[0], c[1], c[2], c[3]])
                .collect(),
            _ => Vec::new(),
        };
        Ok(Frame {
            width: t.width,
            height: t.height,
            position: gbuf(0),
            normal: gbuf(1),
            albedo: gbuf(2),
            specular: gbuf(3),
            emission: gbuf(4),
            ratio_shadowed: pair(0),
            ratio_unshadowed: pair(1),
            beauty: if s.readback.hdr {
                read4(t.readback_hdr.as_ref())
            } else {
                Vec::new()
            },
            ldr,
            timings,
            variant,
        })
    }
}

use bytemuck::Zeroable;
