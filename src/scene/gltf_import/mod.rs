//! glTF 2.0 import (`.glb`, or `.gltf` with external or data-URI buffers)
//! through the `gltf` crate, with every input checked before it is read:
//! buffers exist and are as long as declared, accessors have the types the
//! spec requires and lie inside their buffers, indices are in range,
//! positions are finite. Anything not supported is a warning naming it;
//! a file that cannot be rendered faithfully is an error.
//!
//! Supported: the default scene's node hierarchy (TRS or matrix), every
//! mesh primitive in triangle mode (indexed or not; other modes are skipped
//! with a warning), normals (generated, area-weighted, when missing), and
//! every material texture on UV set 0 with its `KHR_texture_transform`
//! (base colour, metallic-roughness, normal with the file's or MikkTSpace
//! tangents, occlusion, emissive with `KHR_materials_emissive_strength`),
//! mapped to the Phong-like material per pixel as docs/math.md section 13
//! gives ([`materials`]). Textures are PNG or JPEG, at most
//! [`MAX_TEXTURE_SIDE`] per side, sampled with the glTF sampler's wrap
//! modes and filters, mipmapped.
//!
//! `KHR_lights_punctual` point, spot and directional lights become punctual
//! lights (intensity times colour, placed and aimed by their node along its
//! -Z; spot cones as given; `range` is ignored).
//!
//! Warned and ignored: textures on UV sets other than 0, alpha modes other
//! than OPAQUE, cameras, skins, animations, morph targets, and any other
//! extension used. Rejected: any other required extension (e.g. Draco),
//! sparse accessors.

//! The import runs in stages, one file each: [`validate`] (the file, its
//! accessors and extensions), [`buffers`], then the node hierarchy here,
//! which hands each node's light to [`light`] and each triangle primitive
//! to [`primitive`].

mod buffers;
mod inputs;
mod light;
pub mod materials;
mod primitive;
mod textures;
mod validate;

pub use inputs::generate_normals;
use inputs::read_file;
use materials::TextureCache;
pub use materials::generate_tangents;

use super::{Material, Object, PunctualLight, SceneError};
use glam::{DMat4, DVec3};
use std::collections::HashMap;
use std::path::Path;

/// Extensions read (the rest are warned about, or refused when required).
pub const SUPPORTED_EXTENSIONS: [&str; 3] = [
    "KHR_lights_punctual",
    "KHR_materials_emissive_strength",
    "KHR_texture_transform",
];

/// Largest texture side accepted (texels).
pub const MAX_TEXTURE_SIDE: u32 = 8192;

/// Largest glTF/GLB or buffer file accepted (bytes).
pub const MAX_FILE_BYTES: u64 = 1 << 30;
/// Largest total triangle count accepted.
pub const MAX_TRIANGLES: usize = 20_000_000;

/// What an import yields.
#[derive(Debug)]
pub struct Imported {
    pub objects: Vec<Object>,
    /// `KHR_lights_punctual` point lights (intensity in the file's units
    /// times its colour, at the node's world position).
    pub punctual_lights: Vec<PunctualLight>,
    pub warnings: Vec<String>,
    pub triangles: usize,
    /// Axis-aligned bounds of every vertex (world space).
    pub bounds: (DVec3, DVec3),
}

pub(super) fn invalid(path: &Path, reason: impl Into<String>) -> SceneError {
    SceneError::Invalid {
        path: path.to_path_buf(),
        reason: reason.into(),
    }
}

/// Imports `path`, placing it with `placement` (applied after the file's own
/// node transforms); `material` replaces every glTF material if given.
pub fn import(
    path: &Path,
    placement: DMat4,
    material: Option<Material>,
) -> Result<Imported, SceneError> {
    let bytes = read_file(path)?;
    import_bytes(&bytes, path, placement, material)
}

/// [`import`] of a file's contents already in memory (`path` names it in
/// messages; external buffers and images are looked up next to it).
pub fn import_bytes(
    bytes: &[u8],
    path: &Path,
    placement: DMat4,
    material: Option<Material>,
) -> Result<Imported, SceneError> {
    let gltf = validate::parse(bytes, path)?;
    let mut warnings = validate::extensions(&gltf, path)?;
    let base = path.parent().unwrap_or(Path::new("."));
    let buffers = buffers::load(&gltf, path, base)?;
    if gltf.animations().len() > 0 || gltf.skins().len() > 0 {
        warnings.push(format!(
            "{}: animations and skins are ignored",
            path.display()
        ));
    }
    if gltf.cameras().len() > 0 {
        warnings.push(format!(
            "{}: cameras are ignored (the scene's camera is used)",
            path.display()
        ));
    }
    let scene = gltf
        .default_scene()
        .or_else(|| gltf.scenes().next())
        .ok_or_else(|| invalid(path, "has no scene"))?;
    let mut ctx = primitive::Context {
        path,
        base,
        buffers: &buffers,
        root: gltf.document.as_json(),
        material,
        textures: TextureCache::new(),
        materials: HashMap::new(),
        warnings,
        triangles: 0,
        lo: DVec3::splat(f64::INFINITY),
        hi: DVec3::splat(f64::NEG_INFINITY),
    };
    let mut objects = Vec::new();
    let mut punctual_lights = Vec::new();
    let mut stack: Vec<(gltf::Node, DMat4, usize)> =
        scene.nodes().map(|n| (n, placement, 0)).collect();
    let mut visited = vec![false; gltf.nodes().len()];
    while let Some((node, parent, depth)) = stack.pop() {
        if depth > 256 || std::mem::replace(&mut visited[node.index()], true) {
            return Err(invalid(
                path,
                format!(
                    "node {} is reached twice (a cycle or a shared child)",
                    node.index()
                ),
            ));
        }
        let local = DMat4::from_cols_array_2d(&node.transform().matrix().map(|c| c.map(f64::from)));
        let world = parent * local;
        if !world.is_finite() {
            return Err(invalid(
                path,
                format!("node {} has a non-finite transform", node.index()),
            ));
        }
        if let Some(l) = node.light() {
            punctual_lights.push(light::punctual(&l, world, path, &mut ctx.warnings)?);
        }
        if let Some(mesh) = node.mesh() {
            for prim in mesh.primitives() {
                objects.extend(primitive::import(&mesh, &prim, world, &mut ctx)?);
            }
        }
        for child in node.children() {
            stack.push((child, world, depth + 1));
        }
    }
    if ctx.triangles == 0 {
        return Err(invalid(path, "contains no triangles to render"));
    }
    Ok(Imported {
        objects,
        punctual_lights,
        warnings: ctx.warnings,
        triangles: ctx.triangles,
        bounds: (ctx.lo, ctx.hi),
    })
}
