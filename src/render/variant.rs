//! The lighting-pass [`Variant`]: the defines `shaders/lighting.frag` is
//! compiled with for one frame, chosen from the scene and its settings so
//! that a frame runs only the code it uses.

use super::{RenderError, RenderSettings, shadow};
use crate::env::Environment;
use crate::methods::{
    self, AREA_METHODS, ENV_METHODS, ENV_PHONG_METHODS, NONE_ID, TEXTURED_METHODS,
};
use crate::scene::Scene;
use crate::technique::{AreaMethod, EnvMethod, EnvPhongMethod, TexturedMethod};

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
    /// The exact shaders' near-plane forms (`PLANAR_FORMS`): some object
    /// comes near a rectangle light's plane, or the omission is off.
    pub planar: bool,
    /// The display transform done in the lighting pass, which then writes
    /// the LDR image directly (`FUSED_TONEMAP`): when no HDR image is read
    /// back (PNG and window; an EXR keeps the separate pass).
    pub fused_tonemap: bool,
    /// The lighting pass also writes what it read (position, normal,
    /// albedo, specular) to the AOV targets (`AOV`): only when the frame
    /// reads the G-buffer back (EXR `--aov`, the tests).
    pub aov: bool,
    /// The lighting pass writes the pair the denoiser filters
    /// (`DENOISE`; ray-traced shadows with [`RenderSettings::denoise`]
    /// on), its image into the denoiser's input instead of the HDR target.
    pub denoise: bool,
    /// Which of an area budget's three light loops the lighting pass has
    /// (`AREA_LOOPS`: bit 0 the lights exact at every pixel, 1 those by the
    /// paper's model, 2 those each pixel or record decides; docs/math.md
    /// section 15.1). Set per frame from the lights' choices
    /// ([`super::in_loop_order`]), so that a frame compiles no loop it
    /// leaves empty: lavapipe runs an empty loop's body once with every
    /// lane masked off, which cost a two-light frame 1.6x its exact
    /// method's lighting pass. 0 for every other method.
    pub area_loops: u32,
    /// The lighting pass blends into the HDR image's running mean
    /// ([`RenderSettings::accumulate`]; pipeline state only, no define).
    pub accumulate: bool,
    /// The probe's entry point (`shaders/probe.frag`, `closedlight eval
    /// --gpu`, [`probe`]) in place of `lighting.frag`: per-pixel inputs in
    /// place of the G-buffer; it writes E, S or the environment's irradiance.
    pub probe: bool,
}

/// Whether some object's box comes near a rectangle light's plane
/// ([`super::near_light_planes`]).
fn near_planes(scene: &Scene) -> bool {
    let bounds: Vec<_> = scene
        .objects
        .iter()
        .filter_map(|o| super::scene_gpu::mesh_bounds(&o.mesh))
        .collect();
    super::near_light_planes(&scene.lights, &bounds)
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
            planar: !s.omit.planar_forms || near_planes(scene),
            fused_tonemap: !s.readback.hdr && s.accumulate.is_none(),
            accumulate: s.accumulate.is_some(),
            aov: s.readback.gbuffer,
            denoise: false,
            area_loops: 0,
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
        // The denoiser filters what rays shadow, in HDR.
        if s.denoise.levels() > 0 && crate::technique::shadows::by_id(v.shadows).traces_rays() {
            v.denoise = true;
            v.fused_tonemap = false;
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
            "PLANAR_FORMS" => self.planar as u32,
            "FUSED_TONEMAP" => self.fused_tonemap as u32,
            "AOV" => self.aov as u32,
            "DENOISE" => self.denoise as u32,
            "AREA_LOOPS" => self.area_loops,
            _ => return None,
        })
    }

    /// The preprocessor defines of this variant: the three method ids, the
    /// methods' parameters, and every frame define.
    pub(super) fn defines(&self) -> Vec<(String, String)> {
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
pub(super) fn env_variant(m: EnvMethod, env: &Environment) -> Result<EnvPart, RenderError> {
    // env-auto renders as the method it chooses on this map.
    let m = env.resolve(m)?;
    let size = Some(env.cube.size);
    let (id, param) = gpu_part(ENV_METHODS, m.entry(), m.param(), &m.to_string(), size)?;
    Ok((id, param, env.cube.size))
}

/// The glossy environment part of a variant: `m`'s GPU id and parameter.
pub(super) fn env_phong_variant(
    m: EnvPhongMethod,
    env: &Environment,
) -> Result<GpuPart, RenderError> {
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
