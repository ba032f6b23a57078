//! What the preview keeps of each drawn frame: the frame budget's
//! samples, the frame's record (`view --json`) and the frame clock.

use super::app::App;
use ash::vk;
use closedlight::render::{RenderSettings, Timings};

impl App {
    /// After frame `settings` (in a window of `extent`, moving or not)
    /// rendered with `timings`: the budget's samples (its passes' cost,
    /// and the rest of the frame beside them), its record, the clock.
    pub(super) fn account(
        &mut self,
        settings: &RenderSettings,
        extent: vk::Extent2D,
        moving: bool,
        timings: Option<Timings>,
    ) {
        if let Some(t) = timings.filter(|_| moving) {
            self.budget.update(t.total_ms);
        }
        if self.record_frames {
            self.records.push(super::FrameRecord {
                timings,
                frame_ms: None,
                width: settings.width,
                height: settings.height,
                samples: settings.accumulate.map_or(1, |k| k + 1),
                shadows: settings.shadows.to_string(),
                area_method: settings
                    .area_method
                    .map_or("none".into(), |m| m.to_string()),
                env_method: settings.env_method.map_or("none".into(), |m| m.to_string()),
                denoise: settings.denoise.to_string(),
                env_rotation_deg: settings.env_rotation_deg,
                scale: settings.width as f64 / extent.width as f64,
                tier: self
                    .budget
                    .motion_p
                    .filter(|_| self.tiered)
                    .map(|p| format!("1e-{p}")),
                env_mix: self.cycle.as_ref().map(|c| c.at),
                sky_hour: match self.scene.environment.as_ref().map(|e| &e.source) {
                    Some(closedlight::env::EnvSource::Sky(sky)) => Some(sky.hour),
                    _ => None,
                },
            });
        }
        let now = std::time::Instant::now();
        let frame_ms = self
            .frame_clock
            .back()
            .map(|then| now.duration_since(*then).as_secs_f64() * 1e3);
        if let Some(r) = self.records.last_mut().filter(|_| self.record_frames) {
            r.frame_ms = frame_ms;
        }
        // The rest of a moving frame, beside its passes: the budget's
        // share for them (the window redraws continuously, so the interval
        // holds no idle time). Not from a frame that remade targets,
        // uploads or pipelines (a new size, the first moving frame, a tier
        // compiled): that CPU work is not the frame's steady rest.
        let s = self.renderer.stats();
        let made = (
            s.target_builds,
            s.scene_uploads,
            s.env_buffer_builds,
            s.descriptor_set_builds,
            s.lighting_variants,
        );
        let steady = self.made_last.replace(made) == Some(made);
        if let (Some(f), Some(t), true, true) = (frame_ms, timings, moving, steady) {
            self.budget.note_frame(f, t.total_ms);
        }
        self.frame_clock.push_back(now);
        while self.frame_clock.len() > 30 {
            self.frame_clock.pop_front();
        }
    }
}
