//! What the environment's cache keys and fingerprints are made of: the
//! source's SHA-256 (with its resample route), each kind's file key, the
//! cube's content id, and the flat arrays the cache stores.

use super::cubemap::Cubemap;
use super::{EnvError, EnvSource, source_paths};
use sha2::{Digest, Sha256};

fn hex(bytes: &[u8]) -> String {
    bytes.iter().map(|b| format!("{b:02x}")).collect()
}

/// The hash of an equirect's cube gathered on the GPU
/// (`crate::env::resample`) rather than resampled flux-exactly: its own,
/// so that the two cubes and what is derived from them never share a
/// cache file.
pub(super) fn gathered_hash(hash: &str) -> String {
    hex(&Sha256::new()
        .chain_update(hash.as_bytes())
        .chain_update(b"gathered-1")
        .finalize())
}

/// Reads the source file(s); returns their bytes and the combined SHA-256
/// (a sky's: that of its parameters' [`sky::Sky::key`]).
pub(super) fn read_source(source: &EnvSource) -> Result<(Vec<Vec<u8>>, String), EnvError> {
    let mut hasher = Sha256::new();
    if let EnvSource::Sky(sky) = source {
        hasher.update(sky.key().as_bytes());
    }
    let mut all = Vec::new();
    for p in source_paths(source) {
        let bytes = std::fs::read(p).map_err(|e| {
            EnvError::from(crate::image_io::ImageError::Io {
                path: p.to_path_buf(),
                reason: e.to_string(),
            })
        })?;
        hasher.update(Sha256::digest(&bytes));
        all.push(bytes);
    }
    Ok((all, hex(&hasher.finalize())))
}

pub(super) fn env_key(hash: &str, m: usize) -> String {
    format!("env-{}-m{m}", hash.get(..32).unwrap_or("mem"))
}

pub(super) fn irradiance_key(hash: &str, m: usize, r: usize) -> String {
    format!("irr-{}-m{m}-r{r}", hash.get(..32).unwrap_or("mem"))
}

/// FNV-1a over a cube's size and the bits of its texels.
pub(super) fn content_id(cube: &Cubemap) -> u64 {
    let start = (0xcbf2_9ce4_8422_2325u64 ^ cube.size as u64).wrapping_mul(0x0000_0100_0000_01b3);
    cube.texels.iter().flatten().fold(start, |h, v| {
        (h ^ v.to_bits()).wrapping_mul(0x0000_0100_0000_01b3)
    })
}

pub(super) fn flatten(v: &[[f64; 3]]) -> Vec<f64> {
    v.iter().flatten().copied().collect()
}

pub(super) fn unflatten(v: &[f64]) -> Vec<[f64; 3]> {
    v.chunks_exact(3).map(|c| [c[0], c[1], c[2]]).collect()
}
