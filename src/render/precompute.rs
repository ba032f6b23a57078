//! A method's precompute beside the frames: when a key steps to an
//! environment method whose data the map does not have yet (a new
//! irradiance map size, prefiltered cubes, `auto:EPS`'s measurements), the
//! data is made on a thread of its own ([`crate::technique::data::prepare_env`],
//! which keeps it in the map) while the previous settings keep drawing;
//! the new settings take over on the first frame after it is made. A new
//! environment ([`MapJob`]: the sky at another hour) is made the same way.

use super::RenderSettings;
use crate::env::cache::Cache;
use crate::env::{EnvSource, Environment};
use std::sync::Arc;
use std::thread::JoinHandle;

/// Settings waiting for their environment data.
pub struct EnvJob {
    pub settings: RenderSettings,
    job: Option<JoinHandle<Result<(), String>>>,
}

impl EnvJob {
    /// Starts making `settings`' environment data for each of `envs` (the
    /// map, or every map of a cross-faded sequence); returns at once.
    pub fn start(envs: Vec<Arc<Environment>>, settings: RenderSettings) -> Self {
        let (diffuse, glossy) = (settings.env_method, settings.env_phong_method);
        let job = std::thread::spawn(move || {
            for env in &envs {
                crate::technique::data::prepare_env(env, diffuse, glossy)
                    .map_err(|e| e.to_string())?;
            }
            Ok(())
        });
        EnvJob {
            settings,
            job: Some(job),
        }
    }

    /// Whether it makes the data `s` needs (the same environment methods).
    pub fn serves(&self, s: &RenderSettings) -> bool {
        (s.env_method, s.env_phong_method)
            == (self.settings.env_method, self.settings.env_phong_method)
    }

    /// `None` while the data is being made; then its outcome, once.
    pub fn poll(&mut self) -> Option<Result<(), String>> {
        if !self.job.as_ref()?.is_finished() {
            return None;
        }
        self.wait()
    }

    /// Waits for the data (scripted keys: each frame after one shows it).
    pub fn wait(&mut self) -> Option<Result<(), String>> {
        let job = self.job.take()?;
        Some(
            job.join()
                .unwrap_or_else(|_| Err("the precompute thread panicked".into())),
        )
    }

    /// The methods it prepares, as the overlay names them.
    pub fn what(&self) -> String {
        let s = &self.settings;
        [
            s.env_method.map(|m| m.to_string()),
            s.env_phong_method.map(|m| m.to_string()),
        ]
        .into_iter()
        .flatten()
        .collect::<Vec<_>>()
        .join(" + ")
    }
}

/// The environment methods whose data a job makes.
pub type EnvMethods = (
    Option<crate::technique::EnvMethod>,
    Option<crate::technique::EnvPhongMethod>,
);

/// A new environment made beside the frames (the sky at another hour):
/// loaded, with the data of `methods`, on a thread of its own while the
/// previous environment keeps drawing.
pub struct MapJob {
    pub source: EnvSource,
    /// The methods whose data it makes.
    pub methods: EnvMethods,
    job: Option<JoinHandle<Result<Arc<Environment>, String>>>,
}

impl MapJob {
    /// Starts loading `source` at faces of `cube_size` (through `cache`)
    /// and making `methods`' data; returns at once.
    pub fn start(
        source: EnvSource,
        cube_size: usize,
        cache: Option<Cache>,
        methods: EnvMethods,
    ) -> Self {
        let s = source.clone();
        let job = std::thread::spawn(move || {
            let env = Environment::load(&s, cube_size, cache, &mut |_, _, _| {})
                .map_err(|e| e.to_string())?;
            crate::technique::data::prepare_env(&env, methods.0, methods.1)
                .map_err(|e| e.to_string())?;
            Ok(Arc::new(env))
        });
        MapJob {
            source,
            methods,
            job: Some(job),
        }
    }

    /// Makes `methods`' data for `env`, made by a job for other methods.
    pub fn prepare(env: Arc<Environment>, source: EnvSource, methods: EnvMethods) -> Self {
        let job = std::thread::spawn(move || {
            crate::technique::data::prepare_env(&env, methods.0, methods.1)
                .map_err(|e| e.to_string())?;
            Ok(env)
        });
        MapJob {
            source,
            methods,
            job: Some(job),
        }
    }

    /// `None` while it is being made; then the environment, once.
    pub fn poll(&mut self) -> Option<Result<Arc<Environment>, String>> {
        if !self.job.as_ref()?.is_finished() {
            return None;
        }
        self.wait()
    }

    /// Waits for the environment (scripted keys).
    pub fn wait(&mut self) -> Option<Result<Arc<Environment>, String>> {
        let job = self.job.take()?;
        Some(
            job.join()
                .unwrap_or_else(|_| Err("the environment's thread panicked".into())),
        )
    }
}
