//! Reading and checking untrusted glTF inputs: file size limits, data-URI
//! buffers, accessor bounds and types, and normals for meshes without them.

use super::{MAX_FILE_BYTES, invalid};
use crate::scene::SceneError;
use glam::DVec3;
use std::path::Path;

pub(super) fn read_file(path: &Path) -> Result<Vec<u8>, SceneError> {
    let md = std::fs::metadata(path).map_err(|e| SceneError::Io {
        path: path.to_path_buf(),
        reason: e.to_string(),
    })?;
    if md.len() > MAX_FILE_BYTES {
        return Err(invalid(
            path,
            format!("{} bytes; at most {MAX_FILE_BYTES} are accepted", md.len()),
        ));
    }
    std::fs::read(path).map_err(|e| SceneError::Io {
        path: path.to_path_buf(),
        reason: e.to_string(),
    })
}

pub(super) fn decode_base64(s: &str) -> Option<Vec<u8>> {
    let val = |c: u8| -> Option<u32> {
        Some(match c {
            b'A'..=b'Z' => (c - b'A') as u32,
            b'a'..=b'z' => (c - b'a' + 26) as u32,
            b'0'..=b'9' => (c - b'0' + 52) as u32,
            b'+' | b'-' => 62,
            b'/' | b'_' => 63,
            _ => return None,
        })
    };
    let bytes: Vec<u8> = s
        .bytes()
        .filter(|c| !c.is_ascii_whitespace() && *c != b'=')
        .collect();
    let mut out = Vec::with_capacity(bytes.len() * 3 / 4);
    for chunk in bytes.chunks(4) {
        let mut acc = 0u32;
        for (i, &c) in chunk.iter().enumerate() {
            acc |= val(c)? << (18 - 6 * i);
        }
        let n = match chunk.len() {
            4 => 3,
            3 => 2,
            2 => 1,
            _ => return None,
        };
        for i in 0..n {
            out.push((acc >> (16 - 8 * i)) as u8);
        }
    }
    Some(out)
}

/// Checks that `accessor` has `dims` x `component` (one of `allowed`) and
/// lies inside its (already length-checked) buffer.
pub(super) fn check_accessor(
    path: &Path,
    what: &str,
    accessor: &gltf::Accessor,
    dims: gltf::accessor::Dimensions,
    allowed: &[gltf::accessor::DataType],
    buffers: &[Vec<u8>],
) -> Result<(), SceneError> {
    let idx = accessor.index();
    if accessor.sparse().is_some() {
        return Err(invalid(
            path,
            format!("{what} (accessor {idx}): sparse accessors are not supported"),
        ));
    }
    if accessor.dimensions() != dims || !allowed.contains(&accessor.data_type()) {
        return Err(invalid(
            path,
            format!(
                "{what} (accessor {idx}): {:?} {:?}, the glTF spec requires {dims:?} of {allowed:?}",
                accessor.dimensions(),
                accessor.data_type()
            ),
        ));
    }
    if accessor.count() == 0 {
        return Err(invalid(
            path,
            format!("{what} (accessor {idx}) has count 0"),
        ));
    }
    let view = accessor
        .view()
        .ok_or_else(|| invalid(path, format!("{what} (accessor {idx}) has no buffer view")))?;
    let elem = accessor.size();
    let stride = view.stride().unwrap_or(elem);
    if stride < elem {
        return Err(invalid(
            path,
            format!("{what} (accessor {idx}): stride {stride} below the element size {elem}"),
        ));
    }
    let buf_len = buffers[view.buffer().index()].len() as u64;
    let view_end = view.offset() as u64 + view.length() as u64;
    if view_end > buf_len {
        return Err(invalid(
            path,
            format!(
                "buffer view {} ends at byte {view_end}, past its buffer's {buf_len} bytes",
                view.index()
            ),
        ));
    }
    let need =
        accessor.offset() as u64 + stride as u64 * (accessor.count() as u64 - 1) + elem as u64;
    if need > view.length() as u64 {
        return Err(invalid(
            path,
            format!(
                "{what} (accessor {idx}) is out of range: needs {need} bytes of buffer view {} which has {}",
                view.index(),
                view.length()
            ),
        ));
    }
    Ok(())
}

pub(super) fn percent_decode(s: &str) -> String {
    let b = s.as_bytes();
    let hex = |c: u8| (c as char).to_digit(16).map(|d| d as u8);
    let mut out = Vec::with_capacity(b.len());
    let mut i = 0;
    while i < b.len() {
        if b[i] == b'%'
            && let (Some(h), Some(l)) = (
                b.get(i + 1).and_then(|&c| hex(c)),
                b.get(i + 2).and_then(|&c| hex(c)),
            )
        {
            out.push(h * 16 + l);
            i += 3;
            continue;
        }
        out.push(b[i]);
        i += 1;
    }
    String::from_utf8_lossy(&out).into_owned()
}

/// Area-weighted vertex normals (the face normal's length is twice the area).
pub fn generate_normals(positions: &[[f32; 3]], indices: &[u32]) -> Vec<[f32; 3]> {
    let mut acc = vec![DVec3::ZERO; positions.len()];
    let p = |i: u32| {
        let v = positions[i as usize];
        DVec3::new(v[0] as f64, v[1] as f64, v[2] as f64)
    };
    for t in indices.chunks_exact(3) {
        let n = (p(t[1]) - p(t[0])).cross(p(t[2]) - p(t[0]));
        for &i in t {
            acc[i as usize] += n;
        }
    }
    acc.iter()
        .map(|n| {
            let n = if n.length() > 0.0 {
                n.normalize()
            } else {
                DVec3::Y
            };
            [n.x as f32, n.y as f32, n.z as f32]
        })
        .collect()
}
