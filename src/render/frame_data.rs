//! What a frame reads besides the G-buffer, kept on the GPU between frames:
//! the light buffer, the environment data and the background cube
//! (rewritten in place), and the descriptor sets, rebuilt only when a
//! target, the scene's geometry, the environment or background buffer or
//! the shadow cubes they point at were replaced.

use super::RenderError;
use super::background::{Background, background_cube};
use super::layout::*;
use super::renderer::{LIGHT_VEC4S, Renderer};
use super::{RenderSettings, Variant};
use crate::env::Environment;
use crate::gpu::{Buffer, DescriptorPool, Resource, write_set};
use crate::methods::{self, NONE_ID};
use crate::scene::{Punctual, PunctualLight};
use crate::shading::Emitter;
use crate::shading::point_light::spot_cone;
use crate::technique::data::{self, DataBases, FrameData};
use crate::technique::handle::Handle;
use ash::vk;
use glam::DVec3;

/// The environment data on the GPU and the values it was made from.
pub(super) struct EnvGpu {
    pub buffer: Buffer,
    /// vec4s the buffer holds (its capacity).
    pub capacity: usize,
    pub data: Vec<[f32; 4]>,
}

/// Descriptor sets, valid while what they point at is the same (`key`: the
/// renderer's generations).
pub(super) struct FrameSets {
    pub key: (u64, u64, u64, u64, u64, u64),
    pub _pool: DescriptorPool,
    pub lighting: vk::DescriptorSet,
    pub tonemap: vk::DescriptorSet,
    /// One G-buffer set per draw: its material's textures (or white) and
    /// the material records.
    pub draws: Vec<vk::DescriptorSet>,
}

/// Writes `data` into the persistent buffer in `slot` (in place when it
/// fits); whether the buffer was replaced (the descriptor sets then are stale).
fn upload(
    gpu: &std::sync::Arc<crate::gpu::Gpu>,
    slot: &mut Option<EnvGpu>,
    name: &str,
    data: Vec<[f32; 4]>,
) -> Result<bool, RenderError> {
    match slot {
        Some(g) if g.data == data => Ok(false),
        Some(g) if data.len() <= g.capacity => {
            g.buffer.write(&data);
            g.data = data;
            Ok(false)
        }
        _ => {
            *slot = Some(EnvGpu {
                buffer: Buffer::with_data(gpu, name, vk::BufferUsageFlags::STORAGE_BUFFER, &data)?,
                capacity: data.len(),
                data,
            });
            Ok(true)
        }
    }
}

/// The frame setting `m` if the variant shades it (its GPU id is
/// `id`, or it is a chosen form, such as env-auto, that the variant
/// replaced by its choice); `None` for a term the variant leaves out.
fn shaded<H: Handle>(m: Option<H>, id: u32) -> Option<H> {
    m.filter(|m| {
        id != NONE_ID
            && m.entry().gpu.is_some_and(|g| {
                g.is_chosen() || methods::gpu_id(H::TABLE, m.entry().name) == Some(id)
            })
    })
}

impl Renderer {
    /// Rectangles, then point lights, into the persistent light buffer.
    /// A textured rectangle without its method's data (`textured_bases` 0)
    /// is dark, or with `textured_as_mean` (the point baseline) its mean
    /// radiance.
    pub(super) fn write_lights(
        &mut self,
        rects: &[Emitter],
        punctual: &[PunctualLight],
        textured_as_mean: bool,
        records: &[(f32, u32)],
    ) {
        let v4 = |v: glam::DVec3| [v.x as f32, v.y as f32, v.z as f32, 0.0];
        let mut lights: Vec<[f32; 4]> = Vec::with_capacity(LIGHT_VEC4S);
        for (i, l) in rects.iter().enumerate() {
            // check_frame refused lights without a radiance (points, lines).
            let mut rad = l.radiance().unwrap_or_default();
            // w: a textured light's data base plus one (write_env), else 0.
            let base = self.textured_bases.get(i).copied().unwrap_or(0);
            if let (Some(t), 0) = (l.texture(), base) {
                rad = std::array::from_fn(|c| {
                    if textured_as_mean {
                        rad[c] * t.mean[c]
                    } else {
                        0.0
                    }
                });
            }
            // The corner's w: the area budget's forms for this light
            // (technique::area::choice), 0 for every other method; the
            // first edge's w: its shadow slot and ray seed (its index
            // among the shaded lights, which the loops may reorder).
            let (word, slot) = records.get(i).copied().unwrap_or((0.0, i as u32));
            let (mut corner, mut edge1) = (v4(l.corner()), v4(l.edge1()));
            (corner[3], edge1[3]) = (word, slot as f32);
            lights.extend([
                corner,
                edge1,
                v4(l.edge2()),
                [rad[0] as f32, rad[1] as f32, rad[2] as f32, base as f32],
            ]);
        }
        for pl in punctual {
            let i = pl.intensity;
            let (kind, direction, cone) = match pl.kind {
                Punctual::Point => (PUNCTUAL_POINT, DVec3::ZERO, (0.0, 0.0)),
                Punctual::Spot {
                    direction,
                    inner_cone,
                    outer_cone,
                } => (PUNCTUAL_SPOT, direction, spot_cone(inner_cone, outer_cone)),
                Punctual::Directional { direction } => {
                    (PUNCTUAL_DIRECTIONAL, direction, (0.0, 0.0))
                }
            };
            let mut head = v4(pl.position);
            head[3] = kind as f32;
            lights.extend([
                head,
                v4(direction),
                [cone.0 as f32, cone.1 as f32, 0.0, 0.0],
                [i[0] as f32, i[1] as f32, i[2] as f32, 0.0],
            ]);
        }
        // check_frame bounds the count by MAX_AREA_LIGHTS.
        self.lights.write(&lights);
    }

    /// The frame data of this frame's methods and shadow mode, each slot
    /// they declare once (`technique::data`), then the textured lights'
    /// blocks, written into the persistent buffer (made larger only when it
    /// does not fit).
    pub(super) fn write_env(
        &mut self,
        env: Option<&Environment>,
        s: &RenderSettings,
        variant: Variant,
        rects: &[Emitter],
    ) -> Result<(), RenderError> {
        let env = env.filter(|_| variant.env != NONE_ID || variant.env_phong != NONE_ID);
        let area = shaded(s.area_method, variant.area);
        let textured_m = shaded(s.textured_method, variant.textured);
        let diffuse = shaded(s.env_method, variant.env);
        let glossy = shaded(s.env_phong_method, variant.env_phong);
        let shadows = Some(s.shadows).filter(|sh| sh.mode() == Ok(variant.shadows));
        // Every part of the frame that may read frame data.
        let parts: Vec<&dyn FrameData> = [
            area.as_ref().map(|m| m as &dyn FrameData),
            textured_m.as_ref().map(|m| m as &dyn FrameData),
            diffuse.as_ref().map(|m| m as &dyn FrameData),
            glossy.as_ref().map(|m| m as &dyn FrameData),
            shadows.as_ref().map(|m| m as &dyn FrameData),
        ]
        .into_iter()
        .flatten()
        .collect();
        // Textured lights read their method's data from it too, one block
        // per light (their textures known by their content ids).
        let textured = textured_m.map(|m| {
            let ids = rects
                .iter()
                .map(|l| l.texture().map(|t| t.content_id))
                .collect::<Vec<_>>();
            (m, ids)
        });
        // The data follows from the map and the parts: made again only
        // when one of them changed.
        let key = (
            env.map(|e| e.content_id),
            data::layout_key(&parts),
            textured.clone(),
        );
        if self.env.is_some() && self.env_key == key {
            return Ok(());
        }
        let (mut data, bases) = data::lay_out(&parts, env)?;
        self.data_base = bases;
        self.textured_bases = vec![0; rects.len()];
        if let Some((m, _)) = &textured {
            for (i, l) in rects.iter().enumerate() {
                if let Some(t) = l.texture() {
                    let block = m.gpu_data(t).ok_or_else(|| {
                        RenderError::Unsupported(format!("{m} is CPU-only (closedlight eval)"))
                    })?;
                    self.textured_bases[i] = data.len() as u32 + 1;
                    data.extend(block);
                }
            }
            if data.len() >= 1 << 24 {
                return Err(RenderError::Unsupported(format!(
                    "the textured lights' data ({} vec4s) exceeds what the light buffer can address (2^24)",
                    data.len()
                )));
            }
        }
        self.env_key = key;
        if upload(&self.gpu, &mut self.env, "environment data", data)? {
            self.sets = None;
            self.generation.2 += 1;
        }
        Ok(())
    }

    /// The background cube (the environment's, blurred as asked; one texel
    /// of zero without it), recomputed only when the map or blur changed.
    pub(super) fn write_background(
        &mut self,
        env: Option<&Environment>,
        s: &RenderSettings,
    ) -> Result<(), RenderError> {
        let (env, blur) = match (env, s.background) {
            (Some(e), Background::Environment { blur }) => (e, blur),
            _ => {
                if self.background.is_none() {
                    let zero = vec![[0.0f32; 4]];
                    upload(&self.gpu, &mut self.background, "background", zero)?;
                    self.background_key = None;
                    self.sets = None;
                    self.generation.3 += 1;
                }
                return Ok(());
            }
        };
        let key = (env.content_id, blur);
        if self.background_key == Some(key) {
            return Ok(());
        }
        let cube = background_cube(&env.cube, blur);
        let data: Vec<[f32; 4]> = cube
            .texels
            .iter()
            .map(|c| [c[0] as f32, c[1] as f32, c[2] as f32, 0.0])
            .collect();
        self.background_size = cube.size as u32;
        self.background_key = Some(key);
        if upload(&self.gpu, &mut self.background, "background", data)? {
            self.sets = None;
            self.generation.3 += 1;
        }
        Ok(())
    }

    /// Descriptor sets for the current targets, scene, buffers and shadow cubes.
    /// `gbuffer_variant`'s pipeline must exist (its set layout is every
    /// G-buffer variant's).
    pub(super) fn ensure_sets(&mut self, gbuffer_variant: usize) -> Result<(), RenderError> {
        if self.sets.as_ref().is_some_and(|s| s.key == self.generation) {
            return Ok(());
        }
        self.sets = None;
        let gpu = &self.gpu;
        let (Some(t), Some(g), Some(e), Some(bg), Some(sh)) = (
            &self.targets,
            &self.scene,
            &self.env,
            &self.background,
            &self.shadow,
        ) else {
            unreachable!("made before the sets");
        };
        let pool = DescriptorPool::new(gpu, "frame descriptors", 2 + g.draws.len() as u32)?;
        // Every lighting variant is created from the same bindings, so the
        // set layouts are identically defined and one set serves them all.
        // Not the probe's variants, kept in the same map: their set has the
        // probe's bindings (a frame set allocated from one crashed the
        // validation layer's descriptor update, in whichever process the
        // map's random order put a probe variant first).
        let any_lighting = self
            .lighting
            .iter()
            .find(|(v, _)| !v.probe)
            .map(|(_, p)| p)
            .expect("the frame's variant is compiled first");
        let lighting = pool.allocate(any_lighting.set_layout)?;
        let tonemap = pool.allocate(self.tonemap.set_layout)?;
        // One write per binding of each set's table (shaders/layout.txt):
        // a binding added there is a compile error here until it is written.
        let lighting_writes = LightingBinding::ALL.map(|b| {
            let r = match b {
                LightingBinding::Frame => Resource::Buffer(self.uniforms.raw),
                LightingBinding::GbufDepth => Resource::Image(t.depth.view),
                LightingBinding::GbufNormal => Resource::Image(t.gbuffer[0].view),
                LightingBinding::GbufAlbedo => Resource::Image(t.gbuffer[1].view),
                LightingBinding::GbufSpecular => Resource::Image(t.gbuffer[2].view),
                LightingBinding::GbufEmission => Resource::Image(t.gbuffer[3].view),
                LightingBinding::GbufSampler => Resource::Sampler(self.sampler.raw),
                LightingBinding::AreaLights => Resource::Buffer(self.lights.raw),
                LightingBinding::EnvData => Resource::Buffer(e.buffer.raw),
                LightingBinding::Background => Resource::Buffer(bg.buffer.raw),
                LightingBinding::ShadowMap => Resource::Image(sh.atlas.view),
                // Without ray-traced shadows nothing reads it: any buffer serves.
                LightingBinding::Bvh => {
                    Resource::Buffer(g.bvh.as_ref().map_or(self.uniforms.raw, |b| b.buffer.raw))
                }
            };
            (b.binding(), descriptor_type(b.kind()), r)
        });
        let tonemap_writes = TonemapBinding::ALL.map(|b| {
            let r = match b {
                TonemapBinding::TonemapHdr => Resource::Image(t.hdr.view),
                TonemapBinding::TonemapSampler => Resource::Sampler(self.sampler.raw),
            };
            (b.binding(), descriptor_type(b.kind()), r)
        });
        // SAFETY: the sets are fresh; every resource lives as long as the
        // sets (they are dropped first whenever one of them changes).
        unsafe {
            write_set(gpu, lighting, &lighting_writes);
            write_set(gpu, tonemap, &tonemap_writes);
        }
        // Each draw's texture: part of the scene's fingerprint, so fixed
        // for as long as these sets live.
        let mut draws = Vec::with_capacity(g.draws.len());
        for slots in &g.draw_textures {
            let layout = self.gbuffer[gbuffer_variant]
                .as_ref()
                .expect("made before the sets")
                .set_layout;
            let set = pool.allocate(layout)?;
            let tex = slots.map(|k| k.map_or(&self.white, |key| &g.textures[&key]));
            let writes = GbufferBinding::ALL.map(|b| {
                use GbufferBinding as G;
                let r = match b {
                    G::GbufBaseColor => Resource::Image(tex[0].image.view),
                    G::GbufMetallicRoughness => Resource::Image(tex[1].image.view),
                    G::GbufNormalMap => Resource::Image(tex[2].image.view),
                    G::GbufOcclusion => Resource::Image(tex[3].image.view),
                    G::GbufEmissive => Resource::Image(tex[4].image.view),
                    G::GbufBaseColorSampler => Resource::Sampler(tex[0].sampler.raw),
                    G::GbufMetallicRoughnessSampler => Resource::Sampler(tex[1].sampler.raw),
                    G::GbufNormalMapSampler => Resource::Sampler(tex[2].sampler.raw),
                    G::GbufOcclusionSampler => Resource::Sampler(tex[3].sampler.raw),
                    G::GbufEmissiveSampler => Resource::Sampler(tex[4].sampler.raw),
                    G::GbufMaterials => Resource::Buffer(g.materials.raw),
                };
                (b.binding(), descriptor_type(b.kind()), r)
            });
            // SAFETY: a fresh set; the textures and the material buffer
            // live as long as the scene upload.
            unsafe { write_set(gpu, set, &writes) };
            draws.push(set);
        }
        self.set_builds += 1;
        self.sets = Some(FrameSets {
            key: self.generation,
            _pool: pool,
            lighting,
            tonemap,
            draws,
        });
        Ok(())
    }
}

/// The lighting pass's frame block (`shaders/inc/frame.glsl`'s `Frame`).
#[repr(C)]
#[derive(Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
pub(in crate::render) struct FrameUniform {
    pub camera_position: [f32; 4],
    pub counts: [u32; 4],
    pub env_params: [f32; 4],
    /// Clip space to world space relative to the camera (`world - camera`):
    /// no large camera offset cancels in f32 when a position is unprojected.
    pub clip_to_camera: [f32; 16],
    /// rgb: colour, or the environment's scale; w: BACKGROUND_* mode.
    pub background: [f32; 4],
    /// x: the background cube's face size; y: the environment cube's.
    pub cube_sizes: [u32; 4],
    /// xyz: toward the eye of an orthographic camera; w: 1 orthographic.
    pub view_axis: [f32; 4],
    /// Each frame-data slot's first vec4 in the environment buffer
    /// (`technique::data`; 0 where not laid out).
    pub data_base: [u32; 4],
    /// Ray-traced shadows: samples per light, the first triangle's vec4 in
    /// the BVH buffer, the triangle count, environment samples.
    pub shadow_params: [u32; 4],
    /// x, y: the cosine and sine of the map's turn about +y
    /// (`crate::env::rotation`); z, w: 0.
    pub env_rotation: [f32; 4],
    /// x: the rectangles first in the buffer that an area budget shades
    /// exactly at every pixel; y: those after them by the paper's model;
    /// the rest choose as their records say (docs/math.md section 15.1).
    pub area_forms: [u32; 4],
}

const _: () = assert!(std::mem::size_of::<FrameUniform>() == 224);

/// The frame block of a frame of `scene` (`lights` rectangles shaded,
/// with a map if `has_env`) in variant `variant`.
#[allow(clippy::too_many_arguments)]
pub(super) fn frame_uniform(
    scene: &crate::scene::Scene,
    has_env: bool,
    s: &RenderSettings,
    variant: Variant,
    lights: usize,
    cube_sizes: [u32; 2],
    data_base: DataBases,
    depth: (f64, f64),
) -> FrameUniform {
    let (w, h) = (s.width, s.height);
    let env_intensity = scene
        .environment
        .as_ref()
        .map_or(0.0, |e| e.intensity as f32);
    let background = match (has_env, s.background) {
        (true, Background::Environment { .. }) => [
            env_intensity,
            env_intensity,
            env_intensity,
            BACKGROUND_ENVIRONMENT as f32,
        ],
        (false, Background::Environment { .. }) => [0.0, 0.0, 0.0, BACKGROUND_COLOUR as f32],
        (_, Background::Colour([r, g, b])) => [r, g, b, BACKGROUND_COLOUR as f32],
    };
    let cam = scene.camera.position;
    FrameUniform {
        camera_position: [cam.x as f32, cam.y as f32, cam.z as f32, 1.0],
        counts: [
            if variant.area == NONE_ID && variant.textured == NONE_ID {
                0
            } else {
                lights as u32
            },
            s.seed,
            w,
            if variant.punctual_lights {
                scene.punctual_lights.len() as u32
            } else {
                0
            },
        ],
        // y, z: the fused display transform's exposure scale and operator;
        // w: 1.0, the shader's opaque_one (shaders/inc/frame.glsl).
        env_params: [
            env_intensity,
            2f32.powf(s.exposure_ev),
            s.tonemap.id() as f32,
            1.0,
        ],
        clip_to_camera: (glam::DMat4::from_translation(-cam)
            * scene
                .camera
                .world_to_clip_jittered((w, h), depth, s.jitter)
                .inverse())
        .as_mat4()
        .to_cols_array(),
        background,
        cube_sizes: [cube_sizes[0], cube_sizes[1], 0, 0],
        view_axis: match scene.camera.projection {
            crate::scene::camera::Projection::Orthographic { .. } => {
                let a = scene.camera.to_eye(cam).as_vec3();
                [a.x, a.y, a.z, 1.0]
            }
            crate::scene::camera::Projection::Perspective { .. } => [0.0; 4],
        },
        data_base: data_base.map(|b| b.unwrap_or(0)),
        // Set by the renderer once the BVH is on the GPU.
        shadow_params: [0; 4],
        env_rotation: {
            let (c, s) = crate::env::rotation::rotation_cos_sin(s.env_rotation_deg);
            [c as f32, s as f32, 0.0, 0.0]
        },
        // Set by the renderer once it has ordered the lights.
        area_forms: [0; 4],
    }
}

/// What the textured lights' data was made from: the method and each
/// shaded rectangle's texture's content id (`None`: untextured).
pub(in crate::render) type TexturedKey = (crate::technique::TexturedMethod, Vec<Option<u64>>);

/// What the frame-data buffer was made from: the map's fingerprint, the
/// slots laid out with their parts' keys, and the textured lights'.
pub(in crate::render) type EnvKey = (Option<u64>, Vec<(usize, String)>, Option<TexturedKey>);
