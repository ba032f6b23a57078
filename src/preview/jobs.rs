//! The preview's keys and the work they start beside the frames: methods
//! whose environment data must be made ([`EnvJob`]) and a new sky
//! ([`MapJob`]), each made on a thread while the previous settings draw.

use super::app::App;
use anyhow::Result;
use closedlight::env::EnvSource;
use closedlight::env::cache::Cache;
use closedlight::env::sky::Sky;
use closedlight::render::precompute::{EnvJob, EnvMethods, MapJob};

/// The hours the sky keys step by.
pub const SKY_STEP_HOURS: f64 = 0.5;

/// The sky's step for key `key`, if it is a sky key.
fn sky_step(key: &str) -> Option<f64> {
    match key {
        "]" => Some(SKY_STEP_HOURS),
        "[" => Some(-SKY_STEP_HOURS),
        _ => None,
    }
}

impl App {
    /// Key `key`: its settings at once, or, where it steps to environment
    /// methods whose data must be made, on a thread beside the frames
    /// (`closedlight::render::precompute`) while the previous settings draw; a
    /// `scripted` key (`--keys`) waits for it, so that each frame after a
    /// key shows what the key does.
    pub(super) fn press(&mut self, key: &str, scripted: bool) -> Result<()> {
        if let Some(hours) = sky_step(key) {
            self.step_sky(hours, scripted);
            return Ok(());
        }
        let mut next = self
            .env_job
            .as_ref()
            .map_or_else(|| self.settings.clone(), |j| j.settings.clone());
        self.controls.key(key, &mut next)?;
        let same_env = (next.env_method, next.env_phong_method)
            == (self.settings.env_method, self.settings.env_phong_method);
        match &self.env {
            Some(env) if !same_env => {
                match self.env_job.as_mut().filter(|j| j.serves(&next)) {
                    Some(job) => job.settings = next,
                    None => {
                        let job = EnvJob::start(env.clone(), next);
                        self.note = format!(
                            "preparing {} (the previous methods draw until it is ready)",
                            job.what()
                        );
                        self.env_job = Some(job);
                    }
                }
                self.finish_env_job(scripted);
            }
            _ => {
                self.settings = next;
                if self.env_job.take().is_some() {
                    self.note = String::new();
                }
            }
        }
        Ok(())
    }

    /// The waiting settings take over once their data is made (at once if
    /// `wait`).
    pub(super) fn finish_env_job(&mut self, wait: bool) {
        let Some(job) = self.env_job.as_mut() else {
            return;
        };
        let outcome = if wait { job.wait() } else { job.poll() };
        let Some(outcome) = outcome else {
            return;
        };
        let job = self.env_job.take().expect("polled above");
        // The map's spin went on meanwhile; the keys' settings are the job's.
        let turn = self.settings.env_rotation_deg;
        let (env_method, glossy) = (self.settings.env_method, self.settings.env_phong_method);
        let what = job.what();
        self.settings = job.settings;
        self.settings.env_rotation_deg = turn;
        match outcome {
            Ok(()) => self.note = format!("ready: {what}"),
            Err(e) => {
                // The other keys' changes kept, the environment's methods not.
                (self.settings.env_method, self.settings.env_phong_method) = (env_method, glossy);
                self.note = format!("{what}: {e} (the overlay names the method stepped to)");
            }
        }
    }

    /// The environment methods the frames will draw with once the pending
    /// method job (if any) is done.
    fn wanted_methods(&self) -> EnvMethods {
        let s = self
            .env_job
            .as_ref()
            .map_or(&self.settings, |j| &j.settings);
        (s.env_method, s.env_phong_method)
    }

    /// The sky `hours` later (earlier if negative) than the one showing or
    /// being made, made beside the frames; nothing if the scene's
    /// environment is not a sky, or the sun would be down (said in the
    /// overlay).
    fn step_sky(&mut self, hours: f64, scripted: bool) {
        let Some(e) = self.scene.environment.as_ref() else {
            return;
        };
        let from = match self.map_job.as_ref().map_or(&e.source, |j| &j.source) {
            EnvSource::Sky(sky) => *sky,
            _ => {
                self.note = "[ and ] step the sky's hour: start the view with --sky HOUR".into();
                return;
            }
        };
        let hour = from.hour + hours;
        match Sky::new(hour, from.turbidity, from.latitude_deg, from.day) {
            Ok(sky) => {
                self.note =
                    format!("making the sky at {hour}h (the previous one draws until it is ready)");
                self.map_job = Some(MapJob::start(
                    EnvSource::Sky(sky),
                    e.cube_size,
                    Cache::from_env(),
                    self.wanted_methods(),
                ));
                self.finish_map_job(scripted);
            }
            Err(reason) => self.note = format!("sky: {reason}"),
        }
    }

    /// The new environment takes over once it is made with the data of the
    /// methods the frames will draw with (at once if `wait`): made again
    /// for them if a key changed them meanwhile.
    pub(super) fn finish_map_job(&mut self, wait: bool) {
        let Some(job) = self.map_job.as_mut() else {
            return;
        };
        let outcome = if wait { job.wait() } else { job.poll() };
        let Some(outcome) = outcome else {
            return;
        };
        let job = self.map_job.take().expect("polled above");
        let env = match outcome {
            Ok(env) => env,
            Err(e) => {
                self.note = format!("{}: {e}", job.source);
                return;
            }
        };
        let wanted = self.wanted_methods();
        if wanted != job.methods {
            self.map_job = Some(MapJob::prepare(env, job.source, wanted));
            return self.finish_map_job(wait);
        }
        // The new map has the pending methods' data: they take over with it.
        if let Some(pending) = self.env_job.take() {
            let turn = self.settings.env_rotation_deg;
            self.settings = pending.settings;
            self.settings.env_rotation_deg = turn;
        }
        self.note = format!("now: {}", job.source);
        if let Some(e) = self.scene.environment.as_mut() {
            e.source = job.source;
        }
        self.env = Some(env);
        // A new environment restarts the still view's mean and the error view.
        self.reloads += 1;
    }
}
