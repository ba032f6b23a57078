//! Shadows (docs/math.md section 12): one distance cube per shadowed light
//! (six `SHADOW_SIZE^2` faces of distances from the light's centre, layers
//! `6 i .. 6 i + 5` of one array image, in the cube's face order), rendered
//! before the G-buffer and read by the lighting pass's percentage-closer
//! soft shadows (`shaders/inc/shadow.glsl`). The closed forms stay
//! unshadowed integrals; a light's `E` and `S` are scaled by its visibility,
//! which is exactly 1 where nothing occludes it.

use super::RenderError;
use super::passes::{DrawPush, color_attachment, depth_attachment, viewport};
use super::scene_gpu::SceneGpu;
use crate::geometry::cube::FACE_AXES;
use crate::gpu::barrier::{
    self, COLOR_WRITE, DEPTH_WRITE, SHADER_READ, TRANSFER_SRC, UNDEFINED, subresource,
};
use crate::gpu::{Buffer, Gpu, Image, Pipeline};
use crate::scene::{Punctual, PunctualLight};
use crate::shading::Emitter;
use ash::vk;
use glam::{DMat4, DVec3, DVec4};
use std::sync::Arc;

/// Texels per side of each shadow cube face.
pub const SHADOW_SIZE: u32 = 256;
/// The distance a face is cleared to (no surface): `SHADOW_FAR` in GLSL.
pub const SHADOW_FAR: f32 = 1e30;
pub const SHADOW_FORMAT: vk::Format = vk::Format::R32_SFLOAT;
pub const SHADOW_DEPTH_FORMAT: vk::Format = vk::Format::D32_SFLOAT;
const NEAR: f64 = 1e-3;
const FAR: f64 = 1e4;

/// A light as the shadow pass sees it: its centre, and the axis of the
/// half-space it emits into (none: every direction).
#[derive(Clone, Copy, Debug)]
pub struct ShadowCaster {
    pub centre: DVec3,
    pub axis: Option<DVec3>,
    /// Directional lights get no cube (their layers are only cleared).
    pub skip: bool,
}

/// The casters of `scene` in the lighting pass's order: rectangles, then
/// punctual lights; at most `MAX_SHADOW_CASTERS` (the lights after them are
/// unshadowed).
pub fn casters(rects: &[Emitter], punctual: &[PunctualLight]) -> Vec<ShadowCaster> {
    let mut out: Vec<ShadowCaster> = rects
        .iter()
        .map(|l| ShadowCaster {
            centre: l.corner() + 0.5 * (l.edge1() + l.edge2()),
            axis: Some(l.edge1().cross(l.edge2()).normalize_or_zero()),
            skip: false,
        })
        .collect();
    out.extend(punctual.iter().map(|l| match l.kind {
        Punctual::Point => ShadowCaster {
            centre: l.position,
            axis: None,
            skip: false,
        },
        Punctual::Spot { direction, .. } => ShadowCaster {
            centre: l.position,
            axis: Some(direction),
            skip: false,
        },
        Punctual::Directional { .. } => ShadowCaster {
            centre: l.position,
            axis: None,
            skip: true,
        },
    }));
    out.truncate(super::layout::MAX_SHADOW_CASTERS as usize);
    out
}

/// World to clip for face `face` of the cube centred at `c`: clip
/// `(q.U, q.V, A q.F + B, q.F)` with `q = x - c`, so that the face's
/// `(s, t)` are its NDC and its texels are those `face_of` finds.
pub fn face_world_to_clip(c: DVec3, face: usize) -> DMat4 {
    let [f, u, v] = FACE_AXES[face];
    let a = FAR / (FAR - NEAR);
    let b = -NEAR * FAR / (FAR - NEAR);
    let row = |axis: DVec3, scale: f64, add: f64| {
        DVec4::new(
            axis.x * scale,
            axis.y * scale,
            axis.z * scale,
            -scale * axis.dot(c) + add,
        )
    };
    DMat4::from_cols(
        row(u, 1.0, 0.0),
        row(v, 1.0, 0.0),
        row(f, a, b),
        row(f, 1.0, 0.0),
    )
    .transpose()
}

/// Whether face `face` lies wholly behind the half-space the light emits
/// into (every corner direction `F +- U +- V` has `axis . d <= 0`; the face
/// is convex, so then all of it does).
pub fn face_is_behind(axis: Option<DVec3>, face: usize) -> bool {
    let Some(axis) = axis else {
        return false;
    };
    let [f, u, v] = FACE_AXES[face];
    [(1.0, 1.0), (1.0, -1.0), (-1.0, 1.0), (-1.0, -1.0)]
        .iter()
        .all(|&(a, b)| axis.dot(f + a * u + b * v) <= 0.0)
}

/// The distance cubes of a frame's casters.
pub(super) struct ShadowAtlas {
    pub atlas: Image,
    pub depth: Image,
    pub casters: usize,
    /// What the cubes hold ([`caster_key`]: the scene's geometry and the
    /// casters), `None` when unknown; and what this frame renders into
    /// them, theirs once it has been submitted.
    pub made_for: Option<u64>,
    pub pending: Option<u64>,
    /// Whether this frame keeps the last frame's cubes (they hold what it
    /// would render: the view moved, or nothing did).
    pub keep: bool,
}

/// What a frame's cubes depend on: the scene's geometry (its GPU
/// fingerprint) and each caster's centre, axis and skip, FNV-1a over them.
pub fn caster_key(geometry: u64, casters: &[ShadowCaster]) -> u64 {
    const PRIME: u64 = 0x0000_0100_0000_01b3;
    let mix = |h: u64, v: u64| (h ^ v).wrapping_mul(PRIME);
    casters
        .iter()
        .fold(mix(0xcbf2_9ce4_8422_2325, geometry), |h, c| {
            let axis = c.axis.map_or([f64::NAN; 3], |a| a.to_array());
            let h = c
                .centre
                .to_array()
                .iter()
                .chain(&axis)
                .fold(h, |h, v| mix(h, v.to_bits()));
            mix(h, c.skip as u64)
        })
}

impl ShadowAtlas {
    /// Room for `casters` cubes (at least one layer, so the lighting pass
    /// always has an image to bind), `size` texels a side.
    pub fn new(gpu: &Arc<Gpu>, casters: usize, size: u32) -> Result<ShadowAtlas, RenderError> {
        Ok(ShadowAtlas {
            atlas: Image::array(
                gpu,
                "shadow cubes",
                size,
                size,
                (6 * casters).max(1) as u32,
                SHADOW_FORMAT,
                vk::ImageUsageFlags::COLOR_ATTACHMENT
                    | vk::ImageUsageFlags::SAMPLED
                    | vk::ImageUsageFlags::TRANSFER_SRC,
                vk::ImageAspectFlags::COLOR,
            )?,
            depth: Image::new(
                gpu,
                "shadow depth",
                size,
                size,
                SHADOW_DEPTH_FORMAT,
                vk::ImageUsageFlags::DEPTH_STENCIL_ATTACHMENT,
                vk::ImageAspectFlags::DEPTH,
            )?,
            casters,
            made_for: None,
            pending: None,
            keep: false,
        })
    }

    /// Records every caster's six faces (or, with `casters` empty, just
    /// readies the image for sampling), leaving the atlas in
    /// `SHADER_READ_ONLY_OPTIMAL`.
    ///
    /// # Safety
    /// `cmd` must be recording; every object must outlive the submission.
    pub unsafe fn record(
        &self,
        d: &ash::Device,
        cmd: vk::CommandBuffer,
        pipeline: &Pipeline,
        geometry: &SceneGpu,
        casters: &[ShadowCaster],
    ) {
        let all = vk::ImageSubresourceRange {
            layer_count: self.atlas.layers,
            ..subresource(vk::ImageAspectFlags::COLOR)
        };
        // SAFETY: the caller's contract.
        unsafe {
            if self.keep {
                // Last frame's cubes, left in SHADER_READ_ONLY_OPTIMAL by
                // it (and by a read-back); its submission has completed.
                return;
            }
            if casters.is_empty() {
                barrier::transition(d, cmd, self.atlas.raw, all, UNDEFINED, SHADER_READ);
                return;
            }
            barrier::transition(d, cmd, self.atlas.raw, all, UNDEFINED, COLOR_WRITE);
            let area = self.depth.rect();
            let viewport = [viewport(area)];
            let depth_range = subresource(vk::ImageAspectFlags::DEPTH);
            for (i, caster) in casters.iter().enumerate() {
                for face in 0..6 {
                    let layer = self.atlas.layer_views[6 * i + face];
                    barrier::transition(
                        d,
                        cmd,
                        self.depth.raw,
                        depth_range,
                        UNDEFINED,
                        DEPTH_WRITE,
                    );
                    let colour = [color_attachment(layer, [SHADOW_FAR, 0.0, 0.0, 0.0])];
                    let depth = depth_attachment(self.depth.view);
                    d.cmd_begin_rendering(
                        cmd,
                        &vk::RenderingInfo::default()
                            .render_area(area)
                            .layer_count(1)
                            .color_attachments(&colour)
                            .depth_attachment(&depth),
                    );
                    if !caster.skip && !face_is_behind(caster.axis, face) {
                        d.cmd_bind_pipeline(cmd, vk::PipelineBindPoint::GRAPHICS, pipeline.raw);
                        d.cmd_set_viewport(cmd, 0, &viewport);
                        d.cmd_set_scissor(cmd, 0, &[area]);
                        d.cmd_bind_vertex_buffers(cmd, 0, &[geometry.vertices.raw], &[0]);
                        d.cmd_bind_index_buffer(
                            cmd,
                            geometry.indices.raw,
                            0,
                            vk::IndexType::UINT32,
                        );
                        let c = caster.centre;
                        let push = DrawPush {
                            world_to_clip: face_world_to_clip(c, face).as_mat4().to_cols_array(),
                            extra: [c.x as f32, c.y as f32, c.z as f32, 0.0],
                        };
                        d.cmd_push_constants(
                            cmd,
                            pipeline.layout,
                            vk::ShaderStageFlags::VERTEX | vk::ShaderStageFlags::FRAGMENT,
                            0,
                            bytemuck::bytes_of(&push),
                        );
                        for (first, count, _) in &geometry.draws {
                            d.cmd_draw_indexed(cmd, *count, 1, *first, 0, 0);
                        }
                    }
                    d.cmd_end_rendering(cmd);
                }
            }
            barrier::transition(d, cmd, self.atlas.raw, all, COLOR_WRITE, SHADER_READ);
        }
    }
}

/// The distance cubes read back to the CPU (tests): `layers` faces of
/// `size^2` distances, layer `6 i + face`, row-major.
#[derive(Clone, Debug)]
pub struct ShadowCubes {
    pub size: usize,
    pub layers: usize,
    pub distance: Vec<f32>,
}

/// Tolerance of the occlusion test, relative to the receiver's distance
/// (`SHADOW_EPS` in GLSL).
pub const SHADOW_EPS: f64 = 5e-3;

/// The twin of `shadow_tap`: the distance stored for direction `d` in
/// cube `base / 6`, and the direction through its texel's centre.
pub fn shadow_tap(cubes: &ShadowCubes, base: usize, d: DVec3) -> (f64, DVec3) {
    let (face, s, t) = crate::geometry::cube::face_of(d);
    let size = cubes.size;
    let col = (((s + 1.0) * 0.5 * size as f64) as i64).clamp(0, size as i64 - 1) as usize;
    let row = (((t + 1.0) * 0.5 * size as f64) as i64).clamp(0, size as i64 - 1) as usize;
    let h = 1.0 / size as f64;
    let centre = crate::geometry::cube::face_point(
        face,
        -1.0 + (2.0 * col as f64 + 1.0) * h,
        -1.0 + (2.0 * row as f64 + 1.0) * h,
    )
    .normalize();
    let stored = cubes.distance[((base + face) * size + row) * size + col] as f64;
    (stored, centre)
}

/// The twin of `occludes`.
pub fn occludes(stored: f64, u: DVec3, q: DVec3, dr: f64, n: DVec3) -> bool {
    stored < dr * (1.0 - SHADOW_EPS) && n.dot(stored * u - q) > SHADOW_EPS * dr
}

/// The twin of `shadow_angle`: interleaved gradient noise as an angle.
pub fn shadow_angle(x: u32, y: u32) -> f64 {
    let f = |v: f64| v - v.floor();
    std::f64::consts::TAU * f(52.9829189 * f(0.06711056 * x as f64 + 0.00583715 * y as f64))
}

/// The twin of `blocks_light`: whether the blocker at `stored` along `u`
/// from the light's centre lies in the frustum from `q = p - c` to the
/// light (edges `e1`, `e2`; zero for a point), grown by its texel.
pub fn blocks_light(
    stored: f64,
    u: DVec3,
    q: DVec3,
    dr: f64,
    e1: DVec3,
    e2: DVec3,
    texel: f64,
) -> bool {
    let dir = stored * u - q;
    let g = e1.cross(e2);
    let area = g.length();
    let nl = if area > 0.0 { g / area } else { -q / dr };
    let denom = nl.dot(dir);
    if denom == 0.0 {
        return false;
    }
    let t = -nl.dot(q) / denom;
    if !(t > 0.0) {
        return false;
    }
    let x = q + t * dir;
    let pad = texel * stored * t;
    if !(area > 0.0) {
        return x.length() <= pad;
    }
    let (g11, g12, g22) = (e1.dot(e1), e1.dot(e2), e2.dot(e2));
    let det = g11 * g22 - g12 * g12;
    let (r1, r2) = (x.dot(e1), x.dot(e2));
    let a = (g22 * r1 - g12 * r2) / det;
    let b = (g11 * r2 - g12 * r1) / det;
    a.abs() <= 0.5 + pad / g11.sqrt() && b.abs() <= 0.5 + pad / g22.sqrt()
}

/// The twin of `light_visibility`: PCSS visibility of the light `index`
/// (centre `c`, edges `e1`, `e2`, zero for a point) from `p` with normal `n`.
#[allow(clippy::too_many_arguments)]
pub fn light_visibility(
    cubes: &ShadowCubes,
    index: usize,
    c: DVec3,
    e1: DVec3,
    e2: DVec3,
    p: DVec3,
    n: DVec3,
    angle: f64,
) -> f64 {
    if index >= super::layout::MAX_SHADOW_CASTERS as usize {
        return 1.0;
    }
    let w = e1.cross(e2).length().sqrt();
    let q = p - c;
    let dr = q.length();
    if !(dr > 0.0) {
        return 1.0;
    }
    let axis = q / dr;
    let helper = if axis.y.abs() < 0.9 {
        DVec3::Y
    } else {
        DVec3::X
    };
    let tx0 = helper.cross(axis).normalize();
    let ty0 = axis.cross(tx0);
    let tx = angle.cos() * tx0 + angle.sin() * ty0;
    let ty = axis.cross(tx);
    let base = 6 * index;
    let texel = 2.0 / cubes.size as f64;
    let search = (w / dr).max(1.5 * texel);
    let (mut blockers, mut blocker_sum) = (0.0, 0.0);
    for i in -2..=2 {
        for j in -2..=2 {
            let d = axis + (i as f64 * tx + j as f64 * ty) * (0.5 * search);
            let (stored, u) = shadow_tap(cubes, base, d);
            if occludes(stored, u, q, dr, n) && blocks_light(stored, u, q, dr, e1, e2, texel) {
                blockers += 1.0;
                blocker_sum += stored;
            }
        }
    }
    if blockers == 0.0 {
        return 1.0;
    }
    let db = blocker_sum / blockers;
    let penumbra = (0.5 * w * (dr - db) / (dr * db.max(1e-6))).clamp(1.5 * texel, search);
    let mut lit = 0.0;
    for i in -3..=3 {
        for j in -3..=3 {
            let d = axis + (i as f64 * tx + j as f64 * ty) * (penumbra / 3.0);
            let (stored, u) = shadow_tap(cubes, base, d);
            if !occludes(stored, u, q, dr, n) {
                lit += 1.0;
            }
        }
    }
    lit / 49.0
}

impl super::Renderer {
    /// The shadow cubes of `casters` (a 1x1 atlas for none), made anew
    /// only when their count changed, and rendered again only when the
    /// scene's geometry or a caster changed since the last frame: a view
    /// that only moves its camera keeps them.
    pub(super) fn ensure_shadow_atlas(
        &mut self,
        casters: &[ShadowCaster],
    ) -> Result<(), super::RenderError> {
        let count = casters.len();
        let size = if count == 0 { 1 } else { SHADOW_SIZE };
        if self
            .shadow
            .as_ref()
            .is_none_or(|a| a.casters != count || a.atlas.width != size)
        {
            self.sets = None;
            self.shadow = None;
            self.shadow = Some(ShadowAtlas::new(&self.gpu, count, size)?);
            self.generation.4 += 1;
        }
        let geometry = self.scene.as_ref().map_or(0, |g| g.fingerprint);
        let key = caster_key(geometry, casters);
        let atlas = self.shadow.as_mut().expect("made above");
        atlas.keep = count > 0 && atlas.made_for == Some(key);
        if !atlas.keep {
            // Unknown until this frame's cubes are submitted: a frame that
            // fails before then leaves them so.
            atlas.made_for = None;
            atlas.pending = Some(key);
        }
        Ok(())
    }

    /// After a frame was submitted: its cubes hold what it rendered.
    pub(super) fn shadows_made(&mut self) {
        if let Some(a) = self.shadow.as_mut()
            && let Some(k) = a.pending.take()
        {
            a.made_for = Some(k);
        }
    }

    /// The last frame's shadow cubes, read back (tests: the twin of the
    /// lighting pass's visibility reads them); `None` without shadows.
    pub fn read_shadow_cubes(&self) -> Result<Option<ShadowCubes>, super::RenderError> {
        let Some(atlas) = self.shadow.as_ref().filter(|a| a.casters > 0) else {
            return Ok(None);
        };
        let a = &atlas.atlas;
        let size = a.width as usize;
        let bytes = (a.layers as usize * size * size * 4) as u64;
        let buffer = Buffer::new(
            &self.gpu,
            "shadow readback",
            bytes,
            vk::BufferUsageFlags::TRANSFER_DST,
            gpu_allocator::MemoryLocation::GpuToCpu,
        )?;
        let range = vk::ImageSubresourceRange {
            layer_count: a.layers,
            ..subresource(vk::ImageAspectFlags::COLOR)
        };
        let d = &self.gpu.device;
        self.gpu.submit_and_wait(|cmd| unsafe {
            // SAFETY: the last frame finished (every frame waits); the
            // buffer outlives the wait.
            barrier::transition(d, cmd, a.raw, range, SHADER_READ, TRANSFER_SRC);
            let region = [vk::BufferImageCopy::default()
                .image_subresource(vk::ImageSubresourceLayers {
                    aspect_mask: vk::ImageAspectFlags::COLOR,
                    mip_level: 0,
                    base_array_layer: 0,
                    layer_count: a.layers,
                })
                .image_extent(vk::Extent3D {
                    width: a.width,
                    height: a.height,
                    depth: 1,
                })];
            d.cmd_copy_image_to_buffer(
                cmd,
                a.raw,
                vk::ImageLayout::TRANSFER_SRC_OPTIMAL,
                buffer.raw,
                &region,
            );
            barrier::transition(d, cmd, a.raw, range, TRANSFER_SRC, SHADER_READ);
            barrier::transfer_to_host(d, cmd);
        })?;
        Ok(Some(ShadowCubes {
            size,
            layers: a.layers as usize,
            distance: bytemuck::cast_slice::<u8, f32>(&buffer.mapped()[..bytes as usize]).to_vec(),
        }))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::cube::face_of;

    #[test]
    fn a_face_matrix_maps_points_to_their_face_coordinates() {
        let c = DVec3::new(0.3, -1.0, 2.0);
        for face in 0..6 {
            let m = face_world_to_clip(c, face);
            for &(s, t) in &[(0.0, 0.0), (0.5, -0.25), (-0.9, 0.8)] {
                let [f, u, v] = FACE_AXES[face];
                let x = c + 2.5 * (f + s * u + t * v);
                let clip = m * x.extend(1.0);
                let ndc = clip.truncate() / clip.w;
                assert!((ndc.x - s).abs() < 1e-12 && (ndc.y - t).abs() < 1e-12);
                assert!(ndc.z > 0.0 && ndc.z < 1.0);
                assert_eq!(face_of(x - c).0, face);
            }
        }
    }

    #[test]
    fn at_most_max_shadow_casters_lights_cast_shadows() {
        let mut scene = crate::scene::demo::scene().unwrap();
        let light = scene.lights[0].clone();
        scene.lights = vec![light; 20];
        let c = casters(&scene.lights, &scene.punctual_lights);
        assert_eq!(c.len(), crate::render::layout::MAX_SHADOW_CASTERS as usize);
        // The rectangle's centre and emission axis.
        assert!((c[0].axis.unwrap() + DVec3::Y).length() < 1e-12);
        assert!((c[0].centre - DVec3::new(0.0, 2.5, 0.0)).length() < 1e-12);
    }

    #[test]
    fn faces_behind_a_downward_light_are_culled() {
        let down = Some(-DVec3::Y);
        // +Y (face 2) is wholly behind; -Y (3) and the sides are not.
        assert!(face_is_behind(down, 2));
        for face in [0, 1, 3, 4, 5] {
            assert!(!face_is_behind(down, face), "{face}");
        }
        assert!(!face_is_behind(None, 2));
    }
}
