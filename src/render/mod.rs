//! The deferred renderer: a G-buffer pass (octahedral normal, albedo +
//! occlusion, specular + shininess, emission, reversed-Z depth from which
//! lighting reconstructs the world position), a fullscreen lighting pass compiled for
//! exactly the methods and parameters a frame uses, and a tonemap pass,
//! with GPU timestamps per pass. [`Renderer`] keeps its GPU state across
//! frames ([`renderer`], [`scene_gpu`], [`targets`]); a frame reads back
//! only what its caller asks for ([`Readback`]).

pub mod accumulate;
pub mod background;
pub mod capture;
pub mod frame_data;
pub mod layout;
pub mod passes;
pub mod probe;
pub mod renderer;
pub mod scene_gpu;
mod shaders;
pub mod shadow;
pub mod targets;
pub mod tonemap;

pub use crate::technique::Shadows;
pub use accumulate::{Accumulation, PixelFilter, render_accumulated};
pub use background::Background;
pub use renderer::{Present, Renderer, RendererStats};
pub use tonemap::Tonemap;

use crate::env::Environment;
use crate::gpu::GpuError;
use crate::methods::{
    self, AREA_METHODS, ENV_METHODS, ENV_PHONG_METHODS, NONE_ID, TEXTURED_METHODS,
};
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
}

impl Omissions {
    pub const ALL: Omissions = Omissions {
        specular: true,
        punctual_loop: true,
        light_culling: true,
        horizon_early_out: true,
    };
    pub const NONE: Omissions = Omissions {
        specular: false,
        punctual_loop: false,
        light_culling: false,
        horizon_early_out: false,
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
            tonemap: Tonemap::PbrNeutral,
            background: Background::default(),
            shadows: Shadows::parse_frame(crate::methods::defaults::VIEW_SHADOWS)
                .expect("the view's default shadows parse (technique tests)"),
            seed: 1,
            readback: Readback::ALL,
            omit: Omissions::ALL,
            accumulate: None,
            jitter: [0.0; 2],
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

/// The lighting-pass variant: the defines its shader is compiled with (ids
/// and parameter defines from the method registry, [`crate::methods`]).
/// The default: no area or environment method, every switch off.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub struct Variant {
    /// GPU id of the area method (`AREA_METHOD`).
    pub area: u32,
    /// The area method's parameter and the define it goes to (an auto
    /// method's budget).
    pub area_param: Option<(&'static str, usize)>,
    /// GPU id of the textured-light method (`TEXTURED_METHOD`; none
    /// unless the scene has a textured light).
    pub textured: u32,
    /// The textured method's parameter and its define.
    pub textured_param: Option<(&'static str, usize)>,
    /// GPU id of the environment method (`ENV_METHOD`).
    pub env: u32,
    /// The environment method's parameter and the define it goes to.
    pub env_param: Option<(&'static str, usize)>,
    /// GPU id of the glossy environment method (`ENV_PHONG_METHOD`).
    pub env_phong: u32,
    /// The glossy method's parameter and its define.
    pub env_phong_param: Option<(&'static str, usize)>,
    /// Cube face size of the environment (`CUBE_SIZE`; 1 without one).
    pub cube_size: usize,
    /// The scene has point lights (and area lighting is on).
    pub punctual_lights: bool,
    /// The shadow mode's GPU id (the `SHADOWS` define; off unless some
    /// light is shaded by a closed form or, ray-traced, the map's light is
    /// shaded).
    pub shadows: u32,
    /// Some material has a specular term (`SPECULAR`; 0 leaves the lobe
    /// integrals out).
    pub specular: bool,
    /// Some material emits (`EMISSIVE`; 0 leaves the emission attachment
    /// and its fetch out).
    pub emissive: bool,
    /// The per-pixel horizon early out (`HORIZON_EARLY_OUT`).
    pub early_out: bool,
    /// The display transform done in the lighting pass, which then writes
    /// the LDR image directly (`FUSED_TONEMAP`): when no HDR image is read
    /// back (PNG and window; an EXR keeps the separate pass).
    pub fused_tonemap: bool,
    /// The lighting pass also writes what it read (position, normal,
    /// albedo, specular) to the AOV targets (`AOV`): only when the frame
    /// reads the G-buffer back (EXR `--aov`, the tests).
    pub aov: bool,
    /// The lighting pass blends into the HDR image's running mean
    /// ([`RenderSettings::accumulate`]; pipeline state only, no define).
    pub accumulate: bool,
    /// The probe's entry point (`shaders/probe.frag`, `closedlight eval
    /// --gpu`, [`probe`]) in place of `lighting.frag`: per-pixel inputs in
    /// place of the G-buffer; it writes E, S or the environment's irradiance.
    pub probe: bool,
}

impl Variant {
    /// Only what the scene uses: no area code without lights, no
    /// environment code without a map, parameters of unused methods fixed.
    pub fn for_frame(
        scene: &Scene,
        env: Option<&Environment>,
        s: &RenderSettings,
    ) -> Result<Variant, RenderError> {
        let no_lights = scene.lights.is_empty() && scene.punctual_lights.is_empty();
        let shaded = s.area_method.filter(|_| !no_lights);
        let (area, area_param) = match shaded {
            None => (NONE_ID, None),
            Some(m) => area_part(m)?,
        };
        // The point baseline times the rectangles alone: no punctual lights, no shadows.
        let baseline = shaded.is_some_and(AreaMethod::is_baseline);
        // Textured rectangles: their own method, only when the scene has one
        // (the baseline takes them as points, untextured).
        let textured_lights = scene.lights.iter().any(|l| l.texture().is_some());
        let (textured, textured_param) = match s.textured_method {
            Some(m) if textured_lights && !baseline => textured_part(m)?,
            _ => (NONE_ID, None),
        };
        let lit = area != NONE_ID || textured != NONE_ID;
        let shadow_mode = s.shadows.mode().map_err(RenderError::Unsupported)?;
        let mut v = Variant {
            area,
            area_param,
            textured,
            textured_param,
            env: NONE_ID,
            env_param: None,
            env_phong: NONE_ID,
            env_phong_param: None,
            cube_size: 1,
            punctual_lights: area != NONE_ID
                && !baseline
                && (!scene.punctual_lights.is_empty() || !s.omit.punctual_loop),
            // `off` is the first mode, as `none` is every table's first.
            shadows: if lit && !baseline {
                shadow_mode
            } else {
                NONE_ID
            },
            specular: !s.omit.specular || scene.objects.iter().any(|o| o.material.has_specular()),
            emissive: scene.objects.iter().any(|o| o.material.has_emission()),
            early_out: s.omit.horizon_early_out,
            fused_tonemap: !s.readback.hdr && s.accumulate.is_none(),
            accumulate: s.accumulate.is_some(),
            aov: s.readback.gbuffer,
            probe: false,
        };
        if let (Some(m), Some(env)) = (s.env_method, env) {
            (v.env, v.env_param, v.cube_size) = env_variant(m, env)?;
        }
        // The glossy term needs a map and a specular material.
        if let (Some(m), Some(env), true) = (s.env_phong_method, env, v.specular) {
            (v.env_phong, v.env_phong_param) = env_phong_variant(m, env)?;
            v.cube_size = env.cube.size;
        }
        // Ray-traced shadows also shadow the environment's light, so a
        // frame lit by a map alone traces rays too (PCSS has no cube for it).
        if s.shadows.technique().traces_rays()
            && !baseline
            && (v.env != NONE_ID || v.env_phong != NONE_ID)
        {
            v.shadows = shadow_mode;
        }
        Ok(v)
    }

    /// A short description for debug names.
    pub fn label(&self) -> String {
        let name = |t: &'static [methods::Entry], id: u32| {
            t.iter()
                .filter(|e| e.gpu.is_some())
                .nth(id as usize)
                .map_or("?", |e| e.name)
        };
        let param = |p: Option<(&str, usize)>| p.map(|(_, v)| format!(":{v}")).unwrap_or_default();
        format!(
            "area={}{} textured={}{} env={}{} env-phong={}{}",
            name(AREA_METHODS, self.area),
            param(self.area_param),
            name(TEXTURED_METHODS, self.textured),
            param(self.textured_param),
            name(ENV_METHODS, self.env),
            param(self.env_param),
            name(ENV_PHONG_METHODS, self.env_phong),
            param(self.env_phong_param),
        )
    }

    /// The value of frame define `name` (`methods::table::FRAME_DEFINES`)
    /// in this variant; `None` for a name it does not know, which
    /// `every_frame_define_has_a_value` fails on.
    fn frame_define(&self, name: &str) -> Option<u32> {
        Some(match name {
            "CUBE_SIZE" => self.cube_size as u32,
            "POINT_LIGHTS" => self.punctual_lights as u32,
            "SHADOWS" => self.shadows,
            "SHADOW_SIZE" => shadow::SHADOW_SIZE,
            "SPECULAR" => self.specular as u32,
            "EMISSIVE" => self.emissive as u32,
            "HORIZON_EARLY_OUT" => self.early_out as u32,
            "FUSED_TONEMAP" => self.fused_tonemap as u32,
            "AOV" => self.aov as u32,
            _ => return None,
        })
    }

    /// The preprocessor defines of this variant: the three method ids, the
    /// methods' parameters, and every frame define.
    fn defines(&self) -> Vec<(String, String)> {
        let mut d = vec![
            ("AREA_METHOD".to_string(), self.area.to_string()),
            ("ENV_METHOD".to_string(), self.env.to_string()),
            ("ENV_PHONG_METHOD".to_string(), self.env_phong.to_string()),
            ("TEXTURED_METHOD".to_string(), self.textured.to_string()),
        ];
        for (name, value) in [
            self.area_param,
            self.env_param,
            self.env_phong_param,
            self.textured_param,
        ]
        .into_iter()
        .flatten()
        {
            d.push((name.to_string(), value.to_string()));
        }
        for f in methods::FRAME_DEFINES {
            let v = self.frame_define(f.name).unwrap_or(1);
            d.push((f.name.to_string(), v.to_string()));
        }
        d
    }
}

/// The area part of a variant: `m`'s GPU id and its parameter define and
/// value; refuses CPU-only methods and parameters the shader does not take.
pub(crate) fn area_part(m: AreaMethod) -> Result<GpuPart, RenderError> {
    gpu_part(AREA_METHODS, m.entry(), m.param(), &m.to_string(), None)
}

/// The textured part of a variant: `m`'s GPU id and its parameter.
pub(crate) fn textured_part(m: TexturedMethod) -> Result<GpuPart, RenderError> {
    gpu_part(TEXTURED_METHODS, m.entry(), m.param(), &m.to_string(), None)
}

/// A variant's environment id, parameter define and value, and face size.
type EnvPart = (u32, Option<(&'static str, usize)>, usize);

/// A method's GPU id and its parameter define and value.
type GpuPart = (u32, Option<(&'static str, usize)>);

/// The environment part of a variant: `m`'s GPU id, its parameter define
/// and value, and the cube's face size; refuses CPU-only methods and
/// parameters the shader does not take.
fn env_variant(m: EnvMethod, env: &Environment) -> Result<EnvPart, RenderError> {
    // env-auto renders as the method it chooses on this map.
    let m = env.resolve(m)?;
    let size = Some(env.cube.size);
    let (id, param) = gpu_part(ENV_METHODS, m.entry(), m.param(), &m.to_string(), size)?;
    Ok((id, param, env.cube.size))
}

/// The glossy environment part of a variant: `m`'s GPU id and parameter.
fn env_phong_variant(m: EnvPhongMethod, env: &Environment) -> Result<GpuPart, RenderError> {
    let size = Some(env.cube.size);
    gpu_part(
        ENV_PHONG_METHODS,
        m.entry(),
        m.param(),
        &m.to_string(),
        size,
    )
}

/// `entry`'s GPU id in `table` and its parameter's define and value, the
/// value checked against the shader's range and (`cube_size`, for the
/// environment's DCT) the cube's face size.
fn gpu_part(
    table: &[methods::Entry],
    entry: &methods::Entry,
    value: Option<usize>,
    spelled: &str,
    cube_size: Option<usize>,
) -> Result<GpuPart, RenderError> {
    let id = methods::gpu_id(table, entry.name)
        .filter(|_| entry.gpu.is_some_and(|g| !g.is_chosen()))
        .ok_or_else(|| {
            RenderError::Unsupported(format!(
                "{spelled} is CPU-only, or chosen per map; use it through `closedlight eval`"
            ))
        })?;
    let mut param = None;
    if let (Some(p), Some(value)) = (entry.param, value) {
        if value > p.gpu_max {
            return Err(RenderError::Unsupported(format!(
                "the GPU {} supports {} <= {}, got {value}",
                entry.name, p.symbol, p.gpu_max
            )));
        }
        if let Some(size) = cube_size.filter(|&size| p.cube_bounded && value > size) {
            return Err(RenderError::Unsupported(format!(
                "{spelled}: {} = {value} exceeds the cube face size {size}",
                p.symbol
            )));
        }
        param = Some((p.define, value));
    }
    Ok((id, param))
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

/// Per-pass GPU times in milliseconds (timestamp queries).
#[derive(Clone, Copy, Debug, Default, serde::Serialize)]
pub struct Timings {
    /// The shadow cubes (0 when no light casts shadows).
    pub shadow_ms: f64,
    pub gbuffer_ms: f64,
    pub lighting_ms: f64,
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
    pub timings: Option<Timings>,
    pub variant: Variant,
}

/// Refuses a frame the shaders cannot draw: non-integer shininess for an
/// integer-only method, a two-sided textured light, too many lights, an
/// image size out of range.
fn check_frame(scene: &Scene, s: &RenderSettings, variant: Variant) -> Result<(), RenderError> {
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
    use super::*;

    #[test]
    fn every_frame_define_has_a_value() {
        let v = Variant::default();
        for d in methods::FRAME_DEFINES {
            assert!(v.frame_define(d.name).is_some(), "{} has no value", d.name);
        }
        let names: Vec<String> = v.defines().into_iter().map(|(k, _)| k).collect();
        for d in methods::FRAME_DEFINES {
            assert!(names.iter().any(|n| n == d.name), "{}", d.name);
        }
    }
}
