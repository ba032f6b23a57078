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

mod inputs;
pub mod materials;
mod textures;

pub use inputs::generate_normals;
use inputs::{check_accessor, decode_base64, percent_decode, read_file};
pub use materials::generate_tangents;
use materials::{MaterialInputs, TextureCache, import_material};

use super::{Material, Mesh, Object, Punctual, PunctualLight, SceneError};
use glam::{DMat3, DMat4, DVec3};
use std::collections::HashMap;
use std::path::{Path, PathBuf};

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
    let is_glb_name = path
        .extension()
        .and_then(|e| e.to_str())
        .is_some_and(|e| e.eq_ignore_ascii_case("glb"));
    if is_glb_name && !bytes.starts_with(b"glTF") {
        return Err(invalid(
            path,
            "not a GLB file (its first bytes are not the magic \"glTF\")",
        ));
    }
    // gltf 1.4.1 computes `header.length - 12` unchecked (found by fuzzing:
    // an overflow panic with debug assertions, a wrapped length without).
    if bytes.starts_with(b"glTF") {
        let declared = bytes
            .get(8..12)
            .map(|b| u32::from_le_bytes([b[0], b[1], b[2], b[3]]));
        match declared {
            None => {
                return Err(invalid(
                    path,
                    "truncated or corrupt GLB (shorter than its 12-byte header)",
                ));
            }
            Some(n) if (n as usize) < 20 || n as usize > bytes.len() => {
                return Err(invalid(
                    path,
                    format!(
                        "truncated or corrupt GLB (header says {n} bytes, the file has {})",
                        bytes.len()
                    ),
                ));
            }
            _ => {}
        }
    }
    let corrupt = |e: gltf::Error| {
        let e = e.to_string().replace('\n', " ");
        if bytes.starts_with(b"glTF") {
            invalid(path, format!("truncated or corrupt GLB ({e})"))
        } else {
            invalid(path, format!("not a valid glTF 2.0 file: {e}"))
        }
    };
    let unvalidated = gltf::Gltf::from_slice_without_validation(bytes).map_err(corrupt)?;
    // gltf-json 1.4.1's validation indexes the POSITION accessor before
    // checking it exists (found by fuzzing: an index-out-of-bounds panic in
    // release builds too), so check every primitive's accessor indices first.
    {
        let root = unvalidated.document.as_json();
        let n = root.accessors.len();
        for (mi, mesh) in root.meshes.iter().enumerate() {
            for (pi, prim) in mesh.primitives.iter().enumerate() {
                let bad = prim
                    .attributes
                    .values()
                    .map(|a| a.value())
                    .chain(prim.indices.as_ref().map(|a| a.value()))
                    .find(|&a| a >= n);
                if let Some(a) = bad {
                    return Err(invalid(
                        path,
                        format!(
                            "mesh {mi} primitive {pi} refers to accessor {a}, but the file has {n}"
                        ),
                    ));
                }
            }
        }
    }
    let gltf = gltf::Gltf {
        document: gltf::Document::from_json(unvalidated.document.into_json()).map_err(corrupt)?,
        blob: unvalidated.blob,
    };
    let mut warnings = Vec::new();
    if let Some(ext) = gltf
        .extensions_required()
        .find(|e| !SUPPORTED_EXTENSIONS.contains(e))
    {
        return Err(invalid(
            path,
            format!("requires the extension {ext}, which is not supported"),
        ));
    }
    for ext in gltf.extensions_used() {
        if SUPPORTED_EXTENSIONS.contains(&ext) {
            continue;
        }
        warnings.push(format!("{}: extension {ext} is ignored", path.display()));
    }
    let base = path.parent().unwrap_or(Path::new("."));
    let mut buffers: Vec<Vec<u8>> = Vec::new();
    for buffer in gltf.buffers() {
        let data = match buffer.source() {
            gltf::buffer::Source::Bin => gltf.blob.clone().ok_or_else(|| {
                invalid(
                    path,
                    format!(
                        "buffer {} refers to the GLB binary chunk, which is missing",
                        buffer.index()
                    ),
                )
            })?,
            gltf::buffer::Source::Uri(uri) => {
                if let Some(rest) = uri.strip_prefix("data:") {
                    let (_, b64) = rest.split_once(";base64,").ok_or_else(|| {
                        invalid(
                            path,
                            format!(
                                "buffer {}: only base64 data URIs are supported",
                                buffer.index()
                            ),
                        )
                    })?;
                    decode_base64(b64).ok_or_else(|| {
                        invalid(
                            path,
                            format!("buffer {}: malformed base64 data URI", buffer.index()),
                        )
                    })?
                } else {
                    let file: PathBuf = base.join(percent_decode(uri));
                    read_file(&file).map_err(|e| {
                        invalid(path, format!("buffer {} ({uri}): {e}", buffer.index()))
                    })?
                }
            }
        };
        if (data.len() as u64) < buffer.length() as u64 {
            return Err(invalid(
                path,
                format!(
                    "buffer {} has {} bytes, the file declares {}",
                    buffer.index(),
                    data.len(),
                    buffer.length()
                ),
            ));
        }
        buffers.push(data);
    }
    let mut textures = TextureCache::new();
    let mut materials: HashMap<Option<usize>, Material> = HashMap::new();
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
    let mut objects = Vec::new();
    let mut triangles = 0usize;
    let mut stack: Vec<(gltf::Node, DMat4, usize)> =
        scene.nodes().map(|n| (n, placement, 0)).collect();
    let mut visited = vec![false; gltf.nodes().len()];
    let mut lo = DVec3::splat(f64::INFINITY);
    let mut hi = DVec3::splat(f64::NEG_INFINITY);
    let mut punctual_lights = Vec::new();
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
        if let Some(light) = node.light() {
            use gltf::khr_lights_punctual::Kind;
            let c = light.color();
            let i = light.intensity() as f64;
            let intensity = [c[0] as f64 * i, c[1] as f64 * i, c[2] as f64 * i];
            if !intensity.iter().all(|x| x.is_finite() && *x >= 0.0) {
                return Err(invalid(
                    path,
                    format!("light {}: intensity must be finite and >= 0", light.index()),
                ));
            }
            if light.range().is_some() {
                warnings.push(format!(
                    "{}: light {}: range is ignored (inverse-square falloff everywhere)",
                    path.display(),
                    light.index()
                ));
            }
            // Spot and directional lights shine along the node's -Z.
            let axis = world.transform_vector3(-DVec3::Z);
            let direction = axis.normalize_or_zero();
            if !(direction.length() > 0.5) && !matches!(light.kind(), Kind::Point) {
                return Err(invalid(
                    path,
                    format!(
                        "light {}: its node's transform has no direction",
                        light.index()
                    ),
                ));
            }
            let kind = match light.kind() {
                Kind::Point => Punctual::Point,
                Kind::Directional => Punctual::Directional { direction },
                Kind::Spot {
                    inner_cone_angle,
                    outer_cone_angle,
                } => {
                    let (inner, outer) = (inner_cone_angle as f64, outer_cone_angle as f64);
                    // The glTF constraint: 0 <= inner < outer <= pi/2.
                    if !(0.0 <= inner
                        && inner < outer
                        && outer <= std::f64::consts::FRAC_PI_2 + 1e-6)
                    {
                        return Err(invalid(
                            path,
                            format!(
                                "light {}: spot cone angles must satisfy 0 <= inner < outer <= pi/2, got {inner} and {outer}",
                                light.index()
                            ),
                        ));
                    }
                    Punctual::Spot {
                        direction,
                        inner_cone: inner,
                        outer_cone: outer.min(std::f64::consts::FRAC_PI_2),
                    }
                }
            };
            punctual_lights.push(PunctualLight {
                position: world.transform_point3(DVec3::ZERO),
                intensity,
                kind,
            });
        }
        if let Some(mesh) = node.mesh() {
            for prim in mesh.primitives() {
                let what = format!("mesh {} primitive {}", mesh.index(), prim.index());
                if prim.mode() != gltf::mesh::Mode::Triangles {
                    warnings.push(format!(
                        "{}: {what} has mode {:?}; skipped (triangles only)",
                        path.display(),
                        prim.mode()
                    ));
                    continue;
                }
                let pos_acc = prim
                    .get(&gltf::Semantic::Positions)
                    .ok_or_else(|| invalid(path, format!("{what} has no POSITION")))?;
                use gltf::accessor::{DataType, Dimensions};
                check_accessor(
                    path,
                    &format!("{what} POSITION"),
                    &pos_acc,
                    Dimensions::Vec3,
                    &[DataType::F32],
                    &buffers,
                )?;
                let normal_acc = prim.get(&gltf::Semantic::Normals);
                if let Some(a) = &normal_acc {
                    check_accessor(
                        path,
                        &format!("{what} NORMAL"),
                        a,
                        Dimensions::Vec3,
                        &[DataType::F32],
                        &buffers,
                    )?;
                }
                if let Some(a) = prim.indices() {
                    check_accessor(
                        path,
                        &format!("{what} indices"),
                        &a,
                        Dimensions::Scalar,
                        &[DataType::U8, DataType::U16, DataType::U32],
                        &buffers,
                    )?;
                }
                let reader = prim.reader(|b| buffers.get(b.index()).map(|v| v.as_slice()));
                let positions: Vec<[f32; 3]> = reader
                    .read_positions()
                    .ok_or_else(|| invalid(path, format!("{what}: POSITION unreadable")))?
                    .collect();
                if let Some(bad) = positions
                    .iter()
                    .position(|p| !p.iter().all(|x| x.is_finite()))
                {
                    return Err(invalid(
                        path,
                        format!("{what}: position {bad} is NaN or infinite"),
                    ));
                }
                let indices: Vec<u32> = match reader.read_indices() {
                    Some(it) => it.into_u32().collect(),
                    None => (0..positions.len() as u32).collect(),
                };
                if let Some(&bad) = indices.iter().find(|&&i| i as usize >= positions.len()) {
                    return Err(invalid(
                        path,
                        format!(
                            "{what}: index {bad} is out of range ({} vertices)",
                            positions.len()
                        ),
                    ));
                }
                let tri_count = indices.len() / 3;
                if !indices.len().is_multiple_of(3) {
                    warnings.push(format!(
                        "{}: {what}: {} indices is not a multiple of 3; the last {} ignored",
                        path.display(),
                        indices.len(),
                        indices.len() % 3
                    ));
                }
                if tri_count == 0 {
                    warnings.push(format!(
                        "{}: {what} has no triangles; skipped",
                        path.display()
                    ));
                    continue;
                }
                triangles += tri_count;
                if triangles > MAX_TRIANGLES {
                    return Err(invalid(
                        path,
                        format!("more than {MAX_TRIANGLES} triangles"),
                    ));
                }
                let indices = &indices[..tri_count * 3];
                let uv_acc = prim.get(&gltf::Semantic::TexCoords(0));
                if let Some(a) = &uv_acc {
                    check_accessor(
                        path,
                        &format!("{what} TEXCOORD_0"),
                        a,
                        Dimensions::Vec2,
                        &[DataType::F32, DataType::U8, DataType::U16],
                        &buffers,
                    )?;
                }
                let uvs: Vec<[f32; 2]> = match (&uv_acc, reader.read_tex_coords(0)) {
                    (Some(_), Some(it)) => it.into_f32().collect(),
                    _ => vec![[0.0; 2]; positions.len()],
                };
                if uvs.len() != positions.len() || uvs.iter().flatten().any(|x| !x.is_finite()) {
                    return Err(invalid(
                        path,
                        format!("{what}: TEXCOORD_0 must have one finite pair per vertex"),
                    ));
                }
                let normals: Vec<[f32; 3]> = match (&normal_acc, reader.read_normals()) {
                    (Some(_), Some(it)) => it.collect(),
                    _ => {
                        warnings.push(format!(
                            "{}: {what} has no normals; generated (area-weighted)",
                            path.display()
                        ));
                        generate_normals(&positions, indices)
                    }
                };
                let normal_matrix = DMat3::from_mat4(world).inverse().transpose();
                if normals.len() != positions.len() {
                    return Err(invalid(
                        path,
                        format!(
                            "{what}: NORMAL has {} entries for {} positions",
                            normals.len(),
                            positions.len()
                        ),
                    ));
                }
                // The material (imported once per glTF material, so its
                // warnings are given once).
                let m = match &material {
                    Some(m) => m.clone(),
                    None => {
                        let gm = prim.material();
                        match materials.get(&gm.index()) {
                            Some(m) => m.clone(),
                            None => {
                                let mut inputs = MaterialInputs {
                                    path,
                                    base,
                                    buffers: &buffers,
                                    root: gltf.document.as_json(),
                                    cache: &mut textures,
                                    warnings: &mut warnings,
                                };
                                let m = import_material(gm, &mut inputs)?;
                                materials.insert(prim.material().index(), m.clone());
                                m
                            }
                        }
                    }
                };
                // Tangents, where a normal map needs them: the file's, or
                // MikkTSpace's (which may split vertices).
                let (source, indices, tangents) = if m.normal_texture.is_some() {
                    let tangent_acc = prim.get(&gltf::Semantic::Tangents);
                    if let Some(a) = &tangent_acc {
                        check_accessor(
                            path,
                            &format!("{what} TANGENT"),
                            a,
                            Dimensions::Vec4,
                            &[DataType::F32],
                            &buffers,
                        )?;
                    }
                    match (&tangent_acc, reader.read_tangents()) {
                        (Some(_), Some(it)) => {
                            let t: Vec<[f32; 4]> = it.collect();
                            if t.len() != positions.len()
                                || t.iter().flatten().any(|x| !x.is_finite())
                            {
                                return Err(invalid(
                                    path,
                                    format!("{what}: TANGENT must have one finite vec4 per vertex"),
                                ));
                            }
                            ((0..positions.len() as u32).collect(), indices.to_vec(), t)
                        }
                        _ => match generate_tangents(&positions, &normals, &uvs, indices) {
                            Some(g) => g,
                            None => {
                                warnings.push(format!(
                                    "{}: {what}: MikkTSpace found no tangent frame (degenerate UVs); its normal map is ignored",
                                    path.display()
                                ));
                                (
                                    (0..positions.len() as u32).collect(),
                                    indices.to_vec(),
                                    vec![[0.0; 4]; positions.len()],
                                )
                            }
                        },
                    }
                } else {
                    (
                        (0..positions.len() as u32).collect::<Vec<u32>>(),
                        indices.to_vec(),
                        Vec::new(),
                    )
                };
                // Tangents follow the model matrix; a mirroring transform
                // flips the bitangent n x t, so the handedness flips too.
                let linear = DMat3::from_mat4(world);
                let handedness = linear.determinant().signum();
                let tangents: Vec<[f32; 4]> = tangents
                    .iter()
                    .map(|t| {
                        let wt = (linear * DVec3::new(t[0] as f64, t[1] as f64, t[2] as f64))
                            .normalize_or_zero();
                        [
                            wt.x as f32,
                            wt.y as f32,
                            wt.z as f32,
                            t[3] * handedness as f32,
                        ]
                    })
                    .collect();
                let mut vertices = Vec::with_capacity(source.len());
                for &i in &source {
                    let (p, n, uv) = (positions[i as usize], normals[i as usize], uvs[i as usize]);
                    let wp =
                        world.transform_point3(DVec3::new(p[0] as f64, p[1] as f64, p[2] as f64));
                    let mut wn = normal_matrix * DVec3::new(n[0] as f64, n[1] as f64, n[2] as f64);
                    wn = if wn.length() > 0.0 && wn.is_finite() {
                        wn.normalize()
                    } else {
                        DVec3::Y
                    };
                    lo = lo.min(wp);
                    hi = hi.max(wp);
                    vertices.push([
                        wp.x as f32,
                        wp.y as f32,
                        wp.z as f32,
                        wn.x as f32,
                        wn.y as f32,
                        wn.z as f32,
                        uv[0],
                        uv[1],
                    ]);
                }
                objects.push(Object {
                    name: format!("{} {what}", path.display()),
                    mesh: Mesh {
                        vertices,
                        indices,
                        tangents,
                    },
                    material: m,
                });
            }
        }
        for child in node.children() {
            stack.push((child, world, depth + 1));
        }
    }
    if triangles == 0 {
        return Err(invalid(path, "contains no triangles to render"));
    }
    Ok(Imported {
        objects,
        punctual_lights,
        warnings,
        triangles,
        bounds: (lo, hi),
    })
}
