//! The deferred renderer: a G-buffer pass (world position, normal, albedo,
//! specular + shininess, depth), a fullscreen lighting pass compiled for
//! exactly the methods and parameters a frame uses, and a tonemap pass,
//! with GPU timestamps per pass. [`Renderer`] keeps its GPU state across
//! frames ([`renderer`], [`scene_gpu`], [`targets`]); a frame reads back
//! only what its caller asks for ([`Readback`]).

pub mod capture;
pub mod cli;
pub mod layout;
pub mod renderer;
pub mod scene_gpu;
pub mod targets;

pub use renderer::{Present, Renderer};

use crate::env::{EnvMethod, Environment};
use crate::gpu::GpuError;
use crate::scene::Scene;
use crate::shading::env_dct::FaceCoefficients;
use crate::shading::{AreaMethod, DistanceModel};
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
    /// Closed-form area method (`None`: area lights off).
    pub area_method: Option<AreaMethod>,
    /// Environment method (`None`: environment off).
    pub env_method: Option<EnvMethod>,
    /// Tonemap exposure (PNG only).
    pub exposure: f32,
    /// Monte Carlo seed.
    pub seed: u32,
    /// Timing baseline: shade each light as a point light at its centre
    /// (`I = L A`) instead of `area_method`.
    pub point_baseline: bool,
    /// What the frame copies back to the CPU.
    pub readback: Readback,
}

impl Default for RenderSettings {
    /// 64x64, no area or environment method, exposure 1, seed 1, everything read back.
    fn default() -> Self {
        RenderSettings {
            width: 64,
            height: 64,
            area_method: None,
            env_method: None,
            exposure: 1.0,
            seed: 1,
            point_baseline: false,
            readback: Readback::ALL,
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
    /// Position, normal, albedo, specular (EXR AOVs, the oracle in tests).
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

/// The lighting-pass variant: the defines its shader is compiled with.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Variant {
    pub area: u32,
    pub env: u32,
    pub dct_k: usize,
    pub sh_order: usize,
    pub irr_size: usize,
    pub mc_n: usize,
    pub cube_size: usize,
    /// The scene has point lights (and area lighting is on).
    pub point_lights: bool,
}

impl Variant {
    /// Only what the scene uses: no area code without lights, no
    /// environment code without a map, parameters of unused methods fixed.
    pub fn for_frame(
        scene: &Scene,
        env: Option<&Environment>,
        s: &RenderSettings,
    ) -> Result<Variant, RenderError> {
        let no_lights = scene.lights.is_empty() && scene.point_lights.is_empty();
        let area = match (s.area_method, no_lights) {
            _ if s.point_baseline && !no_lights => AREA_POINT,
            (None, _) | (_, true) => AREA_NONE,
            (Some(m), false) => match m {
                AreaMethod::LambertExact => AREA_LAMBERT_EXACT,
                AreaMethod::LambertPaper(DistanceModel::Centre) => AREA_LAMBERT_PAPER_CENTRE,
                AreaMethod::LambertPaper(DistanceModel::Mean) => AREA_LAMBERT_PAPER_MEAN,
                AreaMethod::PhongExact => AREA_PHONG_EXACT,
                AreaMethod::PhongPaperStable(DistanceModel::Centre) => {
                    AREA_PHONG_PAPER_STABLE_CENTRE
                }
                AreaMethod::PhongPaperStable(DistanceModel::Mean) => AREA_PHONG_PAPER_STABLE_MEAN,
                AreaMethod::PhongPaperTrinomial(DistanceModel::Centre) => {
                    AREA_PHONG_PAPER_TRINOMIAL_CENTRE
                }
                AreaMethod::PhongPaperTrinomial(DistanceModel::Mean) => {
                    AREA_PHONG_PAPER_TRINOMIAL_MEAN
                }
                m => {
                    return Err(RenderError::Unsupported(format!(
                        "area method {m} has no GPU implementation (Monte Carlo area methods are CPU-only)"
                    )));
                }
            },
        };
        let mut v = Variant {
            area,
            env: ENV_NONE,
            dct_k: 1,
            sh_order: 0,
            irr_size: 1,
            mc_n: 1,
            cube_size: 1,
            point_lights: area != AREA_NONE && area != AREA_POINT && !scene.point_lights.is_empty(),
        };
        if let (Some(m), Some(env)) = (s.env_method, env) {
            let size = env.cube.size;
            match m {
                EnvMethod::Dct(k) => (v.env, v.dct_k) = (ENV_DCT, k),
                EnvMethod::DctPlain(k) => (v.env, v.dct_k) = (ENV_DCT_PAPER_CENTRE, k),
                EnvMethod::DctPaper(DistanceModel::Centre, k) => (v.env, v.dct_k) = (ENV_DCT_PAPER_CENTRE, k),
                EnvMethod::DctPaper(DistanceModel::Mean, k) => (v.env, v.dct_k) = (ENV_DCT_PAPER_MEAN, k),
                EnvMethod::Sh(l) => (v.env, v.sh_order) = (ENV_SH, l),
                EnvMethod::IrradianceMap(r) => (v.env, v.irr_size) = (ENV_IRRADIANCE_MAP, r),
                EnvMethod::Mc(n) => (v.env, v.mc_n, v.cube_size) = (ENV_MC, n, size),
                EnvMethod::Reference => return Err(RenderError::Unsupported("env-reference is CPU-only (the exact texel sum); use it through `closedlight eval`".into())),
            }
            if v.dct_k > size {
                return Err(RenderError::Unsupported(format!(
                    "DCT truncation K={} exceeds the cube face size {size}",
                    v.dct_k
                )));
            }
            if v.dct_k > 16 {
                return Err(RenderError::Unsupported(format!(
                    "the GPU DCT supports K <= 16, got {}",
                    v.dct_k
                )));
            }
        }
        Ok(v)
    }

    /// A short description for debug names.
    pub fn label(&self) -> String {
        format!(
            "area={} env={} K={} L={} R={} N={}",
            self.area, self.env, self.dct_k, self.sh_order, self.irr_size, self.mc_n
        )
    }

    fn defines(&self) -> Vec<(String, String)> {
        [
            ("AREA_METHOD", self.area as usize),
            ("ENV_METHOD", self.env as usize),
            ("DCT_K", self.dct_k),
            ("SH_ORDER", self.sh_order),
            ("IRR_SIZE", self.irr_size),
            ("MC_N", self.mc_n),
            ("CUBE_SIZE", self.cube_size),
            ("POINT_LIGHTS", self.point_lights as usize),
        ]
        .iter()
        .map(|(k, v)| (k.to_string(), v.to_string()))
        .collect()
    }
}

/// Per-pass GPU times in milliseconds (timestamp queries).
#[derive(Clone, Copy, Debug, Default, serde::Serialize)]
pub struct Timings {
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
    /// Linear HDR radiance (alpha 0 for background).
    pub beauty: Vec<[f32; 4]>,
    /// Tonemapped sRGB, 8 bits.
    pub ldr: Vec<[u8; 4]>,
    pub position: Vec<[f32; 4]>,
    pub normal: Vec<[f32; 4]>,
    pub albedo: Vec<[f32; 4]>,
    /// Specular colour and shininess (w).
    pub specular: Vec<[f32; 4]>,
    pub timings: Option<Timings>,
    pub variant: Variant,
}

/// The environment data the lighting variant reads (`env_data`), as vec4s.
pub fn env_buffer_data(env: &Environment, method: EnvMethod) -> Result<Vec<[f32; 4]>, RenderError> {
    let rgb = |v: &[[f64; 3]]| -> Vec<[f32; 4]> {
        v.iter()
            .map(|c| [c[0] as f32, c[1] as f32, c[2] as f32, 0.0])
            .collect()
    };
    let coeffs = |c: FaceCoefficients| rgb(&c.c);
    use crate::env::dct::DctImage;
    Ok(match method {
        EnvMethod::Dct(k) => {
            let mut data = coeffs(env.dct(DctImage::FoldedResidual, k)?);
            data.extend(rgb(&env.exact.mean));
            for face in 0..6 {
                for ch in 0..3 {
                    let m = env.exact.moment[face][ch];
                    data.push([m.x as f32, m.y as f32, m.z as f32, 0.0]);
                }
            }
            data
        }
        EnvMethod::DctPlain(k) => {
            // env_dct_paper with d = 1 on the folded coefficients is the plain folded sum.
            coeffs(env.dct(DctImage::Folded, k)?)
        }
        EnvMethod::DctPaper(_, k) => coeffs(env.dct(DctImage::Radiance, k)?),
        EnvMethod::Sh(l) => rgb(&crate::shading::env_sh::sh_irradiance_gpu_coefficients(
            &env.sh, l,
        )),
        EnvMethod::IrradianceMap(r) => rgb(&env.irradiance_map(r, &mut |_, _, _| {})?),
        EnvMethod::Mc(_) => rgb(&env.cube.texels),
        EnvMethod::Reference => {
            return Err(RenderError::Unsupported("env-reference is CPU-only".into()));
        }
    })
}

/// Refuses a frame the shaders cannot draw: non-integer shininess for an
/// integer-only method, too many lights, an image size out of range.
fn check_frame(scene: &Scene, s: &RenderSettings, variant: Variant) -> Result<(), RenderError> {
    if matches!(
        variant.area,
        AREA_PHONG_EXACT | AREA_PHONG_PAPER_TRINOMIAL_CENTRE | AREA_PHONG_PAPER_TRINOMIAL_MEAN
    ) {
        for o in &scene.objects {
            if o.material.shininess.fract() != 0.0 {
                return Err(RenderError::Unsupported(format!(
                    "{}: shininess {} is not an integer, which {} needs",
                    o.name,
                    o.material.shininess,
                    s.area_method.map(|m| m.to_string()).unwrap_or_default()
                )));
            }
        }
    }
    let light_count = scene.lights.len() + scene.point_lights.len();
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
