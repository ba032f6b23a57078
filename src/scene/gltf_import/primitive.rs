//! One triangle primitive as an object: its accessors checked, positions,
//! indices, UVs and normals read (normals generated when missing), its
//! material imported once per glTF material, tangents where a normal map
//! needs them (the file's or MikkTSpace's), and every vertex placed in
//! world space.

use super::generate_normals;
use super::inputs::check_accessor;
use super::materials::{MaterialInputs, TextureCache, generate_tangents, import_material};
use super::{MAX_TRIANGLES, invalid};
use crate::scene::{Material, Mesh, Object, SceneError};
use glam::{DMat3, DMat4, DVec3};
use gltf::accessor::{DataType, Dimensions};
use std::collections::HashMap;
use std::path::Path;

/// What every primitive of one import shares, and what it accumulates.
pub(super) struct Context<'a> {
    pub path: &'a Path,
    /// The folder external images are looked up in.
    pub base: &'a Path,
    pub buffers: &'a [Vec<u8>],
    pub root: &'a gltf::json::Root,
    /// Replaces every glTF material, if given.
    pub material: Option<Material>,
    pub textures: TextureCache,
    /// Materials imported so far, by glTF index (so their warnings are given once).
    pub materials: HashMap<Option<usize>, Material>,
    pub warnings: Vec<String>,
    pub triangles: usize,
    /// World-space bounds of every vertex so far.
    pub lo: DVec3,
    pub hi: DVec3,
}

/// The output vertices' source vertices, the indices, and the tangents.
type TangentFrame = (Vec<u32>, Vec<u32>, Vec<[f32; 4]>);

/// A primitive's vertex attributes in the file's space, trimmed to whole triangles.
struct Geometry {
    positions: Vec<[f32; 3]>,
    indices: Vec<u32>,
    uvs: Vec<[f32; 2]>,
    normals: Vec<[f32; 3]>,
}

/// The object of `prim` (of `mesh`) placed by `world`; `None` (with a
/// warning) for a primitive that is not triangles or has none.
pub(super) fn import(
    mesh: &gltf::Mesh,
    prim: &gltf::Primitive,
    world: DMat4,
    ctx: &mut Context,
) -> Result<Option<Object>, SceneError> {
    let what = format!("mesh {} primitive {}", mesh.index(), prim.index());
    if prim.mode() != gltf::mesh::Mode::Triangles {
        ctx.warnings.push(format!(
            "{}: {what} has mode {:?}; skipped (triangles only)",
            ctx.path.display(),
            prim.mode()
        ));
        return Ok(None);
    }
    let Some(geometry) = read_geometry(prim, &what, ctx)? else {
        return Ok(None);
    };
    let material = material(prim, ctx)?;
    let (source, indices, tangents) = tangent_frame(prim, &what, &geometry, &material, ctx)?;
    let vertices = world_vertices(&geometry, &source, world, ctx);
    Ok(Some(Object {
        name: format!("{} {what}", ctx.path.display()),
        mesh: Mesh {
            vertices,
            indices,
            tangents: world_tangents(&tangents, world),
        },
        material,
    }))
}

/// Checks `accessor` (named `what`) against the types the spec allows.
fn check(
    ctx: &Context,
    what: &str,
    accessor: &gltf::Accessor,
    dims: Dimensions,
    types: &[DataType],
) -> Result<(), SceneError> {
    check_accessor(ctx.path, what, accessor, dims, types, ctx.buffers)
}

/// Positions (finite), indices (in range, whole triangles), UV set 0 and
/// normals of `prim`; `None` (with a warning) if it has no triangle.
fn read_geometry(
    prim: &gltf::Primitive,
    what: &str,
    ctx: &mut Context,
) -> Result<Option<Geometry>, SceneError> {
    let path = ctx.path;
    let pos_acc = prim
        .get(&gltf::Semantic::Positions)
        .ok_or_else(|| invalid(path, format!("{what} has no POSITION")))?;
    check(
        ctx,
        &format!("{what} POSITION"),
        &pos_acc,
        Dimensions::Vec3,
        &[DataType::F32],
    )?;
    let normal_acc = prim.get(&gltf::Semantic::Normals);
    if let Some(a) = &normal_acc {
        check(
            ctx,
            &format!("{what} NORMAL"),
            a,
            Dimensions::Vec3,
            &[DataType::F32],
        )?;
    }
    if let Some(a) = prim.indices() {
        let types = [DataType::U8, DataType::U16, DataType::U32];
        check(
            ctx,
            &format!("{what} indices"),
            &a,
            Dimensions::Scalar,
            &types,
        )?;
    }
    let buffers = ctx.buffers;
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
    let Some(indices) = read_indices(&reader, positions.len(), what, ctx)? else {
        return Ok(None);
    };
    let uv_acc = prim.get(&gltf::Semantic::TexCoords(0));
    if let Some(a) = &uv_acc {
        let types = [DataType::F32, DataType::U8, DataType::U16];
        check(
            ctx,
            &format!("{what} TEXCOORD_0"),
            a,
            Dimensions::Vec2,
            &types,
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
            ctx.warnings.push(format!(
                "{}: {what} has no normals; generated (area-weighted)",
                path.display()
            ));
            generate_normals(&positions, &indices)
        }
    };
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
    Ok(Some(Geometry {
        positions,
        indices,
        uvs,
        normals,
    }))
}

/// The primitive's indices (its vertices in order if it has none), in
/// range and trimmed to whole triangles, counted against [`MAX_TRIANGLES`];
/// `None` (with a warning) if there is no triangle.
fn read_indices<'a, 's, F>(
    reader: &gltf::mesh::Reader<'a, 's, F>,
    vertex_count: usize,
    what: &str,
    ctx: &mut Context,
) -> Result<Option<Vec<u32>>, SceneError>
where
    F: Clone + Fn(gltf::Buffer<'a>) -> Option<&'s [u8]>,
{
    let path = ctx.path;
    let mut indices: Vec<u32> = match reader.read_indices() {
        Some(it) => it.into_u32().collect(),
        None => (0..vertex_count as u32).collect(),
    };
    if let Some(&bad) = indices.iter().find(|&&i| i as usize >= vertex_count) {
        return Err(invalid(
            path,
            format!("{what}: index {bad} is out of range ({vertex_count} vertices)"),
        ));
    }
    let tri_count = indices.len() / 3;
    if !indices.len().is_multiple_of(3) {
        ctx.warnings.push(format!(
            "{}: {what}: {} indices is not a multiple of 3; the last {} ignored",
            path.display(),
            indices.len(),
            indices.len() % 3
        ));
    }
    if tri_count == 0 {
        ctx.warnings.push(format!(
            "{}: {what} has no triangles; skipped",
            path.display()
        ));
        return Ok(None);
    }
    ctx.triangles += tri_count;
    if ctx.triangles > MAX_TRIANGLES {
        return Err(invalid(
            path,
            format!("more than {MAX_TRIANGLES} triangles"),
        ));
    }
    indices.truncate(tri_count * 3);
    Ok(Some(indices))
}

/// The primitive's material: the override, or its glTF material (imported
/// once per glTF material, so its warnings are given once).
fn material(prim: &gltf::Primitive, ctx: &mut Context) -> Result<Material, SceneError> {
    if let Some(m) = &ctx.material {
        return Ok(m.clone());
    }
    let gm = prim.material();
    if let Some(m) = ctx.materials.get(&gm.index()) {
        return Ok(m.clone());
    }
    let index = gm.index();
    let mut inputs = MaterialInputs {
        path: ctx.path,
        base: ctx.base,
        buffers: ctx.buffers,
        root: ctx.root,
        cache: &mut ctx.textures,
        warnings: &mut ctx.warnings,
    };
    let m = import_material(gm, &mut inputs)?;
    ctx.materials.insert(index, m.clone());
    Ok(m)
}

/// The vertex order (source vertex of each output vertex), indices and
/// tangents (in the file's space): tangents only where a normal map needs
/// them, the file's or MikkTSpace's (which may split vertices).
fn tangent_frame(
    prim: &gltf::Primitive,
    what: &str,
    g: &Geometry,
    material: &Material,
    ctx: &mut Context,
) -> Result<TangentFrame, SceneError> {
    let n = g.positions.len();
    let identity = || (0..n as u32).collect::<Vec<u32>>();
    if material.normal_texture.is_none() {
        return Ok((identity(), g.indices.clone(), Vec::new()));
    }
    let tangent_acc = prim.get(&gltf::Semantic::Tangents);
    if let Some(a) = &tangent_acc {
        check(
            ctx,
            &format!("{what} TANGENT"),
            a,
            Dimensions::Vec4,
            &[DataType::F32],
        )?;
    }
    let buffers = ctx.buffers;
    let reader = prim.reader(|b| buffers.get(b.index()).map(|v| v.as_slice()));
    if let (Some(_), Some(it)) = (&tangent_acc, reader.read_tangents()) {
        let t: Vec<[f32; 4]> = it.collect();
        if t.len() != n || t.iter().flatten().any(|x| !x.is_finite()) {
            return Err(invalid(
                ctx.path,
                format!("{what}: TANGENT must have one finite vec4 per vertex"),
            ));
        }
        return Ok((identity(), g.indices.clone(), t));
    }
    Ok(
        match generate_tangents(&g.positions, &g.normals, &g.uvs, &g.indices) {
            Some(frame) => frame,
            None => {
                ctx.warnings.push(format!(
                    "{}: {what}: MikkTSpace found no tangent frame (degenerate UVs); its normal map is ignored",
                    ctx.path.display()
                ));
                (identity(), g.indices.clone(), vec![[0.0; 4]; n])
            }
        },
    )
}

/// Tangents follow the model matrix; a mirroring transform flips the
/// bitangent `n x t`, so the handedness flips too.
fn world_tangents(tangents: &[[f32; 4]], world: DMat4) -> Vec<[f32; 4]> {
    let linear = DMat3::from_mat4(world);
    let handedness = linear.determinant().signum();
    tangents
        .iter()
        .map(|t| {
            let wt =
                (linear * DVec3::new(t[0] as f64, t[1] as f64, t[2] as f64)).normalize_or_zero();
            [
                wt.x as f32,
                wt.y as f32,
                wt.z as f32,
                t[3] * handedness as f32,
            ]
        })
        .collect()
}

/// The output vertices (position, normal, UV) in world space, in `source`
/// order; the bounds grow to hold them.
fn world_vertices(g: &Geometry, source: &[u32], world: DMat4, ctx: &mut Context) -> Vec<[f32; 8]> {
    let normal_matrix = DMat3::from_mat4(world).inverse().transpose();
    let mut vertices = Vec::with_capacity(source.len());
    for &i in source {
        let i = i as usize;
        let (p, n, uv) = (g.positions[i], g.normals[i], g.uvs[i]);
        let wp = world.transform_point3(DVec3::new(p[0] as f64, p[1] as f64, p[2] as f64));
        let mut wn = normal_matrix * DVec3::new(n[0] as f64, n[1] as f64, n[2] as f64);
        wn = if wn.length() > 0.0 && wn.is_finite() {
            wn.normalize()
        } else {
            DVec3::Y
        };
        ctx.lo = ctx.lo.min(wp);
        ctx.hi = ctx.hi.max(wp);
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
    vertices
}
