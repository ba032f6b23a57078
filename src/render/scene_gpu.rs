//! A scene's geometry and textures on the GPU, uploaded once and kept until
//! the scene's content changes (the renderer compares a fingerprint of the
//! vertex, index and texture data every frame: a camera move re-uploads
//! nothing).

use super::RenderError;
use super::layout::MATERIAL_VEC4S;
use crate::gpu::barrier::{self, TRANSFER_DST, UNDEFINED};
use crate::gpu::{Buffer, Gpu, Image, Sampler, subresource};
use crate::scene::{Scene, Texture, UvTransform, Wrap};
use ash::vk;
use std::collections::HashMap;
use std::sync::Arc;

/// A texture on the GPU: its image (all mip levels) and sampler.
pub(super) struct GpuTexture {
    pub image: Image,
    pub sampler: Sampler,
    /// Keeps the CPU texture alive so its address stays a valid cache key.
    _source: Option<Arc<Texture>>,
}

/// One indexed draw: `(first index, index count, object index)`.
pub(super) type Draw = (u32, u32, usize);

pub(super) struct SceneGpu {
    pub vertices: Buffer,
    pub indices: Buffer,
    pub draws: Vec<Draw>,
    /// Each draw's texture per material slot (a key of `textures`;
    /// `None`: white), in [`crate::scene::material::TEXTURE_SLOTS`] order.
    pub draw_textures: Vec<[Option<usize>; 5]>,
    /// Every object's material record (`MATERIAL_VEC4S` vec4s each),
    /// rewritten every frame: a material change needs no upload.
    pub materials: Buffer,
    /// Textures by the address of their `Arc` (kept alive in [`GpuTexture`]).
    pub textures: HashMap<usize, GpuTexture>,
    pub fingerprint: u64,
    /// Each object's world-space bounding box (light culling, depth range).
    pub bounds: Vec<Bounds>,
    /// The BVH, once a frame needed it.
    pub bvh: Option<BvhGpu>,
}

/// An axis-aligned box `(min, max)`.
pub type Bounds = (glam::DVec3, glam::DVec3);

/// The bounding box of `mesh`'s vertices (`None`: no vertices).
pub fn mesh_bounds(mesh: &crate::scene::Mesh) -> Option<Bounds> {
    let mut it = mesh
        .vertices
        .iter()
        .map(|v| glam::DVec3::new(v[0] as f64, v[1] as f64, v[2] as f64));
    let first = it.next()?;
    Some(it.fold((first, first), |(lo, hi), p| (lo.min(p), hi.max(p))))
}

/// The box around every box of `bounds` (`None`: none).
pub fn union(bounds: &[Bounds]) -> Option<Bounds> {
    bounds
        .iter()
        .copied()
        .reduce(|(alo, ahi), (blo, bhi)| (alo.min(blo), ahi.max(bhi)))
}

/// The scene's BVH on the GPU ([`crate::bvh::Bvh::gpu_data`]), built when a
/// frame first traces shadow rays and kept with the geometry.
pub(super) struct BvhGpu {
    pub buffer: Buffer,
    /// The first triangle's vec4 in the buffer, and the triangle count.
    pub first_triangle: u32,
    pub triangles: u32,
    pub stats: crate::bvh::BvhStats,
}

/// A 64-bit fingerprint of what [`SceneGpu`] holds: every vertex and index
/// word and the identity of every texture (FNV-1a over 64-bit words; a
/// camera, light or material change leaves it unchanged, those are
/// recorded per frame).
pub(super) fn fingerprint(scene: &Scene) -> u64 {
    const PRIME: u64 = 0x0000_0100_0000_01b3;
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    let mut eat = |w: u64| h = (h ^ w).wrapping_mul(PRIME);
    for o in &scene.objects {
        eat(o.mesh.vertices.len() as u64);
        eat(o.mesh.indices.len() as u64);
        let words: &[u32] = bytemuck::cast_slice(&o.mesh.vertices);
        for pair in words.chunks(2) {
            eat(pair[0] as u64 | (pair.get(1).copied().unwrap_or(0) as u64) << 32);
        }
        for pair in o.mesh.indices.chunks(2) {
            eat(pair[0] as u64 | (pair.get(1).copied().unwrap_or(0) as u64) << 32);
        }
        for pair in o.mesh.tangents.chunks(2) {
            let w: &[u32] = bytemuck::cast_slice(pair);
            eat(w[0] as u64 | (w[1] as u64) << 32);
        }
        for slot in o.material.texture_slots() {
            eat(slot.map_or(0, |t| Arc::as_ptr(&t.texture) as u64));
        }
    }
    h
}

impl SceneGpu {
    /// Uploads every object into one vertex and one index buffer, and each
    /// texture not in `keep` (textures already uploaded are reused);
    /// `fingerprint` is [`fingerprint`]`(scene)`, which the caller computed.
    pub fn upload(
        gpu: &Arc<Gpu>,
        scene: &Scene,
        mut keep: HashMap<usize, GpuTexture>,
        fingerprint: u64,
    ) -> Result<SceneGpu, RenderError> {
        let mut vertices: Vec<[f32; 12]> = Vec::new();
        let mut indices: Vec<u32> = Vec::new();
        let mut draws = Vec::new();
        let mut draw_textures = Vec::new();
        let mut textures = HashMap::new();
        for (i, o) in scene.objects.iter().enumerate() {
            let base = vertices.len() as u32;
            let first = indices.len() as u32;
            // Position, normal, uv, then the tangent (zero without one).
            vertices.extend(o.mesh.vertices.iter().enumerate().map(|(i, v)| {
                let t = o.mesh.tangents.get(i).copied().unwrap_or([0.0; 4]);
                [
                    v[0], v[1], v[2], v[3], v[4], v[5], v[6], v[7], t[0], t[1], t[2], t[3],
                ]
            }));
            indices.extend(o.mesh.indices.iter().map(|i| i + base));
            let slots = o.material.texture_slots();
            draw_textures.push(slots.map(|t| t.map(|t| Arc::as_ptr(&t.texture) as usize)));
            for t in slots.into_iter().flatten() {
                let key = Arc::as_ptr(&t.texture) as usize;
                if let std::collections::hash_map::Entry::Vacant(slot) = textures.entry(key) {
                    slot.insert(match keep.remove(&key) {
                        Some(tex) => tex,
                        None => upload_texture(gpu, t, Some(t.texture.clone()))?,
                    });
                }
            }
            draws.push((first, o.mesh.indices.len() as u32, i));
        }
        let vertices = Buffer::with_data(
            gpu,
            "vertices",
            vk::BufferUsageFlags::VERTEX_BUFFER,
            if vertices.is_empty() {
                &[[0.0f32; 12]]
            } else {
                &vertices
            },
        )?;
        let indices = Buffer::with_data(
            gpu,
            "indices",
            vk::BufferUsageFlags::INDEX_BUFFER,
            if indices.is_empty() {
                &[0u32]
            } else {
                &indices
            },
        )?;
        let materials = Buffer::with_data(
            gpu,
            "materials",
            vk::BufferUsageFlags::STORAGE_BUFFER,
            &material_records(scene),
        )?;
        Ok(SceneGpu {
            vertices,
            indices,
            draws,
            draw_textures,
            materials,
            textures,
            fingerprint,
            bounds: scene
                .objects
                .iter()
                .filter_map(|o| mesh_bounds(&o.mesh))
                .collect(),
            bvh: None,
        })
    }

    /// Builds the BVH of `scene` (whose upload this is) and uploads it,
    /// unless there is one; whether it was made.
    pub fn ensure_bvh(&mut self, gpu: &Arc<Gpu>, scene: &Scene) -> Result<bool, RenderError> {
        if self.bvh.is_some() {
            return Ok(false);
        }
        let start = std::time::Instant::now();
        let bvh = crate::bvh::Bvh::from_scene(scene)
            .map_err(|e| RenderError::Unsupported(e.to_string()))?;
        let build_ms = start.elapsed().as_secs_f64() * 1e3;
        let data = bvh.gpu_data();
        let first = bvh.nodes.len() * crate::bvh::NODE_VEC4S;
        self.bvh = Some(BvhGpu {
            buffer: Buffer::with_data(gpu, "bvh", vk::BufferUsageFlags::STORAGE_BUFFER, &data)?,
            first_triangle: first as u32,
            triangles: bvh.triangles.len() as u32,
            stats: bvh.stats(build_ms),
        });
        Ok(true)
    }
}

/// Every object's material record, in object order (the layout is
/// `MATERIAL_VEC4S` in `shaders/layout.txt`; at least one record).
pub(super) fn material_records(scene: &Scene) -> Vec<[f32; 4]> {
    let f = |v: [f64; 3], w: f64| [v[0] as f32, v[1] as f32, v[2] as f32, w as f32];
    let mut out = Vec::with_capacity(scene.objects.len().max(1) * MATERIAL_VEC4S as usize);
    for o in &scene.objects {
        let m = &o.material;
        let (head, params) = match &m.pbr {
            Some(p) => (f(p.base_color, 1.0), [p.metallic, p.roughness]),
            None => (f(m.albedo, 0.0), [0.0, 1.0]),
        };
        out.push(head);
        out.push(f(m.specular, m.shininess));
        out.push([
            params[0] as f32,
            params[1] as f32,
            m.normal_texture.as_ref().map_or(1.0, |n| n.scale as f32),
            m.occlusion_texture
                .as_ref()
                .map_or(0.0, |t| t.strength as f32),
        ]);
        out.push(f(
            m.emissive,
            if m.normal_texture.is_some() { 1.0 } else { 0.0 },
        ));
        for slot in m.texture_slots() {
            let rows = slot.map_or(UvTransform::default(), |t| t.transform).rows();
            out.push(f([rows[0][0], rows[0][1], rows[0][2]], 0.0));
            out.push(f([rows[1][0], rows[1][1], rows[1][2]], 0.0));
        }
    }
    if out.is_empty() {
        out.resize(MATERIAL_VEC4S as usize, [0.0; 4]);
    }
    out
}

/// Uploads all mip levels of `t` (an `_SRGB` format for colour, so the
/// sampler decodes to linear; `_UNORM` for data maps).
pub(super) fn upload_texture(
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
        if t.srgb {
            vk::Format::R8G8B8A8_SRGB
        } else {
            vk::Format::R8G8B8A8_UNORM
        },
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
        barrier::transition(&gpu.device, cmd, image.raw, range, UNDEFINED, TRANSFER_DST);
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
        barrier::transition(
            &gpu.device,
            cmd,
            image.raw,
            range,
            TRANSFER_DST,
            barrier::SHADER_READ,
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
