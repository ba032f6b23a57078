//! Shared by the Vulkan test binaries: one validated device per binary,
//! rendering with the validation log checked, and the f64 oracle of a
//! frame's pixels from its read-back G-buffer.

#![allow(dead_code)]

use closedlight::env::Environment;
use closedlight::gpu::{Gpu, GpuOptions};
use closedlight::render::{Frame, RenderSettings, Renderer};
use closedlight::scene::Scene;
use closedlight::technique::AreaMethod;
use closedlight::technique::EnvMethod;
use std::sync::{Arc, Mutex, OnceLock};

/// One device for the whole test binary (creating instances repeatedly is
/// slow on lavapipe); tests take the renderer lock in turn.
pub fn renderer() -> &'static Mutex<(Arc<Gpu>, Renderer)> {
    static R: OnceLock<Mutex<(Arc<Gpu>, Renderer)>> = OnceLock::new();
    R.get_or_init(|| {
        let gpu = Gpu::new(&GpuOptions {
            validation: true,
            ..Default::default()
        })
        .expect(
            "Vulkan with validation (CI installs mesa-vulkan-drivers and vulkan-validationlayers)",
        );
        let r = Renderer::new(&gpu).unwrap();
        Mutex::new((gpu, r))
    })
}

/// `f` with the shared renderer, the validation log checked after it.
pub fn with_renderer<T>(f: impl FnOnce(&mut Renderer) -> T) -> T {
    let mut guard = renderer().lock().unwrap_or_else(|e| e.into_inner());
    let (gpu, r) = &mut *guard;
    let out = f(r);
    let msgs = gpu.validation_messages();
    assert!(msgs.is_empty(), "validation layer: {msgs:#?}");
    out
}

/// Renders with `settings` as given, the validation log checked.
pub fn render_with(scene: &Scene, env: Option<&Environment>, settings: &RenderSettings) -> Frame {
    let mut guard = renderer().lock().unwrap_or_else(|e| e.into_inner());
    let (gpu, r) = &mut *guard;
    let frame = r.render(scene, env, settings).unwrap();
    let msgs = gpu.validation_messages();
    assert!(msgs.is_empty(), "validation layer: {msgs:#?}");
    frame
}

/// [`render_with`], and the frame's shadow cubes read back.
pub fn render_with_shadow_cubes(
    scene: &Scene,
    env: Option<&Environment>,
    settings: &RenderSettings,
) -> (Frame, Option<closedlight::render::shadow::ShadowCubes>) {
    let mut guard = renderer().lock().unwrap_or_else(|e| e.into_inner());
    let (gpu, r) = &mut *guard;
    let frame = r.render(scene, env, settings).unwrap();
    let cubes = r.read_shadow_cubes().unwrap();
    let msgs = gpu.validation_messages();
    assert!(msgs.is_empty(), "validation layer: {msgs:#?}");
    (frame, cubes)
}

pub fn render(
    scene: &Scene,
    env: Option<&Environment>,
    area: Option<AreaMethod>,
    env_method: Option<EnvMethod>,
    (w, h): (u32, u32),
) -> Frame {
    let mut guard = renderer().lock().unwrap_or_else(|e| e.into_inner());
    let (gpu, r) = &mut *guard;
    let settings = RenderSettings {
        width: w,
        height: h,
        area_method: area,
        textured_method: None,
        env_method,
        env_phong_method: None,
        exposure_ev: 0.0,
        env_rotation_deg: 0.0,
        tonemap: Default::default(),
        background: Default::default(),
        // The oracle is the unshadowed closed form (tests/shadows.rs
        // checks shadows against the unshadowed frame).
        shadows: closedlight::render::Shadows::Off,
        seed: 7,
        readback: closedlight::render::Readback::ALL,
        omit: Default::default(),
        budgets_per_pixel: false,
        accumulate: None,
        jitter: [0.0; 2],
        denoise: Default::default(),
    };
    let frame = r.render(scene, env, &settings).unwrap();
    let msgs = gpu.validation_messages();
    assert!(msgs.is_empty(), "validation layer: {msgs:#?}");
    frame
}

/// The E method the shader pairs with an area method.
pub fn lambert_of(m: AreaMethod) -> AreaMethod {
    m.irradiance_method()
}

/// The oracle's outgoing radiance at pixel `i` from the read-back G-buffer.
#[allow(unused_imports)] // not every test binary compares with the oracle
pub use closedlight::reference::image::{EnvLight, reference_radiance as oracle};

/// Per-channel errors relative to `|ref| + floor`, floor = 1e-3 of the
/// image's largest reference value (dark pixels are judged against the
/// image's scale), over covered pixels: (worst, 99th percentile, median,
/// pixels compared).
pub fn compare(frame: &Frame, reference: &dyn Fn(usize) -> [f64; 3]) -> (f64, f64, f64, usize) {
    let covered: Vec<usize> = (0..frame.beauty.len())
        .filter(|&i| frame.position[i][3] == 1.0)
        .collect();
    let refs: Vec<[f64; 3]> = covered.iter().map(|&i| reference(i)).collect();
    let peak = refs.iter().flatten().fold(0.0f64, |a, &b| a.max(b));
    let floor = 1e-3 * peak;
    let mut errs = Vec::new();
    for (&i, r) in covered.iter().zip(&refs) {
        for c in 0..3 {
            let g = frame.beauty[i][c] as f64;
            errs.push((g - r[c]).abs() / (r[c].abs() + floor));
        }
    }
    errs.sort_by(|a, b| b.partial_cmp(a).unwrap());
    (
        errs[0],
        errs[errs.len() / 100],
        errs[errs.len() / 2],
        covered.len(),
    )
}
