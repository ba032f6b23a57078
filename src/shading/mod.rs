//! The f64 reference ("oracle") of every shading method the renderer runs,
//! generic over the float type so each also runs in f32 on the CPU.
//!
//! Modules, one per lighting model (each GLSL include in `shaders/inc/` will
//! carry the same function names):
//!
//! - [`area_lambert`]: irradiance from a rectangle light: the paper's model
//!   (`lambert_paper`, centre or mean distance) and exact (`lambert_exact`).
//! - [`area_phong`]: the Phong-like lobe integral: the paper's model by its
//!   trinomial expansion (`phong_paper_trinomial`) and stably
//!   (`phong_paper_stable`), and exact (`phong_exact`, Arvo's recurrence).
//! - [`monte_carlo`]: unbiased estimators of the same integrals.
//! - [`env_dct`]: the DCT cube-face integral `J_ij` and environment
//!   irradiance by the paper's model and the folded variants.
//! - [`env_sh`]: spherical-harmonics irradiance (Ramamoorthi-Hanrahan).
//! - [`env_reference`]: the exact texel-sum ground truth and cosine-weighted
//!   Monte Carlo for environments.
//! - [`shade`]: the composition of a pixel's outgoing radiance (the twin of
//!   `lighting.frag`'s last line).
//! - [`error_bounds`]: a priori bounds on the cheap irradiance forms'
//!   relative error against the exact `E`.
//! - [`moments`], [`clip`], [`quadrature`]: shared machinery.
//! - [`cases`]: the light configurations the area methods are measured on.
//!
//! Which function a method calls, and how a light's intensity and second
//! face apply to it, is the method's technique's (`crate::technique`).

pub use crate::geometry::{clip, real};

pub mod area_lambert;
pub mod area_phong;
pub mod area_planar;
pub mod area_textured;
pub mod cases;
pub mod env_dct;
pub mod env_phong;
pub mod env_reference;
pub mod env_sh;
pub mod error_bounds;
pub mod light;
pub mod light_texture;
pub mod lobe_cutoff;
pub mod ltc;
pub mod ltc_fit;
pub mod moments;
pub mod monte_carlo;
pub mod phong_planar;
pub mod point_light;
pub mod quadrature;
pub mod shade;

pub use area_lambert::DistanceModel;
pub use light::{Emitter, LightError, LightGeom, LightShape};
pub use real::{Real, V3};

use glam::DVec3;
use thiserror::Error;

/// Why an evaluation was refused.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum ShadingError {
    #[error("{0}")]
    Invalid(String),
    #[error(transparent)]
    Light(#[from] LightError),
}

/// The Phong lobe: unit mirror direction and shininess.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Lobe {
    pub r: DVec3,
    pub shininess: f64,
}

/// A method's result: RGB, and for Monte Carlo the standard error per channel.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Estimate {
    pub rgb: [f64; 3],
    pub stderr: Option<[f64; 3]>,
}

/// Normalizes a direction argument, refusing zero or non-finite vectors.
pub fn unit(name: &str, v: DVec3) -> Result<DVec3, ShadingError> {
    let l = v.length();
    if !(l.is_finite() && l > 0.0 && v.is_finite()) {
        return Err(ShadingError::Invalid(format!(
            "{name} must be a finite non-zero vector, got {:?}",
            v.to_array()
        )));
    }
    Ok(v / l)
}
