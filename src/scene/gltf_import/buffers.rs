//! The second stage of an import: every buffer's bytes (the GLB binary
//! chunk, a base64 data URI or a file next to the document), each at
//! least as long as the document declares.

use super::inputs::{decode_base64, percent_decode, read_file};
use super::invalid;
use crate::scene::SceneError;
use std::path::{Path, PathBuf};

/// The buffers of `gltf`, in index order; `base` is the folder external
/// files are looked up in.
pub(super) fn load(
    gltf: &gltf::Gltf,
    path: &Path,
    base: &Path,
) -> Result<Vec<Vec<u8>>, SceneError> {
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
            gltf::buffer::Source::Uri(uri) => from_uri(uri, buffer.index(), path, base)?,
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
    Ok(buffers)
}

/// A buffer named by a URI: base64 data, or a (percent-encoded) file name.
fn from_uri(uri: &str, index: usize, path: &Path, base: &Path) -> Result<Vec<u8>, SceneError> {
    if let Some(rest) = uri.strip_prefix("data:") {
        let (_, b64) = rest.split_once(";base64,").ok_or_else(|| {
            invalid(
                path,
                format!("buffer {index}: only base64 data URIs are supported"),
            )
        })?;
        return decode_base64(b64)
            .ok_or_else(|| invalid(path, format!("buffer {index}: malformed base64 data URI")));
    }
    let file: PathBuf = base.join(percent_decode(uri));
    read_file(&file).map_err(|e| invalid(path, format!("buffer {index} ({uri}): {e}")))
}
