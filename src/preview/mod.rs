//! `closedlight view`: a windowed preview (winit + ash-window + a FIFO
//! swapchain) of the same renderer that captures frames. Each frame is
//! rendered offscreen exactly as `render` does and its tonemapped image is
//! blitted into the swapchain image in the same submission (no trip
//! through the CPU), so the preview shows what capture writes; a text
//! overlay (methods, per-pass GPU ms, fps) and, in the error view, the
//! false-colour error image are copied over it in that submission.
//! The keys ([`controls::KEYS`]) switch methods and parameters live;
//! left-drag orbits the camera about its target, the wheel dollies,
//! Escape quits; the window resizes; the scene file is reloaded when it
//! changes on disk. `--frames N` quits after N frames and `--keys` plays
//! keys, one a frame (tests run it under Xvfb).

//!
//! Files: [`app`] (events and the frame loop), [`swapchain`] (surface,
//! swapchain, the present commands), [`overlay`] (text, error view),
//! [`reload`] (the scene file watcher), [`controls`] (keys and overlay text),
//! and `closedlight::render::precompute` (a method's environment data made
//! beside the frames).

mod account;
mod app;
pub mod controls;
mod cycle;
mod jobs;
mod overlay;
mod reload;
mod swapchain;

pub use reload::Reload;

use anyhow::{Context, Result, anyhow};
use app::App;
use closedlight::env::Environment;
use closedlight::gpu::{Gpu, GpuOptions, VkContext};
use closedlight::render::{RenderSettings, Renderer};
use closedlight::scene::Scene;
use controls::Controls;
use std::path::PathBuf;
use std::sync::Arc;
use winit::event_loop::EventLoop;
use winit::raw_window_handle::HasDisplayHandle;

/// How the preview runs.
#[derive(Default)]
pub struct PreviewOptions {
    /// Quit after this many frames (`None`: when the window closes).
    pub frames: Option<usize>,
    /// Fail on the first validation-layer message.
    pub validation: bool,
    /// Turn the camera about its up axis by this many degrees per frame.
    pub orbit_degrees: f64,
    /// Turn the environment about +y by this many degrees a second.
    pub env_spin: f64,
    /// The frame rate moving frames aim at (0: every frame at the window's size).
    pub target_fps: f64,
    /// The motion tier `1e-P` as `P` (`view --motion-error`; `None`: off).
    pub motion_p: Option<usize>,
    /// Keys to play, one a frame from the second frame on.
    pub keys: Vec<String>,
    /// Write each presented frame to this folder.
    pub key_frames: Option<PathBuf>,
    /// Keep each frame's record ([`FrameRecord`]) for the stats.
    pub record_frames: bool,
    /// Reload the scene when this file changes.
    pub reload: Option<Reload>,
    /// The maps after the first cross-faded in turn, and the seconds from
    /// one to the next (`--env-cycle`).
    pub env_cycle: Option<(Vec<Environment>, f64)>,
}

/// What a preview run did.
#[derive(Clone, Debug)]
pub struct PreviewStats {
    pub frames_drawn: usize,
    /// Wall-clock time from the end of the first frame (which compiles the
    /// pipelines the scene needs) to the end of the last.
    pub seconds: f64,
    /// Each frame's record, with [`PreviewOptions::record_frames`].
    pub frames: Vec<FrameRecord>,
}

/// One drawn frame, as `view --frames N --json` prints it.
#[derive(Clone, Debug, serde::Serialize)]
pub struct FrameRecord {
    /// The GPU time of each pass (timestamps), where the device has them.
    pub timings: Option<closedlight::render::Timings>,
    /// Wall-clock ms from the end of the frame before to the end of this
    /// one (`None` for the first): the passes, and what the budget counts
    /// as the frame's overhead (recording, the overlay, the copy into the
    /// window and the present).
    pub frame_ms: Option<f64>,
    pub width: u32,
    pub height: u32,
    /// The samples a pixel its image averages (1 while the view moves).
    pub samples: u32,
    /// Its shadow mode, as the registry spells it.
    pub shadows: String,
    /// Its area and environment methods, as the registry spells them
    /// (`none`).
    pub area_method: String,
    pub env_method: String,
    /// The ratio's filter (`off`, `atrous:K`; it acts on `rt` shadows only).
    pub denoise: String,
    /// The environment's turn about +y, degrees (`--env-spin` moves it).
    pub env_rotation_deg: f64,
    /// The fraction of the window's width it rendered at (the frame budget's).
    pub scale: f64,
    /// The motion tier it rendered at (`1e-2`; `None` when still, off, or
    /// where the tier changed none of its methods).
    pub tier: Option<String>,
    /// The sky's hour, where the environment is a sky (`--sky`; `[`, `]` step it).
    pub sky_hour: Option<f64>,
    /// The cross-faded maps' pair and the second's weight (`--env-cycle`).
    pub env_mix: Option<(usize, f64)>,
}

impl PreviewStats {
    /// Frames per second after the first frame (0 with fewer than two).
    pub fn fps(&self) -> f64 {
        if self.seconds > 0.0 && self.frames_drawn > 1 {
            (self.frames_drawn - 1) as f64 / self.seconds
        } else {
            0.0
        }
    }
}

/// The process's peak resident set size in KiB (`VmHWM` of
/// `/proc/self/status`; 0 where that file does not exist).
pub fn max_rss_kb() -> u64 {
    std::fs::read_to_string("/proc/self/status")
        .ok()
        .and_then(|s| {
            s.lines()
                .find_map(|l| l.strip_prefix("VmHWM:"))
                .and_then(|v| v.trim().trim_end_matches("kB").trim().parse().ok())
        })
        .unwrap_or(0)
}

/// Opens the preview window on `scene`; returns what it drew.
pub fn run(
    scene: Scene,
    env: Option<Environment>,
    settings: RenderSettings,
    options: PreviewOptions,
) -> Result<PreviewStats> {
    let PreviewOptions {
        frames,
        validation,
        orbit_degrees,
        env_spin,
        target_fps,
        motion_p,
        keys,
        key_frames,
        record_frames,
        reload,
        env_cycle,
    } = options;
    let env = env.map(Arc::new);
    if let Some(d) = &key_frames {
        std::fs::create_dir_all(d).with_context(|| format!("cannot create {}", d.display()))?;
    }
    let event_loop = EventLoop::new().map_err(|e| {
        // winit prefixes its source location; keep the message.
        let e = e.to_string();
        let reason = e
            .rsplit(": ")
            .next()
            .unwrap_or(&e)
            .trim_end_matches('.')
            .to_string();
        anyhow!("cannot connect to a display ({reason}); set DISPLAY, or run under `xvfb-run -a`")
    })?;
    let display = event_loop
        .display_handle()
        .map_err(|e| anyhow!("{e}"))?
        .as_raw();
    let extensions = ash_window::enumerate_required_extensions(display)
        .vk("vkEnumerateInstanceExtensionProperties (surface)")?;
    let gpu = Gpu::new(&GpuOptions {
        validation,
        instance_extensions: extensions.to_vec(),
        swapchain: true,
        ..Default::default()
    })?;
    let renderer = Renderer::new(&gpu)?;
    let controls = Controls::new(&settings, env.is_some());
    let mut app = App {
        controls,
        script: keys.into(),
        key_frames,
        reload,
        timings: None,
        frame_clock: Default::default(),
        note: String::new(),
        error_view: None,
        reloads: 0,
        text: None,
        still: None,
        still_since: None,
        last_view: None,
        tiered: false,
        warm_tier: false,
        made_last: None,
        gpu,
        renderer,
        scene,
        env: env.clone(),
        env_job: None,
        map_job: None,
        next_map: None,
        cycle: env_cycle.map(|(maps, seconds)| {
            let first = env.clone().into_iter();
            cycle::Cycle::new(
                first.chain(maps.into_iter().map(Arc::new)).collect(),
                seconds,
            )
        }),
        settings,
        frames_left: frames,
        validation,
        orbit_degrees,
        env_spin,
        spun_at: None,
        budget: closedlight::render::budget::FrameBudget::new(target_fps)
            .with_motion_tier(motion_p),
        started: None,
        seconds: 0.0,
        state: None,
        error: None,
        dragging: false,
        last_cursor: None,
        drawn: 0,
        records: Vec::new(),
        record_frames,
    };
    event_loop
        .run_app(&mut app)
        .map_err(|e| anyhow!("event loop: {e}"))?;
    if let Some(e) = app.error.take() {
        return Err(e);
    }
    Ok(PreviewStats {
        frames_drawn: app.drawn,
        seconds: app.seconds,
        frames: std::mem::take(&mut app.records),
    })
}
