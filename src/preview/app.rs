//! The preview's application: the window's events (keys, orbit, zoom,
//! redraw) and the frame loop ([`App::draw`]).

use super::controls::{Controls, text_image};
use super::overlay::{Overlay, budget_line, error_view, write_presented};
use super::reload::Reload;
use super::swapchain::{self, State, Surface, create_swapchain};
use anyhow::{Context, Result, anyhow, bail};
use ash::vk;
use closedlight::env::Environment;
use closedlight::gpu::{Gpu, Image, VkContext};
use closedlight::render::{PixelFilter, Present, Readback, RenderSettings, Renderer, Timings};
use closedlight::scene::Scene;
use glam::DVec3;
use std::path::PathBuf;
use std::sync::Arc;
use winit::application::ApplicationHandler;
use winit::event::{ElementState, MouseButton, MouseScrollDelta, WindowEvent};
use winit::event_loop::ActiveEventLoop;
use winit::keyboard::{Key, NamedKey};
use winit::raw_window_handle::{HasDisplayHandle, HasWindowHandle};
use winit::window::{Window, WindowId};

pub(super) struct App {
    pub gpu: Arc<Gpu>,
    pub renderer: Renderer,
    pub scene: Scene,
    pub env: Option<std::sync::Arc<Environment>>,
    /// Settings a key stepped to, waiting for their environment data.
    pub env_job: Option<closedlight::render::precompute::EnvJob>,
    /// A new environment a key asked for (the sky at another hour), being
    /// made, and the one asked for since, made after it.
    pub map_job: Option<closedlight::render::precompute::MapJob>,
    pub next_map: Option<closedlight::env::EnvSource>,
    /// The maps cross-faded over time (`--env-cycle`).
    pub cycle: Option<super::cycle::Cycle>,
    pub settings: RenderSettings,
    pub frames_left: Option<usize>,
    pub validation: bool,
    pub orbit_degrees: f64,
    /// Degrees a second the environment turns (`--env-spin`), and when it
    /// last turned.
    pub env_spin: f64,
    pub spun_at: Option<std::time::Instant>,
    /// The moving frames' resolution (`--target-fps`).
    pub budget: closedlight::render::budget::FrameBudget,
    /// When the first frame (which compiles the pipelines) ended: the fps clock.
    pub started: Option<std::time::Instant>,
    /// Seconds from `started` to the end of the latest frame.
    pub seconds: f64,
    pub state: Option<State>,
    pub error: Option<anyhow::Error>,
    pub dragging: bool,
    pub last_cursor: Option<(f64, f64)>,
    pub drawn: usize,
    /// Each frame's record, kept when `record_frames`.
    pub records: Vec<super::FrameRecord>,
    pub record_frames: bool,
    pub controls: Controls,
    /// Keys still to play, one a frame (`--keys`).
    pub script: std::collections::VecDeque<String>,
    /// Where each frame's presented image goes (`--key-frames`).
    pub key_frames: Option<PathBuf>,
    pub reload: Option<Reload>,
    /// The last frame's pass timings and the frame rate over the last frames.
    pub timings: Option<Timings>,
    pub frame_clock: std::collections::VecDeque<std::time::Instant>,
    /// A line for the overlay (a reload error, an error-view summary).
    pub note: String,
    /// The error view's overlay and what it was computed for (uploaded
    /// once, copied into every frame until the key changes).
    pub error_view: Option<(String, Overlay)>,
    /// Scene reloads and environment changes so far (part of the still
    /// view's and the error view's keys).
    pub reloads: usize,
    /// The text overlay, remade every frame (kept until the next).
    pub text: Option<Overlay>,
    /// What the last frame rendered (settings, camera, reloads) and the
    /// frames since it last changed (the still view's samples, one fewer).
    pub still: Option<(String, u32)>,
    /// When the view last became still (its first accumulated frame).
    pub still_since: Option<std::time::Instant>,
    /// The last frame's camera, reloads, map pair and turn: the motion
    /// tier takes a frame only when these moved since the frame before
    /// (not on the first frame, nor on a key's frame).
    pub last_view: Option<String>,
    /// Whether the latest frame rendered at the motion tier.
    pub tiered: bool,
    /// The motion tier changed (`m`): the next frame makes its pipelines.
    pub warm_tier: bool,
    /// The renderer's counts of what it made (targets, uploads, sets,
    /// pipelines) after the last frame: a frame that changed them is not a
    /// sample of the steady rest of a frame.
    pub made_last: Option<(u64, u64, u64, u64, usize)>,
}

/// Frames the preview averages at most: past this the mean changes by
/// less than f32 resolves in a frame.
const MAX_ACCUMULATED: u32 = 4096;

impl App {
    fn init(&mut self, el: &ActiveEventLoop) -> Result<()> {
        let attrs = Window::default_attributes()
            .with_title("closedlight")
            .with_inner_size(winit::dpi::PhysicalSize::new(
                self.settings.width,
                self.settings.height,
            ));
        let window = el.create_window(attrs).context("cannot open a window")?;
        let display = window
            .display_handle()
            .map_err(|e| anyhow!("{e}"))?
            .as_raw();
        let handle = window.window_handle().map_err(|e| anyhow!("{e}"))?.as_raw();
        // SAFETY: the window outlives the surface (both live in State; the
        // surface is destroyed first in Drop).
        let raw = unsafe {
            ash_window::create_surface(&self.gpu.entry, &self.gpu.instance, display, handle, None)
        }
        .vk("vkCreateSurfaceKHR")?;
        let surface = Surface {
            loader: ash::khr::surface::Instance::new(&self.gpu.entry, &self.gpu.instance),
            raw,
        };
        let size = window.inner_size();
        let swapchain = create_swapchain(
            &self.gpu,
            &surface,
            (size.width, size.height),
            vk::SwapchainKHR::null(),
        )?;
        // SAFETY: plain semaphore creation.
        let (acquired, copied) = unsafe {
            (
                self.gpu
                    .device
                    .create_semaphore(&vk::SemaphoreCreateInfo::default(), None)
                    .vk("vkCreateSemaphore")?,
                self.gpu
                    .device
                    .create_semaphore(&vk::SemaphoreCreateInfo::default(), None)
                    .vk("vkCreateSemaphore")?,
            )
        };
        self.state = Some(State {
            window,
            surface,
            swapchain: Some(swapchain),
            acquired,
            copied,
        });
        Ok(())
    }

    /// One frame: the next scripted key, a reload, the orbit; the
    /// swapchain fitted to the window; the frame rendered, blitted and
    /// overlaid in one submission, and presented.
    fn draw(&mut self) -> Result<()> {
        if self.state.is_none() {
            return Ok(());
        }
        self.advance()?;
        let Some((extent, bgra, linear)) = self.fit_swapchain()? else {
            return Ok(());
        };
        let (settings, full, moving) = self.frame_settings(extent);
        let copies = self.overlays(&full, &settings, extent, bgra)?;
        let gpu = self.gpu.clone();
        let state = self.state.as_mut().expect("checked above");
        let sc = state.swapchain.as_ref().expect("swapchain");
        // SAFETY: live swapchain and semaphore; the acquire is waited on by the submit below.
        let acquire = unsafe {
            sc.loader
                .acquire_next_image(sc.raw, u64::MAX, state.acquired, vk::Fence::null())
        };
        let index = match acquire {
            Ok((i, _)) => i,
            Err(vk::Result::ERROR_OUT_OF_DATE_KHR) => return Ok(()), // recreated on the next resize
            Err(e) => return Err(anyhow!("vkAcquireNextImageKHR: {e}")),
        };
        let image = sc.images[index as usize];
        let device = gpu.device.clone();
        let mut record = |cmd: vk::CommandBuffer, ldr: &Image| {
            swapchain::record_present(&device, cmd, ldr, (image, extent, linear), &copies)
        };
        let frame = self.renderer.render_and_present(
            &self.scene,
            self.env.as_deref(),
            &settings,
            Some(Present {
                wait: &[(state.acquired, vk::PipelineStageFlags::TRANSFER)],
                signal: &[state.copied],
                record: &mut record,
            }),
        )?;
        self.timings = frame.timings;
        if self.drawn == 0 || std::mem::take(&mut self.warm_tier) {
            // The motion tier's pipelines, in the first frame (before the
            // fps clock starts) and the frame after `m`: otherwise the
            // first moving frame compiles them. Only a head start: a
            // failure is the moving frame's to report.
            let tier = RenderSettings {
                accumulate: None,
                ..self.budget.moving(&settings)
            };
            if let Err(e) = self.renderer.warm(&self.scene, self.env.as_deref(), &tier) {
                eprintln!("closedlight: warning: the motion tier's pipelines: {e}");
            }
        }
        self.account(&settings, extent, moving, frame.timings);
        if let Some(dir) = &self.key_frames {
            let mut layers: Vec<&image::RgbaImage> = Vec::new();
            if self.controls.error_view
                && let Some((_, o)) = &self.error_view
            {
                layers.push(&o.image);
            }
            layers.extend(self.text.as_ref().map(|o| &o.image));
            let window = (extent.width, extent.height, linear);
            write_presented(dir, self.drawn, &frame, window, &layers)?;
        }
        let state = self.state.as_mut().expect("checked above");
        swapchain::present(&gpu, state, index)?;
        if self.validation {
            let msgs = gpu.validation_messages();
            if !msgs.is_empty() {
                bail!(
                    "the validation layer reported {} message(s); the first: {}",
                    msgs.len(),
                    msgs[0].replace('\n', " ")
                );
            }
        }
        self.drawn += 1;
        if self.drawn == 1 {
            self.started = Some(std::time::Instant::now());
        }
        self.seconds = self.started.map_or(0.0, |t| t.elapsed().as_secs_f64());
        Ok(())
    }

    /// The settings of the next frame in a window of `extent`: the frame's
    /// (at the budget's size if it moves, a still sample if not), the same
    /// at the window's size (the overlays'), and whether it moves.
    fn frame_settings(&mut self, extent: vk::Extent2D) -> (RenderSettings, RenderSettings, bool) {
        let mut settings = self.settings.clone();
        settings.width = extent.width;
        settings.height = extent.height;
        let full = settings.clone();
        // While nothing moves the view converges to `render --spp`'s
        // picture: a frame with a new scene, camera or settings is one
        // sample at pixel centres (the fused frame of a moving view); each
        // frame after it with the same ones is sample j = 0, 1, ... of
        // `render --spp` (its sub-pixel offset through the box filter, seed
        // + j) added to a running mean that sample 0 starts.
        let key = format!(
            "{settings:?} {:?} {} {:?}",
            self.scene.camera,
            self.reloads,
            self.cycle.as_ref().map(|c| c.at)
        );
        let k = match &self.still {
            Some((last, k)) if *last == key => *k + 1,
            _ => 0,
        };
        self.still = Some((key, k));
        // A moving frame at the budget's scale, stretched to the window; a
        // still one at the window's size.
        let moving = k == 0;
        match k {
            0 => self.still_since = None,
            1 => self.still_since = Some(std::time::Instant::now()),
            _ => {}
        }
        let view = format!(
            "{:?} {} {:?} {}",
            self.scene.camera,
            self.reloads,
            self.cycle.as_ref().map(|c| c.at),
            settings.env_rotation_deg
        );
        let view_moved = self.last_view.as_ref().is_some_and(|v| *v != view);
        self.last_view = Some(view);
        if moving {
            if view_moved {
                settings = self.budget.moving(&settings);
            }
            (settings.width, settings.height) = self.budget.size(extent.width, extent.height);
        }
        self.tiered = settings.area_method != full.area_method || settings.shadows != full.shadows;
        if let Some(j) = k.checked_sub(1) {
            settings.accumulate = Some(j.min(MAX_ACCUMULATED));
            settings.seed = settings.seed.wrapping_add(j);
            settings.jitter = PixelFilter::Box.subpixel_offset(j);
        }
        // The window shows the GPU image itself: nothing is read back
        // (but the LDR image when each frame is written out).
        settings.readback = Readback {
            ldr: self.key_frames.is_some(),
            ..Readback::NONE
        };
        (settings, full, moving)
    }

    /// Before a frame: the next scripted key (from the second frame on),
    /// the scene file reloaded if it changed (the user's view kept), the
    /// orbit and the environment's spin turned.
    fn advance(&mut self) -> Result<()> {
        self.finish_env_job(false);
        self.finish_map_job(false);
        if self.drawn > 0
            && let Some(k) = self.script.pop_front()
        {
            self.press(&k, true)?;
        }
        // After the keys: a mix of the maps with the data the keys' methods
        // had made for each.
        self.advance_cycle()?;
        if let Some(r) = self.reload.as_mut()
            && let Some(result) = r.poll()
        {
            match result {
                Ok(mut scene) => {
                    // Keep the user's view and the sky the keys stepped to.
                    scene.camera = self.scene.camera.clone();
                    super::jobs::keep_stepped_sky(self.scene.environment.as_ref(), &mut scene);
                    self.scene = scene;
                    self.reloads += 1;
                    self.note = format!("reloaded {}", r.path.display());
                }
                Err(e) => {
                    let e = format!("{e:#}").replace('\n', " ");
                    eprintln!("closedlight: warning: reload: {e}");
                    self.note = format!("reload failed: {e}");
                }
            }
        }
        if self.orbit_degrees != 0.0 && self.drawn > 0 {
            // `orbit` turns by -dx / 100 radians.
            self.orbit(-self.orbit_degrees.to_radians() * 100.0, 0.0);
        }
        if self.env_spin != 0.0 {
            let now = std::time::Instant::now();
            if let Some(then) = self.spun_at {
                let turned = self.env_spin * now.duration_since(then).as_secs_f64();
                self.settings.env_rotation_deg =
                    (self.settings.env_rotation_deg + turned).rem_euclid(360.0);
            }
            self.spun_at = Some(now);
        }
        Ok(())
    }

    /// The swapchain at the window's size (recreated if it changed): its
    /// extent, byte order and whether it blits linearly; `None` while the
    /// window has no area.
    fn fit_swapchain(&mut self) -> Result<Option<(vk::Extent2D, bool, bool)>> {
        let gpu = self.gpu.clone();
        let state = self.state.as_mut().expect("checked by draw");
        let size = state.window.inner_size();
        if size.width == 0 || size.height == 0 {
            return Ok(None);
        }
        let sc = state
            .swapchain
            .as_ref()
            .expect("swapchain exists between frames");
        if sc.extent.width != size.width || sc.extent.height != size.height {
            // SAFETY: the device is idle after every frame (submit waits).
            unsafe { gpu.device.device_wait_idle().vk("vkDeviceWaitIdle")? };
            let old = state.swapchain.take().expect("swapchain");
            let new = create_swapchain(&gpu, &state.surface, (size.width, size.height), old.raw);
            // SAFETY: retired and unused.
            unsafe { old.loader.destroy_swapchain(old.raw, None) };
            state.swapchain = Some(new?);
        }
        let sc = state.swapchain.as_ref().expect("swapchain");
        Ok(Some((sc.extent, sc.bgra, sc.linear)))
    }

    /// What is copied over the frame: the error view (remade when its key
    /// changes), then the text (remade every frame); (buffer, row length,
    /// height). `settings` at the window's size (the error view's), `frame`
    /// what the frame renders (its size, the motion tier's methods).
    fn overlays(
        &mut self,
        settings: &RenderSettings,
        frame: &RenderSettings,
        extent: vk::Extent2D,
        bgra: bool,
    ) -> Result<Vec<(vk::Buffer, u32, u32)>> {
        let rendered = (frame.width, frame.height);
        let gpu = self.gpu.clone();
        let mut copies: Vec<(vk::Buffer, u32, u32)> = Vec::new();
        if self.controls.error_view {
            // Every setting but the still samples' (seed, offset, count).
            let methods = RenderSettings {
                seed: self.settings.seed,
                accumulate: None,
                jitter: [0.0; 2],
                ..settings.clone()
            };
            // A cycle's pair, not its weight: made again once a pair.
            let key = format!(
                "{} {bgra} {:?} {methods:?} {:?}",
                self.reloads,
                self.scene.camera,
                self.cycle.as_ref().map(|c| c.at.0)
            );
            if self.error_view.as_ref().is_none_or(|(k, _)| *k != key) {
                let (img, note) = error_view(
                    &mut self.renderer,
                    &self.scene,
                    self.env.as_deref(),
                    settings,
                )?;
                self.note = note;
                self.error_view = Some((key, Overlay::new(&gpu, img, bgra)?));
                // Its frame, of another size, restarted the renderer's mean:
                // the next frame starts it again (a still one, not moving).
                if let Some((_, k)) = self.still.as_mut() {
                    *k = 0;
                }
            }
            copies.push(self.error_view.as_ref().expect("made above").1.copy());
        }
        let fps = match (self.frame_clock.front(), self.frame_clock.back()) {
            (Some(a), Some(b)) if self.frame_clock.len() > 1 => {
                (self.frame_clock.len() - 1) as f64 / b.duration_since(*a).as_secs_f64().max(1e-9)
            }
            _ => 0.0,
        };
        // The overlay names what the frame rendered: its size, and the
        // motion tier's methods on a moving frame.
        let lines = self
            .controls
            .lines(frame, self.timings.as_ref(), fps, &self.note)
            .into_iter()
            .chain(budget_line(&self.budget, rendered, extent))
            .chain(self.still_since.map(|t| {
                format!(
                    "still for {:.1} s: converging to render --spp (samples a pixel above)",
                    t.elapsed().as_secs_f64()
                )
            }))
            .collect::<Vec<_>>();
        // The previous frame finished (every frame waits): its text
        // buffer can go.
        let text = Overlay::new(&gpu, text_image(&lines, extent.width.min(600)), bgra)?;
        copies.push(text.copy());
        self.text = Some(text);
        Ok(copies)
    }

    fn orbit(&mut self, dx: f64, dy: f64) {
        let cam = &mut self.scene.camera;
        let offset = cam.position - cam.target;
        let r = offset.length();
        let yaw = -dx * 0.01;
        let pitch = -dy * 0.01;
        let up = cam.up.normalize();
        let rotated = glam::DQuat::from_axis_angle(up, yaw) * offset;
        let side = rotated.cross(up).normalize_or_zero();
        let candidate = glam::DQuat::from_axis_angle(side, pitch) * rotated;
        // Stop short of the poles so `up` stays valid.
        let next = if candidate.normalize().dot(up).abs() < 0.98 {
            candidate
        } else {
            rotated
        };
        cam.position = cam.target + next.normalize() * r;
    }

    fn fail(&mut self, el: &ActiveEventLoop, e: anyhow::Error) {
        self.error.get_or_insert(e);
        el.exit();
    }
}

impl ApplicationHandler for App {
    fn resumed(&mut self, el: &ActiveEventLoop) {
        if self.state.is_none()
            && let Err(e) = self.init(el)
        {
            self.fail(el, e);
        }
    }

    fn window_event(&mut self, el: &ActiveEventLoop, _id: WindowId, event: WindowEvent) {
        match event {
            WindowEvent::CloseRequested => el.exit(),
            WindowEvent::KeyboardInput { event, .. }
                if event.state == ElementState::Pressed
                    && event.logical_key == Key::Named(NamedKey::Escape) =>
            {
                el.exit()
            }
            WindowEvent::KeyboardInput { event, .. } if event.state == ElementState::Pressed => {
                if let Key::Character(c) = &event.logical_key
                    && let Err(e) = self.press(c.as_str(), false)
                {
                    self.note = format!("{e:#}");
                }
            }
            WindowEvent::MouseInput {
                state,
                button: MouseButton::Left,
                ..
            } => self.dragging = state == ElementState::Pressed,
            WindowEvent::CursorMoved { position, .. } => {
                if let (true, Some((x, y))) = (self.dragging, self.last_cursor) {
                    self.orbit(position.x - x, position.y - y);
                }
                self.last_cursor = Some((position.x, position.y));
            }
            WindowEvent::MouseWheel { delta, .. } => {
                let step = match delta {
                    MouseScrollDelta::LineDelta(_, y) => y as f64,
                    MouseScrollDelta::PixelDelta(p) => p.y / 50.0,
                };
                let cam = &mut self.scene.camera;
                let offset: DVec3 = cam.position - cam.target;
                cam.position = cam.target + offset * (1.0 - 0.1 * step).clamp(0.2, 5.0);
            }
            WindowEvent::RedrawRequested => {
                if let Err(e) = self.draw() {
                    self.fail(el, e);
                    return;
                }
                if let Some(n) = self.frames_left.as_mut() {
                    *n = n.saturating_sub(1);
                    if *n == 0 {
                        el.exit();
                        return;
                    }
                }
                if let Some(s) = &self.state {
                    s.window.request_redraw();
                }
            }
            _ => {}
        }
    }
}

impl Drop for App {
    fn drop(&mut self) {
        if let Some(state) = self.state.take() {
            // SAFETY: idle device; destroy in reverse order of creation.
            unsafe {
                let _ = self.gpu.device.device_wait_idle();
                if let Some(sc) = state.swapchain {
                    sc.loader.destroy_swapchain(sc.raw, None);
                }
                self.gpu.device.destroy_semaphore(state.acquired, None);
                self.gpu.device.destroy_semaphore(state.copied, None);
                state
                    .surface
                    .loader
                    .destroy_surface(state.surface.raw, None);
            }
        }
    }
}
