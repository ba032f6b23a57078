//! A method's precompute beside the frames: when a key steps to an
//! environment method whose data the map does not have yet (a new
//! irradiance map size, prefiltered cubes, `auto:EPS`'s measurements), the
//! data is made on a thread of its own ([`closedlight::technique::data::prepare_env`],
//! which keeps it in the map) while the previous settings keep drawing;
//! the new settings take over on the first frame after it is made.

use closedlight::env::Environment;
use closedlight::render::RenderSettings;
use std::sync::Arc;
use std::thread::JoinHandle;

/// Settings waiting for their environment data.
pub struct EnvJob {
    pub settings: RenderSettings,
    job: Option<JoinHandle<Result<(), String>>>,
}

impl EnvJob {
    /// Starts making `settings`' environment data for `env`; returns at once.
    pub fn start(env: Arc<Environment>, settings: RenderSettings) -> Self {
        let (diffuse, glossy) = (settings.env_method, settings.env_phong_method);
        let job = std::thread::spawn(move || {
            closedlight::technique::data::prepare_env(&env, diffuse, glossy)
                .map_err(|e| e.to_string())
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

#[cfg(test)]
mod tests {
    use super::*;
    use closedlight::env::cubemap::Cubemap;
    use closedlight::technique::{EnvMethod, EnvPhongMethod};

    /// Starting returns before the data is made, and polling gives it once
    /// it is, after which a frame's data for the same methods is a lookup.
    #[test]
    fn a_slow_precompute_does_not_block_its_caller() {
        let texels = (0..6 * 16 * 16)
            .map(|i| [(i % 7) as f64, (i % 5) as f64, 1.0])
            .collect();
        let env = Arc::new(Environment::from_cubemap(
            Cubemap::from_texels(16, texels),
            "test",
        ));
        let settings = RenderSettings {
            env_method: Some(EnvMethod::IrradianceMap(16)),
            env_phong_method: Some(EnvPhongMethod::Prefiltered(8)),
            ..RenderSettings::default()
        };
        let t = std::time::Instant::now();
        let mut job = EnvJob::start(env.clone(), settings.clone());
        let started = t.elapsed().as_secs_f64();
        assert!(job.serves(&settings));
        let first_poll = job.poll();
        let outcome = loop {
            if let Some(r) = job.poll() {
                break r;
            }
            std::thread::sleep(std::time::Duration::from_millis(5));
        };
        let made = t.elapsed().as_secs_f64();
        outcome.unwrap();
        assert!(job.poll().is_none(), "given once");
        let t = std::time::Instant::now();
        closedlight::technique::data::prepare_env(
            &env,
            settings.env_method,
            settings.env_phong_method,
        )
        .unwrap();
        let again = t.elapsed().as_secs_f64();
        eprintln!("start {started:.4} s, made after {made:.3} s, again {again:.4} s");
        // The data takes a tenth of a second or more here; starting it
        // takes a thread's start.
        assert!(
            first_poll.is_none() && made > 10.0 * started,
            "{started} {made}"
        );
        assert!(again < 0.5 * made, "{again} against {made}");
    }
}
