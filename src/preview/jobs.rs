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

/// A reloaded scene keeps the sky the keys stepped to, `showing` (the
/// reload's is the command line's hour).
pub(super) fn keep_stepped_sky(
    showing: Option<&closedlight::scene::EnvironmentRef>,
    scene: &mut closedlight::scene::Scene,
) {
    if let (Some(new), Some(old)) = (scene.environment.as_mut(), showing)
        && matches!(
            (&new.source, &old.source),
            (EnvSource::Sky(_), EnvSource::Sky(_))
        )
    {
        new.source = old.source.clone();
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
        if key == "m" {
            // Moving frames only: the still view goes on accumulating.
            let p = closedlight::render::budget::next_motion_tier(self.budget.motion_p);
            self.budget = self.budget.with_motion_tier(p);
            self.warm_tier = true;
            let off = if self.budget.target_fps > 0.0 {
                ""
            } else {
                " (no tier applies without --target-fps)"
            };
            self.note = p.map_or("motion tier off".into(), |p| {
                format!("motion tier 1e-{p}{off}")
            });
            return Ok(());
        }
        let mut next = self
            .env_job
            .as_ref()
            .map_or_else(|| self.settings.clone(), |j| j.settings.clone());
        let before = self.controls.clone();
        self.controls.key(key, &mut next)?;
        if self.cycle.is_some() && next.env_method.is_some_and(|m| m.is_budgeted()) {
            // The key undone: the controls would name it and every key
            // after it would carry it.
            self.controls = before;
            self.note = format!(
                "{}: a budgeted method is measured on each map, and a cross-fade has no map to measure",
                next.env_method.map_or(String::new(), |m| m.to_string())
            );
            return Ok(());
        }
        let same_env = (next.env_method, next.env_phong_method)
            == (self.settings.env_method, self.settings.env_phong_method);
        match &self.env {
            Some(env) if !same_env => {
                match self.env_job.as_mut().filter(|j| j.serves(&next)) {
                    Some(job) => job.settings = next,
                    None => {
                        // A cross-fade mixes its maps' data: each map makes it.
                        let envs = self
                            .cycle
                            .as_ref()
                            .map_or_else(|| vec![env.clone()], |c| c.maps.clone());
                        let job = EnvJob::start(envs, next);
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
    /// A sky being made when a key asks for another waits for it (one at
    /// most: the latest), so held keys do not pile up threads.
    fn step_sky(&mut self, hours: f64, scripted: bool) {
        let showing = self.scene.environment.as_ref().map(|e| &e.source);
        let latest = self
            .next_map
            .as_ref()
            .or(self.map_job.as_ref().map(|j| &j.source))
            .or(showing);
        let Some(EnvSource::Sky(from)) = latest.cloned() else {
            self.note = "[ and ] step the sky's hour: start the view with --sky HOUR".into();
            return;
        };
        // Past midnight (a polar day) the hour wraps.
        let hour = (from.hour + hours).rem_euclid(24.0);
        match Sky::new(hour, from.turbidity, from.latitude_deg, from.day) {
            Ok(sky) if self.map_job.is_some() => {
                self.next_map = Some(EnvSource::Sky(sky));
                self.note = format!("the sky at {hour}h comes after the one being made");
            }
            Ok(sky) => {
                self.note =
                    format!("making the sky at {hour}h (the previous one draws until it is ready)");
                self.start_map(EnvSource::Sky(sky));
                self.finish_map_job(scripted);
            }
            Err(reason) => self.note = format!("sky: {reason}"),
        }
    }

    /// Starts making `source` with the data of the methods the frames will
    /// draw with.
    fn start_map(&mut self, source: EnvSource) {
        let cube_size = self
            .scene
            .environment
            .as_ref()
            .map_or(closedlight::env::DEFAULT_CUBE_SIZE, |e| e.cube_size);
        self.map_job = Some(MapJob::start(
            source,
            cube_size,
            Cache::from_env(),
            self.wanted_methods(),
        ));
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
                self.start_next_map();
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
        self.start_next_map();
    }

    /// The environment a key asked for while another was made, if any.
    fn start_next_map(&mut self) {
        if let Some(source) = self.next_map.take() {
            self.note = format!("making {source} (the previous one draws until it is ready)");
            self.start_map(source);
        }
    }
}
