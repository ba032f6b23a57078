//! Reloading the scene when its file changes on disk (polled, at most
//! every 250 ms; a file that fails to load leaves the old scene).

use anyhow::Result;
use closedlight::scene::Scene;
use std::path::PathBuf;

/// Reloading the scene when its file changes.
pub struct Reload {
    pub path: PathBuf,
    pub load: Box<dyn Fn() -> Result<Scene>>,
    modified: Option<std::time::SystemTime>,
    checked: std::time::Instant,
}

impl Reload {
    pub fn new(path: PathBuf, load: Box<dyn Fn() -> Result<Scene>>) -> Reload {
        let modified = std::fs::metadata(&path).and_then(|m| m.modified()).ok();
        Reload {
            path,
            load,
            modified,
            checked: std::time::Instant::now(),
        }
    }

    /// The file's new scene if it changed since the last look (at most
    /// every 250 ms).
    pub(super) fn poll(&mut self) -> Option<Result<Scene>> {
        if self.checked.elapsed().as_millis() < 250 {
            return None;
        }
        self.checked = std::time::Instant::now();
        let m = std::fs::metadata(&self.path)
            .and_then(|m| m.modified())
            .ok();
        if m == self.modified {
            return None;
        }
        self.modified = m;
        Some((self.load)())
    }
}
