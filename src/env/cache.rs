//! The precompute cache: named f64 arrays in one file per key, in
//! `$CLOSEDLIGHT_CACHE_DIR`, else `$XDG_CACHE_HOME/closedlight`, else
//! `$HOME/.cache/closedlight`. Keys hold the source file's SHA-256, the
//! parameters and [`FORMAT_VERSION`], so a changed file, parameter or
//! algorithm never reads stale data. A file that does not parse is ignored
//! (and rewritten).
//!
//! Format: `CLCACHE\0`, `u32` version, `u32` array count, then per array a
//! `u32` name length, the UTF-8 name, a `u64` length and the `f64` values,
//! all little-endian. Written to a temporary name and renamed into place.

use std::io;
use std::path::PathBuf;

/// Bumped whenever what is cached, or how it is computed, changes (2: the
/// flux-exact equirect resampling, docs/math.md section 7; 3: the measured
/// budgets of docs/math.md section 5.5; 4 and 5: the glossy prefilter's
/// Gauss rules, section 14.2).
pub const FORMAT_VERSION: u32 = 5;
const MAGIC: &[u8; 8] = b"CLCACHE\0";

#[derive(Clone, Debug)]
pub struct Cache {
    pub dir: PathBuf,
}

/// Named arrays read from or written to the cache.
pub type Arrays = Vec<(String, Vec<f64>)>;

impl Cache {
    /// The cache directory from the environment, if any can be named.
    pub fn from_env() -> Option<Cache> {
        let var = |k: &str| {
            std::env::var_os(k)
                .filter(|v| !v.is_empty())
                .map(PathBuf::from)
        };
        let dir = var("CLOSEDLIGHT_CACHE_DIR")
            .or_else(|| var("XDG_CACHE_HOME").map(|d| d.join("closedlight")))
            .or_else(|| var("HOME").map(|d| d.join(".cache").join("closedlight")))?;
        Some(Cache { dir })
    }

    pub fn path(&self, key: &str) -> PathBuf {
        self.dir.join(format!("{key}.bin"))
    }

    /// The arrays stored under `key`, or `None` if absent or unreadable.
    pub fn load(&self, key: &str) -> Option<Arrays> {
        let bytes = std::fs::read(self.path(key)).ok()?;
        parse(&bytes)
    }

    /// Stores `arrays` under `key`; returns the file written.
    pub fn store(&self, key: &str, arrays: &[(&str, &[f64])]) -> io::Result<PathBuf> {
        std::fs::create_dir_all(&self.dir)?;
        let mut out = Vec::new();
        out.extend_from_slice(MAGIC);
        out.extend_from_slice(&FORMAT_VERSION.to_le_bytes());
        out.extend_from_slice(&(arrays.len() as u32).to_le_bytes());
        for (name, data) in arrays {
            out.extend_from_slice(&(name.len() as u32).to_le_bytes());
            out.extend_from_slice(name.as_bytes());
            out.extend_from_slice(&(data.len() as u64).to_le_bytes());
            for x in *data {
                out.extend_from_slice(&x.to_le_bytes());
            }
        }
        let path = self.path(key);
        let tmp = self.dir.join(format!("{key}.tmp{}", std::process::id()));
        std::fs::write(&tmp, &out)?;
        std::fs::rename(&tmp, &path)?;
        Ok(path)
    }
}

fn parse(bytes: &[u8]) -> Option<Arrays> {
    let mut r = Reader { bytes, pos: 0 };
    if r.take(8)? != MAGIC || r.u32()? != FORMAT_VERSION {
        return None;
    }
    let n = r.u32()? as usize;
    let mut out = Vec::with_capacity(n.min(64));
    for _ in 0..n {
        let len = r.u32()? as usize;
        let name = String::from_utf8(r.take(len)?.to_vec()).ok()?;
        let count = usize::try_from(r.u64()?).ok()?;
        let raw = r.take(count.checked_mul(8)?)?;
        let data = raw
            .chunks_exact(8)
            .map(|c| f64::from_le_bytes(c.try_into().unwrap()))
            .collect();
        out.push((name, data));
    }
    (r.pos == bytes.len()).then_some(out)
}

struct Reader<'a> {
    bytes: &'a [u8],
    pos: usize,
}

impl<'a> Reader<'a> {
    fn take(&mut self, n: usize) -> Option<&'a [u8]> {
        let end = self.pos.checked_add(n)?;
        let s = self.bytes.get(self.pos..end)?;
        self.pos = end;
        Some(s)
    }
    fn u32(&mut self) -> Option<u32> {
        Some(u32::from_le_bytes(self.take(4)?.try_into().ok()?))
    }
    fn u64(&mut self) -> Option<u64> {
        Some(u64::from_le_bytes(self.take(8)?.try_into().ok()?))
    }
}

/// Looks up `name` in loaded arrays, checking its length.
pub fn get<'a>(arrays: &'a Arrays, name: &str, len: usize) -> Option<&'a [f64]> {
    arrays
        .iter()
        .find(|(n, d)| n == name && d.len() == len)
        .map(|(_, d)| d.as_slice())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_trip_and_corruption() {
        let dir =
            std::env::temp_dir().join(format!("closedlight-cache-test-{}", std::process::id()));
        let cache = Cache { dir: dir.clone() };
        let a = [1.0, -2.5, f64::MIN_POSITIVE];
        cache.store("k", &[("a", &a), ("empty", &[])]).unwrap();
        let got = cache.load("k").unwrap();
        assert_eq!(get(&got, "a", 3).unwrap(), &a);
        assert_eq!(get(&got, "empty", 0).unwrap().len(), 0);
        assert!(get(&got, "a", 4).is_none());
        // Truncated file: ignored, not a panic.
        let bytes = std::fs::read(cache.path("k")).unwrap();
        for cut in [0, 7, 12, bytes.len() - 1] {
            std::fs::write(cache.path("k"), &bytes[..cut]).unwrap();
            assert!(cache.load("k").is_none());
        }
        std::fs::remove_dir_all(dir).unwrap();
    }
}
