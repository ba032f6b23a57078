//! glTF materials: every texture slot with its UV transform, the
//! metallic-roughness inputs, normal, occlusion and emission, and
//! MikkTSpace tangents for meshes with a normal map and no TANGENT.

use super::invalid;
use super::textures::load_texture;
use crate::scene::{
    Material, NormalTexture, OcclusionTexture, Pbr, SceneError, Texture, TextureRef, UvTransform,
    material_from_pbr,
};
use std::collections::HashMap;
use std::path::Path;
use std::sync::Arc;

/// Decoded images by (glTF texture index, sRGB): one image may serve as
/// colour in one slot and as data in another.
pub(super) type TextureCache = HashMap<(usize, bool), Arc<Texture>>;

/// What [`import_material`] reads besides the material.
pub(super) struct MaterialInputs<'a> {
    pub path: &'a Path,
    pub base: &'a Path,
    pub buffers: &'a [Vec<u8>],
    pub root: &'a gltf::json::Root,
    pub cache: &'a mut TextureCache,
    pub warnings: &'a mut Vec<String>,
}

/// A `KHR_texture_transform` as read: offset, rotation, scale, UV set.
type RawTransform = ([f32; 2], f32, [f32; 2], Option<u32>);

fn raw(t: gltf::texture::TextureTransform) -> RawTransform {
    (t.offset(), t.rotation(), t.scale(), t.tex_coord())
}

/// A `KHR_texture_transform` (checked finite); the UV set it names, if any.
fn transform_of(
    path: &Path,
    what: &str,
    t: RawTransform,
) -> Result<(UvTransform, Option<u32>), SceneError> {
    let u = UvTransform {
        offset: t.0.map(f64::from),
        rotation: t.1 as f64,
        scale: t.2.map(f64::from),
    };
    if !(u.offset.iter().chain(&u.scale).all(|x| x.is_finite()) && u.rotation.is_finite()) {
        return Err(invalid(
            path,
            format!("{what}: KHR_texture_transform values must be finite"),
        ));
    }
    Ok((u, t.3))
}

impl MaterialInputs<'_> {
    /// The texture of one slot, or `None` (warned) when it reads a UV set
    /// other than 0.
    fn slot(
        &mut self,
        what: &str,
        tex: gltf::Texture,
        tex_coord: u32,
        transform: Option<RawTransform>,
        srgb: bool,
    ) -> Result<Option<TextureRef>, SceneError> {
        let (transform, set) = match transform {
            Some(t) => {
                let (u, set) = transform_of(self.path, what, t)?;
                (u, set.unwrap_or(tex_coord))
            }
            None => (UvTransform::default(), tex_coord),
        };
        if set != 0 {
            self.warnings.push(format!(
                "{}: {what} is on UV set {set}; ignored (UV set 0 only)",
                self.path.display()
            ));
            return Ok(None);
        }
        let key = (tex.index(), srgb);
        let texture = match self.cache.get(&key) {
            Some(t) => t.clone(),
            None => {
                let t = Arc::new(load_texture(
                    self.path,
                    self.base,
                    &tex,
                    self.buffers,
                    srgb,
                )?);
                self.cache.insert(key, t.clone());
                t
            }
        };
        Ok(Some(TextureRef { texture, transform }))
    }

    /// A normal or occlusion texture (linear data): its slot, with the
    /// transform read from its extensions' JSON `others`, and its factor
    /// (`scale`, `strength`: `(name, value)`), checked finite.
    fn data_slot(
        &mut self,
        what: &str,
        (tex, tex_coord): (gltf::Texture, u32),
        others: Option<&serde_json::Map<String, serde_json::Value>>,
        (name, factor): (&str, f32),
    ) -> Result<Option<(TextureRef, f64)>, SceneError> {
        let factor = factor as f64;
        if !factor.is_finite() {
            return Err(invalid(self.path, format!("{what}: {name} must be finite")));
        }
        let transform = self.raw_transform(what, others)?;
        Ok(self
            .slot(what, tex, tex_coord, transform, false)?
            .map(|t| (t, factor)))
    }

    /// The transform of a normal or occlusion texture, from its
    /// extensions' JSON (the `gltf` crate reads it only for `textureInfo`).
    fn raw_transform(
        &self,
        what: &str,
        others: Option<&serde_json::Map<String, serde_json::Value>>,
    ) -> Result<Option<RawTransform>, SceneError> {
        let Some(v) = others.and_then(|e| e.get("KHR_texture_transform")) else {
            return Ok(None);
        };
        let t: gltf::json::extensions::texture::TextureTransform =
            serde_json::from_value(v.clone())
                .map_err(|e| invalid(self.path, format!("{what}: KHR_texture_transform: {e}")))?;
        Ok(Some((t.offset.0, t.rotation.0, t.scale.0, t.tex_coord)))
    }
}

/// The Phong-like material of glTF material `m` with every texture it
/// uses (formulas in docs/math.md section 13).
pub(super) fn import_material(
    m: gltf::Material,
    inputs: &mut MaterialInputs,
) -> Result<Material, SceneError> {
    let name = m.name().unwrap_or("(unnamed)").to_string();
    let what = |slot: &str| format!("material {name}: {slot} texture");
    let pbr = m.pbr_metallic_roughness();
    let c = pbr.base_color_factor();
    let base_color = [c[0] as f64, c[1] as f64, c[2] as f64];
    let (metallic, roughness) = (pbr.metallic_factor() as f64, pbr.roughness_factor() as f64);
    let mut material = material_from_pbr(base_color, metallic, roughness);
    if let Some(info) = pbr.base_color_texture() {
        material.base_color_texture = inputs.slot(
            &what("base colour"),
            info.texture(),
            info.tex_coord(),
            info.texture_transform().map(raw),
            true,
        )?;
    }
    let mr_texture = match pbr.metallic_roughness_texture() {
        Some(info) => inputs.slot(
            &what("metallic-roughness"),
            info.texture(),
            info.tex_coord(),
            info.texture_transform().map(raw),
            false,
        )?,
        None => None,
    };
    // Per pixel whenever a texture changes base colour, metallic or
    // roughness: the specular colour of a metal follows its base colour
    // texture too.
    if material.base_color_texture.is_some() || mr_texture.is_some() {
        material.pbr = Some(Pbr {
            base_color,
            metallic,
            roughness,
            metallic_roughness_texture: mr_texture,
        });
    }
    let json = m.index().map(|i| &inputs.root.materials[i]);
    if let Some(t) = m.normal_texture() {
        let ext = json.and_then(|j| j.normal_texture.as_ref()?.extensions.as_ref());
        let slot = inputs.data_slot(
            &what("normal"),
            (t.texture(), t.tex_coord()),
            ext.map(|e| &e.others),
            ("scale", t.scale()),
        )?;
        material.normal_texture = slot.map(|(texture, scale)| NormalTexture { texture, scale });
    }
    if let Some(t) = m.occlusion_texture() {
        let ext = json.and_then(|j| j.occlusion_texture.as_ref()?.extensions.as_ref());
        let slot = inputs.data_slot(
            &what("occlusion"),
            (t.texture(), t.tex_coord()),
            ext.map(|e| &e.others),
            ("strength", t.strength()),
        )?;
        material.occlusion_texture = slot.map(|(texture, strength)| OcclusionTexture {
            texture,
            strength: strength.clamp(0.0, 1.0),
        });
    }
    let strength = m.emissive_strength().unwrap_or(1.0) as f64;
    let e = m.emissive_factor();
    material.emissive = [e[0] as f64, e[1] as f64, e[2] as f64].map(|x| x * strength);
    if !material.emissive.iter().all(|x| x.is_finite() && *x >= 0.0) {
        return Err(invalid(
            inputs.path,
            format!(
                "material {name}: emissiveFactor times emissiveStrength must be finite and >= 0"
            ),
        ));
    }
    if let Some(info) = m.emissive_texture() {
        material.emissive_texture = inputs.slot(
            &what("emissive"),
            info.texture(),
            info.tex_coord(),
            info.texture_transform().map(raw),
            true,
        )?;
    }
    if m.alpha_mode() != gltf::material::AlphaMode::Opaque {
        inputs.warnings.push(format!(
            "{}: material {name} uses alpha mode {:?}; rendered opaque",
            inputs.path.display(),
            m.alpha_mode()
        ));
    }
    Ok(material)
}

/// [`generate_tangents`]' result: per output vertex the input vertex it
/// copies, the new indices, per output vertex its tangent.
pub type Tangents = (Vec<u32>, Vec<u32>, Vec<[f32; 4]>);

/// One triangle list for [`mikktspace::generate_tangents`].
struct TangentInput<'a> {
    positions: &'a [[f32; 3]],
    normals: &'a [[f32; 3]],
    uvs: &'a [[f32; 2]],
    indices: &'a [u32],
    /// Per triangle corner.
    out: Vec<[f32; 4]>,
}

impl mikktspace::Geometry for TangentInput<'_> {
    fn num_faces(&self) -> usize {
        self.indices.len() / 3
    }
    fn num_vertices_of_face(&self, _face: usize) -> usize {
        3
    }
    fn position(&self, face: usize, vert: usize) -> [f32; 3] {
        self.positions[self.indices[face * 3 + vert] as usize]
    }
    fn normal(&self, face: usize, vert: usize) -> [f32; 3] {
        self.normals[self.indices[face * 3 + vert] as usize]
    }
    fn tex_coord(&self, face: usize, vert: usize) -> [f32; 2] {
        self.uvs[self.indices[face * 3 + vert] as usize]
    }
    fn set_tangent_encoded(&mut self, tangent: [f32; 4], face: usize, vert: usize) {
        self.out[face * 3 + vert] = tangent;
    }
}

/// MikkTSpace tangents (the reference algorithm, through the `mikktspace`
/// crate) for an indexed triangle list: one tangent per corner, then
/// corners of a vertex with the same tangent welded back into one vertex.
/// Returns, per output vertex, the input vertex it copies; the new
/// indices; and per output vertex its tangent. `None` when the algorithm
/// fails (degenerate UVs everywhere).
pub fn generate_tangents(
    positions: &[[f32; 3]],
    normals: &[[f32; 3]],
    uvs: &[[f32; 2]],
    indices: &[u32],
) -> Option<Tangents> {
    let mut input = TangentInput {
        positions,
        normals,
        uvs,
        indices,
        out: vec![[0.0; 4]; indices.len()],
    };
    if !mikktspace::generate_tangents(&mut input) {
        return None;
    }
    let mut welded: HashMap<(u32, [u32; 4]), u32> = HashMap::new();
    let (mut source, mut tangents, mut new_indices) = (Vec::new(), Vec::new(), Vec::new());
    for (&i, t) in indices.iter().zip(&input.out) {
        let key = (i, t.map(f32::to_bits));
        let next = source.len() as u32;
        let v = *welded.entry(key).or_insert_with(|| {
            source.push(i);
            tangents.push(*t);
            next
        });
        new_indices.push(v);
    }
    Some((source, new_indices, tangents))
}
