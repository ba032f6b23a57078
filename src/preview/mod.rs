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

pub mod controls;

use anyhow::{Context, Result, anyhow, bail};
use ash::vk;
use closedlight::env::Environment;
use closedlight::gpu::buffer::Buffer;
use closedlight::gpu::{Gpu, GpuOptions, Image, VkContext, barrier, subresource};
use closedlight::render::{Present, Readback, RenderSettings, Renderer, Timings};
use closedlight::scene::Scene;
use controls::{Controls, text_image};
use glam::DVec3;
use std::path::PathBuf;
use std::sync::Arc;
use winit::application::ApplicationHandler;
use winit::event::{ElementState, MouseButton, MouseScrollDelta, WindowEvent};
use winit::event_loop::{ActiveEventLoop, EventLoop};
use winit::keyboard::{Key, NamedKey};
use winit::raw_window_handle::{HasDisplayHandle, HasWindowHandle};
use winit::window::{Window, WindowId};

struct Swapchain {
    loader: ash::khr::swapchain::Device,
    raw: vk::SwapchainKHR,
    images: Vec<vk::Image>,
    extent: vk::Extent2D,
    /// Blue first (BGRA): images copied in are swizzled to match.
    bgra: bool,
}

struct Surface {
    loader: ash::khr::surface::Instance,
    raw: vk::SurfaceKHR,
}

struct State {
    window: Window,
    surface: Surface,
    swapchain: Option<Swapchain>,
    acquired: vk::Semaphore,
    copied: vk::Semaphore,
}

struct App {
    gpu: Arc<Gpu>,
    renderer: Renderer,
    scene: Scene,
    env: Option<Environment>,
    settings: RenderSettings,
    frames_left: Option<usize>,
    validation: bool,
    orbit_degrees: f64,
    /// When the first frame (which compiles the pipelines) ended: the fps clock.
    started: Option<std::time::Instant>,
    /// Seconds from `started` to the end of the latest frame.
    seconds: f64,
    state: Option<State>,
    error: Option<anyhow::Error>,
    dragging: bool,
    last_cursor: Option<(f64, f64)>,
    drawn: usize,
    controls: Controls,
    /// Keys still to play, one a frame (`--keys`).
    script: std::collections::VecDeque<String>,
    /// Where each frame's presented image goes (`--key-frames`).
    key_frames: Option<PathBuf>,
    reload: Option<Reload>,
    /// The last frame's pass timings and the frame rate over the last frames.
    timings: Option<Timings>,
    frame_clock: std::collections::VecDeque<std::time::Instant>,
    /// A line for the overlay (a reload error, an error-view summary).
    note: String,
    /// The error view's overlay and what it was computed for (uploaded
    /// once, copied into every frame until the key changes).
    error_view: Option<(String, Overlay)>,
    /// Scene reloads so far (part of the error view's key).
    reloads: usize,
    /// The text overlay, remade every frame (kept until the next).
    text: Option<Overlay>,
}

/// An image copied over the frame, and the host buffer holding it in the
/// swapchain's byte order.
struct Overlay {
    image: image::RgbaImage,
    buffer: Buffer,
}

impl Overlay {
    fn new(gpu: &Arc<Gpu>, image: image::RgbaImage, bgra: bool) -> Result<Overlay> {
        let bytes = swapchain_bytes(&image, bgra);
        let mut buffer = Buffer::new(
            gpu,
            "preview overlay",
            bytes.len() as u64,
            vk::BufferUsageFlags::TRANSFER_SRC,
            gpu_allocator::MemoryLocation::CpuToGpu,
        )?;
        buffer.write(&bytes);
        Ok(Overlay { image, buffer })
    }

    /// What the copy into the swapchain image needs.
    fn copy(&self) -> (vk::Buffer, u32, u32) {
        (self.buffer.raw, self.image.width(), self.image.height())
    }
}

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
    fn poll(&mut self) -> Option<Result<Scene>> {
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

/// An RGBA image as the bytes of the swapchain's format.
fn swapchain_bytes(img: &image::RgbaImage, bgra: bool) -> Vec<u8> {
    let mut b = img.as_raw().clone();
    if bgra {
        for p in b.chunks_exact_mut(4) {
            p.swap(0, 2);
        }
    }
    b
}

fn create_swapchain(
    gpu: &Gpu,
    surface: &Surface,
    size: (u32, u32),
    old: vk::SwapchainKHR,
) -> Result<Swapchain> {
    // SAFETY: queries and creation on live objects of this instance/device.
    unsafe {
        if !surface
            .loader
            .get_physical_device_surface_support(gpu.physical, gpu.queue_family, surface.raw)
            .vk("vkGetPhysicalDeviceSurfaceSupportKHR")?
        {
            bail!("the Vulkan device cannot present to this window");
        }
        let caps = surface
            .loader
            .get_physical_device_surface_capabilities(gpu.physical, surface.raw)
            .vk("vkGetPhysicalDeviceSurfaceCapabilitiesKHR")?;
        if !caps
            .supported_usage_flags
            .contains(vk::ImageUsageFlags::TRANSFER_DST)
        {
            bail!("the window's swapchain images cannot be copied to (no TRANSFER_DST usage)");
        }
        let formats = surface
            .loader
            .get_physical_device_surface_formats(gpu.physical, surface.raw)
            .vk("vkGetPhysicalDeviceSurfaceFormatsKHR")?;
        // The frame is already sRGB-encoded by the tonemap pass: a UNORM
        // swapchain shows it unchanged.
        let format = formats
            .iter()
            .find(|f| {
                matches!(
                    f.format,
                    vk::Format::B8G8R8A8_UNORM | vk::Format::R8G8B8A8_UNORM
                )
            })
            .copied()
            .ok_or_else(|| anyhow!("no 8-bit UNORM swapchain format offered"))?;
        let blit_dst = gpu
            .instance
            .get_physical_device_format_properties(gpu.physical, format.format)
            .optimal_tiling_features
            .contains(vk::FormatFeatureFlags::BLIT_DST);
        let blit_src = gpu
            .instance
            .get_physical_device_format_properties(
                gpu.physical,
                closedlight::render::targets::LDR_FORMAT,
            )
            .optimal_tiling_features
            .contains(vk::FormatFeatureFlags::BLIT_SRC);
        if !(blit_dst && blit_src) {
            bail!("the Vulkan device cannot blit the rendered image into the window's swapchain");
        }
        let extent = if caps.current_extent.width != u32::MAX {
            caps.current_extent
        } else {
            vk::Extent2D {
                width: size.0,
                height: size.1,
            }
        };
        let count = if caps.max_image_count > 0 {
            (caps.min_image_count + 1).min(caps.max_image_count)
        } else {
            caps.min_image_count + 1
        };
        let loader = ash::khr::swapchain::Device::new(&gpu.instance, &gpu.device);
        let info = vk::SwapchainCreateInfoKHR::default()
            .surface(surface.raw)
            .min_image_count(count)
            .image_format(format.format)
            .image_color_space(format.color_space)
            .image_extent(extent)
            .image_array_layers(1)
            .image_usage(vk::ImageUsageFlags::TRANSFER_DST)
            .image_sharing_mode(vk::SharingMode::EXCLUSIVE)
            .pre_transform(caps.current_transform)
            .composite_alpha(vk::CompositeAlphaFlagsKHR::OPAQUE)
            .present_mode(vk::PresentModeKHR::FIFO)
            .clipped(true)
            .old_swapchain(old);
        let raw = loader
            .create_swapchain(&info, None)
            .vk("vkCreateSwapchainKHR")?;
        gpu.name(raw, "preview swapchain");
        let images = loader
            .get_swapchain_images(raw)
            .vk("vkGetSwapchainImagesKHR")?;
        Ok(Swapchain {
            loader,
            raw,
            images,
            extent,
            bgra: format.format == vk::Format::B8G8R8A8_UNORM,
        })
    }
}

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

    fn draw(&mut self) -> Result<()> {
        if self.state.is_none() {
            return Ok(());
        }
        if self.drawn > 0
            && let Some(k) = self.script.pop_front()
        {
            self.controls.key(&k, &mut self.settings)?;
        }
        if let Some(r) = self.reload.as_mut()
            && let Some(result) = r.poll()
        {
            match result {
                Ok(mut scene) => {
                    // Keep the user's view.
                    scene.camera = self.scene.camera.clone();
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
        let Some(state) = self.state.as_mut() else {
            return Ok(());
        };
        let gpu = self.gpu.clone();
        let size = state.window.inner_size();
        if size.width == 0 || size.height == 0 {
            return Ok(());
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
        let mut settings = self.settings.clone();
        settings.width = sc.extent.width;
        settings.height = sc.extent.height;
        // The window shows the GPU image itself: nothing is read back
        // (but the LDR image when each frame is written out).
        settings.readback = Readback {
            ldr: self.key_frames.is_some(),
            ..Readback::NONE
        };
        let extent = sc.extent;
        let bgra = sc.bgra;
        // What is copied over the frame: the error view, then the text.
        let mut copies: Vec<(vk::Buffer, u32, u32)> = Vec::new();
        if self.controls.error_view {
            let key = format!(
                "{} {bgra} {:?} {} {} {}x{}",
                self.reloads,
                self.scene.camera.position,
                self.controls.area_name(),
                self.controls.env_name(),
                extent.width,
                extent.height
            );
            if self.error_view.as_ref().is_none_or(|(k, _)| *k != key) {
                let (img, note) = error_view(
                    &mut self.renderer,
                    &self.scene,
                    self.env.as_ref(),
                    &settings,
                )?;
                self.note = note;
                self.error_view = Some((key, Overlay::new(&gpu, img, bgra)?));
            }
            copies.push(self.error_view.as_ref().expect("made above").1.copy());
        }
        let fps = match (self.frame_clock.front(), self.frame_clock.back()) {
            (Some(a), Some(b)) if self.frame_clock.len() > 1 => {
                (self.frame_clock.len() - 1) as f64 / b.duration_since(*a).as_secs_f64().max(1e-9)
            }
            _ => 0.0,
        };
        let lines = self
            .controls
            .lines(&settings, self.timings.as_ref(), fps, &self.note);
        // The previous frame finished (every frame waits): its text
        // buffer can go.
        let text = Overlay::new(&gpu, text_image(&lines, extent.width.min(600)), bgra)?;
        copies.push(text.copy());
        self.text = Some(text);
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
        // Blit the tonemapped image into the swapchain image (a blit, not a
        // copy: it converts RGBA to the swapchain's BGRA order).
        let mut blit = |cmd: vk::CommandBuffer, ldr: &Image| {
            let range = subresource(vk::ImageAspectFlags::COLOR);
            let acquired = (
                vk::ImageLayout::UNDEFINED,
                vk::PipelineStageFlags2::BLIT,
                vk::AccessFlags2::NONE,
            );
            let layers = vk::ImageSubresourceLayers {
                aspect_mask: vk::ImageAspectFlags::COLOR,
                mip_level: 0,
                base_array_layer: 0,
                layer_count: 1,
            };
            let corner = vk::Offset3D {
                x: extent.width as i32,
                y: extent.height as i32,
                z: 1,
            };
            let region = [vk::ImageBlit::default()
                .src_subresource(layers)
                .src_offsets([vk::Offset3D::default(), corner])
                .dst_subresource(layers)
                .dst_offsets([vk::Offset3D::default(), corner])];
            // SAFETY: recording; the swapchain image was acquired (the
            // submission waits on its semaphore before transfers).
            unsafe {
                barrier::transition(&device, cmd, image, range, acquired, barrier::TRANSFER_DST);
                device.cmd_blit_image(
                    cmd,
                    ldr.raw,
                    vk::ImageLayout::TRANSFER_SRC_OPTIMAL,
                    image,
                    vk::ImageLayout::TRANSFER_DST_OPTIMAL,
                    &region,
                    vk::Filter::NEAREST,
                );
                // The overlays, clipped to the window (each copy after the
                // previous one: transfer to transfer).
                for &(buf, full_w, h) in &copies {
                    let (w, h) = (full_w.min(extent.width), h.min(extent.height));
                    if w == 0 || h == 0 {
                        continue;
                    }
                    barrier::transition(
                        &device,
                        cmd,
                        image,
                        range,
                        barrier::TRANSFER_DST,
                        barrier::TRANSFER_DST,
                    );
                    device.cmd_copy_buffer_to_image(
                        cmd,
                        buf,
                        image,
                        vk::ImageLayout::TRANSFER_DST_OPTIMAL,
                        &[vk::BufferImageCopy::default()
                            .buffer_row_length(full_w)
                            .image_subresource(layers)
                            .image_extent(vk::Extent3D {
                                width: w,
                                height: h,
                                depth: 1,
                            })],
                    );
                }
                barrier::transition(
                    &device,
                    cmd,
                    image,
                    range,
                    barrier::TRANSFER_DST,
                    barrier::PRESENT,
                );
            }
        };
        let frame = self.renderer.render_and_present(
            &self.scene,
            self.env.as_ref(),
            &settings,
            Some(Present {
                wait: &[(state.acquired, vk::PipelineStageFlags::TRANSFER)],
                signal: &[state.copied],
                record: &mut blit,
            }),
        )?;
        self.timings = frame.timings;
        let now = std::time::Instant::now();
        self.frame_clock.push_back(now);
        while self.frame_clock.len() > 30 {
            self.frame_clock.pop_front();
        }
        if let Some(dir) = &self.key_frames {
            let mut layers: Vec<&image::RgbaImage> = Vec::new();
            if self.controls.error_view
                && let Some((_, o)) = &self.error_view
            {
                layers.push(&o.image);
            }
            layers.extend(self.text.as_ref().map(|o| &o.image));
            write_presented(dir, self.drawn, &frame, &layers)?;
        }
        let swapchains = [sc.raw];
        let indices = [index];
        let waits = [state.copied];
        let present = vk::PresentInfoKHR::default()
            .wait_semaphores(&waits)
            .swapchains(&swapchains)
            .image_indices(&indices);
        // SAFETY: the image was acquired and transitioned to PRESENT_SRC.
        match unsafe { sc.loader.queue_present(gpu.queue, &present) } {
            Ok(_) | Err(vk::Result::ERROR_OUT_OF_DATE_KHR) | Err(vk::Result::SUBOPTIMAL_KHR) => {}
            Err(e) => return Err(anyhow!("vkQueuePresentKHR: {e}")),
        }
        // SAFETY: wait for the present to consume the semaphore before reuse.
        unsafe {
            gpu.device
                .queue_wait_idle(gpu.queue)
                .vk("vkQueueWaitIdle")?
        };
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
                    && let Err(e) = self.controls.key(c.as_str(), &mut self.settings)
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

/// Longest side of the error view's reference (pixels): the f64 exact
/// reference costs milliseconds a pixel with an environment.
pub const ERROR_VIEW_SIDE: u32 = 128;

/// The error view: the frame rendered at most [`ERROR_VIEW_SIDE`] on its
/// longer side, without shadows, with the G-buffer read back, each pixel's relative error
/// against the f64 exact reference (`phong-exact` for area lights,
/// `env-reference` for the environment) from that G-buffer, as
/// `render --error-out` draws it (colour bar below), enlarged to fill
/// `s`'s size; and a line with its rms error.
fn error_view(
    renderer: &mut Renderer,
    scene: &Scene,
    env: Option<&Environment>,
    s: &RenderSettings,
) -> Result<(image::RgbaImage, String)> {
    use closedlight::render::error::{error_image, frame_error, reference_image};
    let bar = 28;
    let (w, h) = (s.width, s.height.saturating_sub(bar).max(1));
    let k = (w.max(h) as f64 / ERROR_VIEW_SIDE as f64).max(1.0);
    let mut small = s.clone();
    small.width = ((w as f64 / k) as u32).max(1);
    small.height = ((h as f64 / k) as u32).max(1);
    small.readback = Readback::ALL;
    // The reference is unshadowed: the view measures the shading method.
    small.shadows = false;
    let frame = renderer.render(scene, env, &small)?;
    let area = (s.area_method.is_some() || s.point_baseline)
        .then_some(closedlight::shading::AreaMethod::PhongExact);
    let env_ref = match (env, s.env_method) {
        (Some(e), Some(_)) => Some((e, closedlight::env::EnvMethod::Reference)),
        _ => None,
    };
    let reference = reference_image(&frame, scene, area, env_ref, None);
    let (per_pixel, summary) = frame_error(&frame, &reference, "exact");
    let img = error_image(&per_pixel, small.width, small.height);
    let big = image::imageops::resize(
        &image::DynamicImage::ImageRgb8(img).to_rgba8(),
        s.width,
        s.height,
        image::imageops::FilterType::Nearest,
    );
    let note = format!(
        "error view ({}x{}, unshadowed): rel rms {:.2e}, max {:.2e} against f64 exact",
        small.width, small.height, summary.rel_rms, summary.rel_max
    );
    Ok((big, note))
}

/// Writes what the window shows for frame `n` (the LDR image with the
/// overlays) to `dir/frame-NNN.png`.
fn write_presented(
    dir: &std::path::Path,
    n: usize,
    frame: &closedlight::render::Frame,
    layers: &[&image::RgbaImage],
) -> Result<()> {
    let mut img = image::RgbaImage::from_fn(frame.width, frame.height, |x, y| {
        image::Rgba(frame.ldr[(y * frame.width + x) as usize])
    });
    for l in layers {
        image::imageops::replace(&mut img, *l, 0, 0);
    }
    let path = dir.join(format!("frame-{n:03}.png"));
    img.save(&path)
        .with_context(|| format!("cannot write {}", path.display()))
}

/// How the preview runs.
#[derive(Default)]
pub struct PreviewOptions {
    /// Quit after this many frames (`None`: when the window closes).
    pub frames: Option<usize>,
    /// Fail on the first validation-layer message.
    pub validation: bool,
    /// Turn the camera about its up axis by this many degrees per frame.
    pub orbit_degrees: f64,
    /// Keys to play, one a frame from the second frame on.
    pub keys: Vec<String>,
    /// Write each presented frame to this folder.
    pub key_frames: Option<PathBuf>,
    /// Reload the scene when this file changes.
    pub reload: Option<Reload>,
}

/// What a preview run did.
#[derive(Clone, Copy, Debug)]
pub struct PreviewStats {
    pub frames_drawn: usize,
    /// Wall-clock time from the end of the first frame (which compiles the
    /// pipelines the scene needs) to the end of the last.
    pub seconds: f64,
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
        keys,
        key_frames,
        reload,
    } = options;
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
        gpu,
        renderer,
        scene,
        env,
        settings,
        frames_left: frames,
        validation,
        orbit_degrees,
        started: None,
        seconds: 0.0,
        state: None,
        error: None,
        dragging: false,
        last_cursor: None,
        drawn: 0,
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
    })
}
