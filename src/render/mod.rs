//! The deferred renderer: a G-buffer pass (octahedral normal, albedo +
//! occlusion, specular + shininess, emission, reversed-Z depth from which
//! lighting reconstructs the world position), a fullscreen lighting pass compiled for
//! exactly the methods and parameters a frame uses, with ray-traced shadows
//! a pass that filters their ratio ([`denoise`]), and a tonemap pass, with
//! GPU timestamps per pass. [`Renderer`] keeps its GPU state across
//! frames ([`renderer`], [`scene_gpu`], [`targets`]); a frame reads back
//! only what its caller asks for ([`Readback`]).

pub mod accumulate;
pub mod background;
pub mod budget;
pub mod capture;
pub mod denoise;
pub mod env_compute;
pub mod frame_data;
pub mod layout;
pub mod passes;
pub mod precompute;
pub mod probe;
pub mod renderer;
pub mod scene_gpu;
mod shaders;
pub mod shadow;
pub mod targets;
pub mod tonemap;
pub mod variant;

pub use crate::technique::Shadows;
pub use accumulate::{Accumulation, PixelFilter, render_accumulated};
pub use background::Background;
pub use denoise::Denoise;
pub use renderer::{Present, Renderer, RendererStats};
pub use tonemap::Tonemap;
pub use variant::Variant;

use crate::gpu::GpuError;
use crate::methods::NONE_ID;
use crate::scene::Scene;
use crate::technique::AreaMethod;
use crate::technique::{EnvMethod, EnvPhongMethod, TexturedMethod};
use layout::*;
use thiserror::Error;

#[derive(Debug, Error)]
pub enum RenderError {
    #[error(transparent)]
    Gpu(#[from] GpuError),
    #[error(transparent)]
    Env(#[from] crate::env::EnvError),
    #[error("{0}")]
    Unsupported(String),
}

/// What one frame computes.
#[derive(Clone, Debug)]
pub struct RenderSettings {
    pub width: u32,
    pub height: u32,
    /// Closed-form area method of the untextured rectangles (`None`: off).
    pub area_method: Option<AreaMethod>,
    /// Method of the textured rectangles (`None`: off; docs/math.md
    /// section 17).
    pub textured_method: Option<TexturedMethod>,
    /// Environment method (`None`: environment off).
    pub env_method: Option<EnvMethod>,
    /// Glossy environment method, the map in specular materials
    /// (`None`: off; docs/math.md section 14).
    pub env_phong_method: Option<EnvPhongMethod>,
    /// Exposure in EV stops (the HDR image is scaled by `2^EV` before
    /// tone mapping; PNG and window only, the EXR stays linear).
    pub exposure_ev: f32,
    /// The environment's turn about +y in degrees (right-handed: +z toward
    /// +x), light and background alike (docs/math.md section 5.6).
    pub env_rotation_deg: f64,
    /// The tone-mapping operator (PNG and window only).
    pub tonemap: Tonemap,
    /// What uncovered pixels show (the environment needs a map; without
    /// one it is black).
    pub background: Background,
    /// How lights are shadowed (docs/math.md section 12).
    pub shadows: Shadows,
    /// Monte Carlo seed.
    pub seed: u32,
    /// What the frame copies back to the CPU.
    pub readback: Readback,
    /// Work left out because the scene does not need it (all on by
    /// default; `report gpu-timings` turns each off to measure it).
    pub omit: Omissions,
    /// The area budgets (`lambert-auto`, `phong-auto`) choose their form at
    /// every pixel, not per light and frame where a bound over the view
    /// decides it (docs/math.md section 15.1): for measuring and testing
    /// the per-pixel choice on a device that would not take it.
    pub budgets_per_pixel: bool,
    /// Accumulate: `Some(k)` blends this frame into the mean of the `k`
    /// frames the HDR image holds (the renderer's last `k` frames, of the
    /// same scene, settings and size, each with its own seed; fewer, and
    /// a mean of those, when a frame of another size or without
    /// accumulation came in between), `Some(0)` starts a mean. The preview's convergence of ray-traced shadows while
    /// nothing moves; the image goes through the separate tonemap pass. A
    /// device without `independentBlend` does not accumulate with AOVs
    /// read back (each frame is then its own).
    pub accumulate: Option<u32>,
    /// Every sample's offset from its pixel's centre, in pixels (x right,
    /// y down the image): the sub-pixel jitter of one frame of
    /// `render --spp` ([`accumulate`]); `[0, 0]` samples pixel centres.
    pub jitter: [f64; 2],
    /// The filter of ray-traced shadows' ratio ([`denoise`]; off here,
    /// on in `render` and `view`): frames with other shadows ignore it.
    pub denoise: Denoise,
}

/// Work a frame leaves out when its scene does not need it. Each is exact:
/// it skips only terms that are zero. `false` keeps the work in (for
/// measuring what an omission saves).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Omissions {
    /// No specular code (lobe integrals, specular fetch) when no material
    /// has a specular term.
    pub specular: bool,
    /// No punctual-light loop when the scene has no punctual lights.
    pub punctual_loop: bool,
    /// Per frame, one-sided rectangle lights whose emitting half-space
    /// contains no part of any object's bounding box are not shaded.
    pub light_culling: bool,
    /// Per pixel, a light wholly below the pixel's horizon (or behind which
    /// the pixel lies) is skipped before any clipping.
    pub horizon_early_out: bool,
    /// Per frame, no near-plane forms of the exact shaders when no
    /// object's bounding box comes near any rectangle light's plane
    /// ([`near_light_planes`]).
    pub planar_forms: bool,
}

impl Omissions {
    pub const ALL: Omissions = Omissions {
        specular: true,
        punctual_loop: true,
        light_culling: true,
        horizon_early_out: true,
        planar_forms: true,
    };
    pub const NONE: Omissions = Omissions {
        specular: false,
        punctual_loop: false,
        light_culling: false,
        horizon_early_out: false,
        planar_forms: false,
    };
}

impl Default for Omissions {
    fn default() -> Self {
        Omissions::ALL
    }
}

impl Default for RenderSettings {
    /// 64x64, no area or environment method, exposure 0 EV, PBR Neutral,
    /// PCSS shadows, seed 1, everything read back.
    fn default() -> Self {
        RenderSettings {
            width: 64,
            height: 64,
            area_method: None,
            textured_method: None,
            env_method: None,
            env_phong_method: None,
            exposure_ev: 0.0,
            env_rotation_deg: 0.0,
            tonemap: Tonemap::PbrNeutral,
            background: Background::default(),
            shadows: Shadows::parse_frame(crate::methods::defaults::VIEW_SHADOWS)
                .expect("the view's default shadows parse (technique tests)"),
            seed: 1,
            readback: Readback::ALL,
            omit: Omissions::ALL,
            budgets_per_pixel: false,
            accumulate: None,
            jitter: [0.0; 2],
            denoise: Denoise::Off,
        }
    }
}

/// Which images a frame copies back ([`Frame`]'s vectors are empty for the others).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Readback {
    /// The tonemapped 8-bit image (PNG).
    pub ldr: bool,
    /// The linear HDR image (EXR).
    pub hdr: bool,
    /// Position, normal, albedo and occlusion, specular, emission (EXR
    /// AOVs, the oracle in tests).
    pub gbuffer: bool,
}

impl Readback {
    pub const ALL: Readback = Readback {
        ldr: true,
        hdr: true,
        gbuffer: true,
    };
    pub const NONE: Readback = Readback {
        ldr: false,
        hdr: false,
        gbuffer: false,
    };
}

/// The rectangle lights a frame shades, in scene order: all of them, or
/// (`cull`) all but the one-sided lights whose emitting half-space holds no
/// corner of any object's bounding box, which light no surface of the scene
/// (docs/math.md section 9).
pub fn shaded_lights(
    lights: &[crate::shading::light::Emitter],
    bounds: &[scene_gpu::Bounds],
    cull: bool,
) -> Vec<crate::shading::light::Emitter> {
    lights
        .iter()
        .filter(|l| {
            if !cull || l.is_two_sided() {
                return true;
            }
            let normal = l.edge1().cross(l.edge2());
            bounds.iter().any(|&(lo, hi)| {
                (0..8).any(|c| {
                    let q = glam::DVec3::new(
                        if c & 1 == 0 { lo.x } else { hi.x },
                        if c & 2 == 0 { lo.y } else { hi.y },
                        if c & 4 == 0 { lo.z } else { hi.z },
                    );
                    normal.dot(q - l.corner()) > 0.0
                })
            })
        })
        .cloned()
        .collect()
}

/// Each shaded light's area-budget forms in a frame, as its record's word
/// (`technique::area::choice`; docs/math.md section 15.1): from the
/// light's reach over `bounds` unless `s.budgets_per_pixel`, a form
/// that varies over the view taken per pixel where `per_pixel_device`,
/// else exactly; per pixel for every light where not. Every method but
/// the budgets ignores the word.
pub fn light_choices(
    s: &RenderSettings,
    lights: &[crate::shading::light::Emitter],
    bounds: &[scene_gpu::Bounds],
    per_pixel_device: bool,
) -> Vec<f32> {
    use crate::technique::area::choice::LightChoice;
    lights
        .iter()
        .map(|l| match s.area_method {
            Some(m) if !s.budgets_per_pixel => {
                m.light_choice(l, bounds).resolved(per_pixel_device).word()
            }
            _ => LightChoice::PER_PIXEL.word(),
        })
        .collect()
}

/// The order the lighting pass's loops take the shaded lights in, given
/// their `words` ([`light_choices`]): those shaded exactly at every pixel,
/// then those by the paper's model at every pixel, then the rest (each by
/// its own word), stably. Returns each position's index in the shaded
/// list, and the first two groups' sizes (the frame block's
/// `area_forms`). A light's shadow slot and ray seed stay its index in the
/// shaded list (its record carries it), so the order changes neither.
pub fn order_by_form(words: &[f32]) -> (Vec<usize>, [u32; 2]) {
    use crate::technique::area::choice::LightChoice;
    let group = |w: f32| {
        if w == LightChoice::EXACT.word() {
            0
        } else if w == LightChoice::PAPER_E.word() {
            1
        } else {
            2
        }
    };
    let mut order: Vec<usize> = (0..words.len()).collect();
    order.sort_by_key(|&i| group(words[i]));
    let count = |g| words.iter().filter(|&&w| group(w) == g).count() as u32;
    (order, [count(0), count(1)])
}

/// The lighting pass's `AREA_LOOPS` for a frame whose first two loops
/// take `forms` of its `lights` ([`order_by_form`]): a bit for each loop
/// that has a light (exact, the paper's model, as each record says); 0
/// where the area method does not choose per light (it has one loop).
pub fn area_loops(s: &RenderSettings, forms: [u32; 2], lights: usize) -> u32 {
    if !s
        .area_method
        .is_some_and(|m| m.technique().chooses_per_light())
    {
        return 0;
    }
    let rest = lights as u32 - forms[0] - forms[1];
    [forms[0], forms[1], rest]
        .iter()
        .enumerate()
        .map(|(bit, &n)| ((n > 0) as u32) << bit)
        .sum()
}

/// The shaded lights in the lighting pass's loop order ([`order_by_form`]),
/// each with its record's (word, shadow slot): the shadow casters stay in
/// the shaded order, which each record names as its slot.
pub fn in_loop_order(
    s: &RenderSettings,
    shaded: &[crate::shading::light::Emitter],
    bounds: &[scene_gpu::Bounds],
    per_pixel_device: bool,
) -> (
    Vec<crate::shading::light::Emitter>,
    Vec<(f32, u32)>,
    [u32; 2],
) {
    let words = light_choices(s, shaded, bounds, per_pixel_device);
    let (order, counts) = order_by_form(&words);
    let lights = order.iter().map(|&i| shaded[i].clone()).collect();
    let records = order.iter().map(|&i| (words[i], i as u32)).collect();
    (lights, records, counts)
}

/// Whether some box of `bounds` may hold a point the exact shaders take by
/// their near-plane forms for some rectangle light: a point in front of
/// the light's plane (either side for a two-sided light) with height `h <
/// 0.05 (|p - c| + diagonal)`, which holds the shaders' tests
/// (`LAMBERT_PLANAR_H`, a texture block's centre within half a diagonal of
/// the light's; docs/math.md section 2.1). Conservative: over a box, `h`
/// is bounded by its corners' and `|p - c|` by its farthest corner's, and
/// a box in the plane itself counts as in front.
pub fn near_light_planes(
    lights: &[crate::shading::light::Emitter],
    bounds: &[scene_gpu::Bounds],
) -> bool {
    use crate::shading::light::LightShape;
    lights
        .iter()
        .filter(|l| l.shape() == LightShape::Area)
        .any(|l| {
            let (nl, c) = (l.normal(), l.corner() + (l.edge1() + l.edge2()) * 0.5);
            let reach = (l.edge1() + l.edge2())
                .length()
                .max((l.edge1() - l.edge2()).length());
            bounds.iter().any(|&(lo, hi)| {
                let corners = (0..8).map(|k| {
                    glam::DVec3::new(
                        if k & 1 == 0 { lo.x } else { hi.x },
                        if k & 2 == 0 { lo.y } else { hi.y },
                        if k & 4 == 0 { lo.z } else { hi.z },
                    )
                });
                let (mut h_lo, mut h_hi, mut far) = (f64::INFINITY, f64::NEG_INFINITY, 0f64);
                for q in corners {
                    let h = nl.dot(q - l.corner());
                    (h_lo, h_hi, far) = (h_lo.min(h), h_hi.max(h), far.max((q - c).length()));
                }
                let bound = crate::shading::area_planar::LAMBERT_PLANAR_H * (far + reach);
                // A box in the plane itself (a ceiling flush with its
                // panel) counts: its pixels' positions, reconstructed from
                // depth, and the light's, rounded to f32, may put them just
                // in front of it.
                let slack = 1e-4 * (far + reach + c.length());
                let front = h_hi > -slack && h_lo.max(0.0) < bound;
                let back = l.is_two_sided() && h_lo < slack && (-h_hi).max(0.0) < bound;
                front || back
            })
        })
}

/// Per-pass GPU times in milliseconds (timestamp queries).
#[derive(Clone, Copy, Debug, Default, serde::Serialize)]
pub struct Timings {
    /// The shadow cubes (0 when no light casts shadows).
    pub shadow_ms: f64,
    pub gbuffer_ms: f64,
    pub lighting_ms: f64,
    /// The ratio's denoiser (0 when the frame does not denoise).
    pub denoise_ms: f64,
    pub tonemap_ms: f64,
    pub total_ms: f64,
}

/// A rendered frame, read back. Pixel `(x, y)` is index `y width + x`, row
/// 0 at the top; images not asked for in [`Readback`] are empty.
#[derive(Clone, Debug)]
pub struct Frame {
    pub width: u32,
    pub height: u32,
    /// Linear HDR radiance (alpha 0 for background, which shows [`Background`]).
    pub beauty: Vec<[f32; 4]>,
    /// Tonemapped sRGB, 8 bits.
    pub ldr: Vec<[u8; 4]>,
    /// World position (w: 1 covered, 0 background).
    pub position: Vec<[f32; 4]>,
    /// Shading normal (w: the geometric normal's first octahedral
    /// coordinate, [`crate::reference::image::receiver`]).
    pub normal: Vec<[f32; 4]>,
    /// Albedo and ambient occlusion (w).
    pub albedo: Vec<[f32; 4]>,
    /// Specular colour and shininess (w).
    pub specular: Vec<[f32; 4]>,
    /// Emitted radiance (w: the geometric normal's second octahedral
    /// coordinate).
    pub emission: Vec<[f32; 4]>,
    /// With the AOVs of a denoised frame: the lighting pass's pair, the
    /// ray-shadowed terms' radiance with their ratios and without
    /// ([`denoise`]); empty otherwise.
    pub ratio_shadowed: Vec<[f32; 4]>,
    pub ratio_unshadowed: Vec<[f32; 4]>,
    pub timings: Option<Timings>,
    pub variant: Variant,
}

/// Refuses a frame the driver named `device` would render wrong (a
/// technique's `driver_limit`).
fn check_driver(device: &str, s: &RenderSettings, has_env: bool) -> Result<(), RenderError> {
    match s.env_phong_method.filter(|_| has_env) {
        Some(m) => m.check_driver(device).map_err(RenderError::Unsupported),
        None => Ok(()),
    }
}

/// Refuses a frame the shaders cannot draw: one the driver named `device`
/// would render wrong ([`check_driver`]), non-integer shininess for an
/// integer-only method, a two-sided textured light, too many lights, an
/// image size out of range.
fn check_frame(
    scene: &Scene,
    s: &RenderSettings,
    variant: Variant,
    (device, has_env): (&str, bool),
) -> Result<(), RenderError> {
    check_driver(device, s, has_env)?;
    // The frame's methods that take only integer shininess (a textured
    // method where the frame shades textured lights).
    let integer_only = [
        s.area_method
            .filter(|m| m.integer_shininess_max().is_some())
            .map(|m| m.to_string()),
        s.textured_method
            .filter(|m| variant.textured != NONE_ID && m.integer_shininess_max().is_some())
            .map(|m| m.to_string()),
    ];
    for method in integer_only.iter().flatten() {
        if let Some(o) = scene
            .objects
            .iter()
            .find(|o| o.material.shininess.fract() != 0.0)
        {
            return Err(RenderError::Unsupported(format!(
                "{}: shininess {} is not an integer, which {method} needs",
                o.name, o.material.shininess,
            )));
        }
    }
    if let Some(i) = scene
        .lights
        .iter()
        .position(|l| l.texture().is_some() && l.is_two_sided())
    {
        return Err(RenderError::Unsupported(format!(
            "scene light {i} is textured and two-sided; a textured light is one-sided"
        )));
    }
    if let Some(i) = scene.lights.iter().position(|l| l.radiance().is_none()) {
        return Err(RenderError::Unsupported(format!(
            "scene light {i} is a point or line emitter; the renderer takes rectangles here and point lights in `punctual_lights`"
        )));
    }
    let light_count = scene.lights.len() + scene.punctual_lights.len();
    if light_count > MAX_AREA_LIGHTS as usize {
        return Err(RenderError::Unsupported(format!(
            "{light_count} lights; at most {MAX_AREA_LIGHTS}"
        )));
    }
    if s.width == 0 || s.height == 0 || s.width > 8192 || s.height > 8192 {
        return Err(RenderError::Unsupported(format!(
            "image size {}x{} outside 1..=8192",
            s.width, s.height
        )));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use crate::technique::area::choice::LightChoice;

    #[test]
    fn loops_take_the_lights_by_form_and_compile_only_those_with_a_light() {
        let (exact, paper, mixed) = (
            LightChoice::EXACT.word(),
            LightChoice::PAPER_E.word(),
            LightChoice::PER_PIXEL.word(),
        );
        // Exact first, then the paper's model, then the rest, stably.
        // The default (exact) method, and its budget at 1e-2.
        let exact_method = super::RenderSettings {
            area_method: crate::technique::AreaMethod::parse_frame(crate::methods::defaults::AREA)
                .unwrap(),
            ..Default::default()
        };
        let auto = super::RenderSettings {
            area_method: exact_method.area_method.map(|m| m.within(2)),
            ..Default::default()
        };
        let (order, forms) = super::order_by_form(&[mixed, exact, paper, exact]);
        assert_eq!((order, forms), (vec![1, 3, 2, 0], [2, 1]));
        assert_eq!(super::area_loops(&auto, forms, 4), 0b111);
        // A frame of exact lights has the first loop alone; of the
        // paper's model the second; none, no loop.
        let (_, forms) = super::order_by_form(&[exact, exact]);
        assert_eq!(super::area_loops(&auto, forms, 2), 0b001);
        let (_, forms) = super::order_by_form(&[paper]);
        assert_eq!(super::area_loops(&auto, forms, 1), 0b010);
        let (_, forms) = super::order_by_form(&[mixed, paper]);
        assert_eq!(super::area_loops(&auto, forms, 2), 0b110);
        assert_eq!(super::area_loops(&auto, [0, 0], 0), 0);
        // A method with one loop: none of the three.
        assert_eq!(super::area_loops(&exact_method, [2, 0], 2), 0);
    }
}
