//! The first stage of an import: the bytes are a GLB or glTF document the
//! `gltf` crate can read without panicking (two of its checks run here
//! first, found by fuzzing), and every required extension is supported.

use super::{SUPPORTED_EXTENSIONS, invalid};
use crate::scene::SceneError;
use std::path::Path;

/// The document in `bytes`, validated.
pub(super) fn parse(bytes: &[u8], path: &Path) -> Result<gltf::Gltf, SceneError> {
    check_glb_header(bytes, path)?;
    let corrupt = |e: gltf::Error| {
        let e = e.to_string().replace('\n', " ");
        if bytes.starts_with(b"glTF") {
            invalid(path, format!("truncated or corrupt GLB ({e})"))
        } else {
            invalid(path, format!("not a valid glTF 2.0 file: {e}"))
        }
    };
    let unvalidated = gltf::Gltf::from_slice_without_validation(bytes).map_err(corrupt)?;
    check_accessor_indices(unvalidated.document.as_json(), path)?;
    Ok(gltf::Gltf {
        document: gltf::Document::from_json(unvalidated.document.into_json()).map_err(corrupt)?,
        blob: unvalidated.blob,
    })
}

/// A `.glb` name has the GLB magic, and a GLB's declared length fits the
/// file: gltf 1.4.1 computes `header.length - 12` unchecked (found by
/// fuzzing: an overflow panic with debug assertions, a wrapped length without).
fn check_glb_header(bytes: &[u8], path: &Path) -> Result<(), SceneError> {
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
    if !bytes.starts_with(b"glTF") {
        return Ok(());
    }
    let declared = bytes
        .get(8..12)
        .map(|b| u32::from_le_bytes([b[0], b[1], b[2], b[3]]));
    match declared {
        None => Err(invalid(
            path,
            "truncated or corrupt GLB (shorter than its 12-byte header)",
        )),
        Some(n) if (n as usize) < 20 || n as usize > bytes.len() => Err(invalid(
            path,
            format!(
                "truncated or corrupt GLB (header says {n} bytes, the file has {})",
                bytes.len()
            ),
        )),
        _ => Ok(()),
    }
}

/// gltf-json 1.4.1's validation indexes the POSITION accessor before
/// checking it exists (found by fuzzing: an index-out-of-bounds panic in
/// release builds too), so every primitive's accessor indices are checked first.
fn check_accessor_indices(root: &gltf::json::Root, path: &Path) -> Result<(), SceneError> {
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
    Ok(())
}

/// Refuses an unsupported required extension; the warnings for the used
/// ones that are ignored.
pub(super) fn extensions(gltf: &gltf::Gltf, path: &Path) -> Result<Vec<String>, SceneError> {
    if let Some(ext) = gltf
        .extensions_required()
        .find(|e| !SUPPORTED_EXTENSIONS.contains(e))
    {
        return Err(invalid(
            path,
            format!("requires the extension {ext}, which is not supported"),
        ));
    }
    Ok(gltf
        .extensions_used()
        .filter(|ext| !SUPPORTED_EXTENSIONS.contains(ext))
        .map(|ext| format!("{}: extension {ext} is ignored", path.display()))
        .collect())
}
