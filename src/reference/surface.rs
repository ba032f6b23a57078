//! What a reference shades at a point, in f64: the G-buffer's terms as a
//! frame's AOVs hold them ([`Surface::of_frame`]), or as a ray through the
//! scene's own triangles finds them ([`SceneSurfaces`]: the G-buffer
//! pass's twin, for the footprint reference of docs/math.md section 10.2).

use super::image::Aovs;
use crate::bvh::{Bvh, BvhError, scene_triangles};
use crate::geometry::octahedral::oct_decode;
use crate::scene::Scene;
use crate::scene::material::{TextureRef, material_from_pbr, perturb_normal, uv_transform};
use glam::{DVec2, DVec3};

/// A shaded point: where it is, its normals and its material's terms.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Surface {
    pub p: DVec3,
    /// The shading normal (unit).
    pub n: DVec3,
    /// The facet's geometric normal (unit, on the vertex normals' side),
    /// from which shadow rays start.
    pub ng: DVec3,
    pub albedo: [f64; 3],
    /// Ambient occlusion (environment light only).
    pub occlusion: f64,
    pub specular: [f64; 3],
    pub shininess: f64,
    pub emission: [f64; 3],
}

impl Surface {
    /// Pixel `i` of `frame` as the lighting pass read it (its geometric
    /// normal from the two octahedral coordinates the pass wrote in the
    /// normal's and the emission's w).
    pub fn of_frame(frame: &(dyn Aovs + Sync), i: usize) -> Surface {
        let d = |v: [f32; 4]| DVec3::new(v[0] as f64, v[1] as f64, v[2] as f64);
        let (a, s) = (frame.albedo()[i], frame.specular()[i]);
        Surface {
            p: d(frame.position()[i]),
            n: d(frame.normal()[i]),
            ng: oct_decode(DVec2::new(
                frame.normal()[i][3] as f64,
                frame.emission()[i][3] as f64,
            )),
            albedo: [a[0] as f64, a[1] as f64, a[2] as f64],
            occlusion: a[3] as f64,
            specular: [s[0] as f64, s[1] as f64, s[2] as f64],
            shininess: s[3] as f64,
            emission: d(frame.emission()[i]).to_array(),
        }
    }
}

/// A camera ray's nearest surface: the point's terms, the object it lies
/// on (an index into `Scene::objects`) and the distance along the ray.
#[derive(Clone, Copy, Debug)]
pub struct SurfaceHit {
    pub surface: Surface,
    pub object: usize,
    pub t: f64,
    /// The interpolated UV (set 0, before any texture transform).
    pub uv: [f64; 2],
}

/// The scene's triangles in a BVH with, for each, the object and the
/// triangle within it: what a camera ray sees, without the rasterizer.
pub struct SceneSurfaces<'a> {
    scene: &'a Scene,
    bvh: Bvh,
    /// `(object, triangle)` of each triangle in [`scene_triangles`] order.
    owner: Vec<(u32, u32)>,
}

impl<'a> SceneSurfaces<'a> {
    pub fn new(scene: &'a Scene) -> Result<SceneSurfaces<'a>, BvhError> {
        let bvh = Bvh::build(scene_triangles(scene)?)?;
        let owner = scene
            .objects
            .iter()
            .zip(0u32..)
            .flat_map(|(o, k)| (0..(o.mesh.indices.len() / 3) as u32).map(move |t| (k, t)))
            .collect();
        Ok(SceneSurfaces { scene, bvh, owner })
    }

    /// The nearest surface along `o + t d` (`d` unit), as the G-buffer
    /// pass evaluates it there (`shaders/gbuffer.frag` in f64: vertex
    /// attributes interpolated by the hit's barycentrics, textures read by
    /// [`crate::scene::material::Texture::sample_level0`]).
    pub fn trace(&self, o: DVec3, d: DVec3) -> Option<SurfaceHit> {
        let hit = self.bvh.closest(o, d, f64::INFINITY)?;
        let (object, tri) = self.owner[self.bvh.source[hit.triangle] as usize];
        let obj = &self.scene.objects[object as usize];
        let m = &obj.mesh;
        let idx: [usize; 3] = std::array::from_fn(|k| m.indices[3 * tri as usize + k] as usize);
        let v = idx.map(|i| m.vertices[i]);
        let pos = v.map(|v| DVec3::new(v[0] as f64, v[1] as f64, v[2] as f64));
        let p = o + hit.t * d;
        let b = barycentric(pos, p);
        let mix3 = |f: &dyn Fn(usize) -> DVec3| b[0] * f(0) + b[1] * f(1) + b[2] * f(2);
        let normal = mix3(&|k| DVec3::new(v[k][3] as f64, v[k][4] as f64, v[k][5] as f64));
        let uv = [
            b[0] * v[0][6] as f64 + b[1] * v[1][6] as f64 + b[2] * v[2][6] as f64,
            b[0] * v[0][7] as f64 + b[1] * v[1][7] as f64 + b[2] * v[2][7] as f64,
        ];
        let mat = &obj.material;
        let read = |t: &Option<TextureRef>| {
            t.as_ref().map_or([1.0; 3], |t| {
                t.sample_level0(uv_transform(t.transform.rows(), uv))
            })
        };
        let (head, base) = match &mat.pbr {
            Some(pbr) => (pbr.base_color, read(&mat.base_color_texture)),
            None => (mat.albedo, read(&mat.base_color_texture)),
        };
        let base: [f64; 3] = std::array::from_fn(|c| head[c] * base[c]);
        let (albedo, specular, shininess) = match &mat.pbr {
            Some(pbr) => {
                let mr = read(&pbr.metallic_roughness_texture);
                let q = material_from_pbr(base, pbr.metallic * mr[2], pbr.roughness * mr[1]);
                (q.albedo, q.specular, q.shininess)
            }
            None => (base, mat.specular, mat.shininess),
        };
        let n = match &mat.normal_texture {
            Some(nt) if !m.tangents.is_empty() => {
                let t4 = idx.map(|i| m.tangents[i]);
                let t = mix3(&|k| DVec3::new(t4[k][0] as f64, t4[k][1] as f64, t4[k][2] as f64));
                // The handedness interpolated too, as the vertex stage's output.
                let w = b[0] * t4[0][3] as f64 + b[1] * t4[1][3] as f64 + b[2] * t4[2][3] as f64;
                let texel = nt
                    .texture
                    .sample_level0(uv_transform(nt.texture.transform.rows(), uv));
                perturb_normal(normal, t, w, texel, nt.scale)
            }
            _ => normal.normalize(),
        };
        let occlusion = mat.occlusion_texture.as_ref().map_or(1.0, |t| {
            let r = t
                .texture
                .sample_level0(uv_transform(t.texture.transform.rows(), uv))[0];
            1.0 + t.strength * (r - 1.0)
        });
        let emissive = read(&mat.emissive_texture);
        let facet = (pos[1] - pos[0]).cross(pos[2] - pos[0]).normalize();
        let ng = if facet.dot(normal) < 0.0 {
            -facet
        } else {
            facet
        };
        Some(SurfaceHit {
            surface: Surface {
                p,
                n: n.normalize(),
                ng,
                albedo,
                occlusion,
                specular,
                shininess,
                emission: std::array::from_fn(|c| mat.emissive[c] * emissive[c]),
            },
            object: object as usize,
            t: hit.t,
            uv,
        })
    }
}

/// The barycentric coordinates of `p` (on the triangle's plane) in the
/// triangle `v`: each sub-triangle's area over the whole, signed.
fn barycentric(v: [DVec3; 3], p: DVec3) -> [f64; 3] {
    let g = (v[1] - v[0]).cross(v[2] - v[0]);
    let g2 = g.length_squared();
    let b1 = (p - v[0]).cross(v[2] - v[0]).dot(g) / g2;
    let b2 = (v[1] - v[0]).cross(p - v[0]).dot(g) / g2;
    [1.0 - b1 - b2, b1, b2]
}
