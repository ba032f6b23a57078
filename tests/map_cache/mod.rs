//! The map cache the tests that load the bundled maps share:
//! `target/tmp/map-cache`, kept across the test binaries of a run (and the
//! runs of one checkout). Loading a bundled map (the flux-exact cube and
//! its projections) takes 2 to 7 s, and each binary made its own. The
//! cache is keyed by the source's content, the face size and the format
//! version (`src/env/cache.rs`), so a test reads what it would compute;
//! the tests of loading and of the cache itself use directories of their
//! own.

use closedlight::env::cache::Cache;
use std::path::PathBuf;

/// The shared cache directory.
#[allow(dead_code)] // each test binary uses this or `cache`
pub fn dir() -> PathBuf {
    PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("map-cache")
}

/// The shared cache.
#[allow(dead_code)] // each test binary uses this or `dir`
pub fn cache() -> Cache {
    Cache { dir: dir() }
}
