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
//! - [`moments`], [`clip`], [`quadrature`]: shared machinery.
//!
//! The entry point for callers is [`evaluate_area`], which applies the light's
//! intensity (and its second face, if two-sided) to a method's mean kernel.

pub use crate::geometry::{clip, real};

pub mod area_lambert;
pub mod area_phong;
pub mod env_dct;
pub mod env_reference;
pub mod env_sh;
pub mod light;
pub mod moments;
pub mod monte_carlo;
pub mod point_light;
pub mod quadrature;
pub mod shade;

pub use area_lambert::DistanceModel;
pub use light::{Emitter, LightError, LightGeom, LightShape};
pub use real::{Real, V3};

use crate::rng::Rng;
use glam::DVec3;
use monte_carlo::{Integrand, McEstimate};
use std::fmt;
use std::str::FromStr;
use thiserror::Error;

/// A way of evaluating a rectangle light's `E` or `S`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum AreaMethod {
    LambertExact,
    LambertPaper(DistanceModel),
    PhongExact,
    PhongPaperTrinomial(DistanceModel),
    PhongPaperStable(DistanceModel),
    /// Monte Carlo, uniform on the light's area, `N` samples.
    McArea(usize),
    /// Monte Carlo, uniform in the light's solid angle, `N` samples.
    McSolidAngle(usize),
}

/// Every closed-form method (an area method of the registry with both a
/// CPU twin and a GPU form), in registry order: the reports' rows.
pub fn closed_form_methods() -> Vec<AreaMethod> {
    crate::methods::AREA_METHODS
        .iter()
        .filter(|e| e.cpu && e.gpu.is_some())
        .map(|e| e.name.parse().expect("registry names parse"))
        .collect()
}

impl AreaMethod {
    /// Whether the method computes the lobe integral `S` (needs `r`, `shininess`).
    pub fn is_phong(&self) -> bool {
        matches!(
            self,
            AreaMethod::PhongExact
                | AreaMethod::PhongPaperTrinomial(_)
                | AreaMethod::PhongPaperStable(_)
        )
    }
    /// Whether the method is a Monte Carlo estimator (integrand chosen by the lobe).
    pub fn is_monte_carlo(&self) -> bool {
        matches!(self, AreaMethod::McArea(_) | AreaMethod::McSolidAngle(_))
    }
}

impl AreaMethod {
    /// The method's registry name and parameter (see [`crate::methods::table`]).
    pub fn registry_name(&self) -> (&'static str, Option<usize>) {
        use DistanceModel::{Centre, Mean};
        match *self {
            AreaMethod::LambertExact => ("lambert-exact", None),
            AreaMethod::LambertPaper(Centre) => ("lambert-paper-centre", None),
            AreaMethod::LambertPaper(Mean) => ("lambert-paper-mean", None),
            AreaMethod::PhongExact => ("phong-exact", None),
            AreaMethod::PhongPaperTrinomial(Centre) => ("phong-paper-trinomial-centre", None),
            AreaMethod::PhongPaperTrinomial(Mean) => ("phong-paper-trinomial-mean", None),
            AreaMethod::PhongPaperStable(Centre) => ("phong-paper-stable-centre", None),
            AreaMethod::PhongPaperStable(Mean) => ("phong-paper-stable-mean", None),
            AreaMethod::McArea(n) => ("mc-area", Some(n)),
            AreaMethod::McSolidAngle(n) => ("mc-solid-angle", Some(n)),
        }
    }

    /// The inverse of [`AreaMethod::registry_name`] for a parsed entry.
    fn from_registry(name: &str, p: Option<usize>) -> AreaMethod {
        use DistanceModel::{Centre, Mean};
        let n = p.unwrap_or(0);
        match name {
            "lambert-exact" => AreaMethod::LambertExact,
            "lambert-paper-centre" => AreaMethod::LambertPaper(Centre),
            "lambert-paper-mean" => AreaMethod::LambertPaper(Mean),
            "phong-exact" => AreaMethod::PhongExact,
            "phong-paper-trinomial-centre" => AreaMethod::PhongPaperTrinomial(Centre),
            "phong-paper-trinomial-mean" => AreaMethod::PhongPaperTrinomial(Mean),
            "phong-paper-stable-centre" => AreaMethod::PhongPaperStable(Centre),
            "phong-paper-stable-mean" => AreaMethod::PhongPaperStable(Mean),
            "mc-area" => AreaMethod::McArea(n),
            "mc-solid-angle" => AreaMethod::McSolidAngle(n),
            other => unreachable!("registry entry {other} without an AreaMethod"),
        }
    }

    /// Its registry entry.
    pub fn entry(&self) -> &'static crate::methods::Entry {
        crate::methods::find(crate::methods::AREA_METHODS, self.registry_name().0)
            .expect("every AreaMethod is registered")
    }

    /// Whether the method takes only integer shininess.
    pub fn needs_integer_shininess(&self) -> bool {
        matches!(
            self,
            AreaMethod::PhongExact | AreaMethod::PhongPaperTrinomial(_)
        )
    }
}

impl fmt::Display for AreaMethod {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.registry_name() {
            (name, Some(n)) => write!(f, "{name}:{n}"),
            (name, None) => write!(f, "{name}"),
        }
    }
}

impl FromStr for AreaMethod {
    type Err = ShadingError;
    fn from_str(s: &str) -> Result<Self, ShadingError> {
        let (e, p) = crate::methods::parse(crate::methods::AREA_METHODS, s, "method", false)
            .map_err(ShadingError::Invalid)?;
        Ok(AreaMethod::from_registry(e.name, p))
    }
}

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

fn integer_shininess(method: AreaMethod, s: f64, max: f64) -> Result<u32, ShadingError> {
    if s.fract() != 0.0 || s > max {
        return Err(ShadingError::Invalid(format!(
            "{method} needs an integer shininess <= {max}, got {s}"
        )));
    }
    Ok(s as u32)
}

/// The checks [`evaluate_area`] makes before it evaluates, shared with the
/// GPU's `eval --gpu`: `p` finite, `n` and `r` non-zero and finite (returned
/// normalized), shininess finite and non-negative, a lobe for Phong
/// methods, and an integer shininess where the method needs one.
pub fn check_area_inputs(
    method: AreaMethod,
    p: DVec3,
    n: DVec3,
    lobe: Option<Lobe>,
) -> Result<(DVec3, Option<Lobe>), ShadingError> {
    if !p.is_finite() {
        return Err(ShadingError::Invalid(format!(
            "p must be finite, got {:?}",
            p.to_array()
        )));
    }
    let n = unit("n", n)?;
    let lobe = match lobe {
        Some(l) => {
            if !(l.shininess.is_finite() && l.shininess >= 0.0) {
                return Err(ShadingError::Invalid(format!(
                    "shininess must be finite and >= 0, got {}",
                    l.shininess
                )));
            }
            Some(Lobe {
                r: unit("r", l.r)?,
                shininess: l.shininess,
            })
        }
        None => None,
    };
    if method.is_phong() && lobe.is_none() {
        return Err(ShadingError::Invalid(format!(
            "{method} needs \"r\" and \"shininess\""
        )));
    }
    if let Some(l) = lobe {
        match method {
            AreaMethod::PhongExact => {
                integer_shininess(method, l.shininess, 1e6)?;
            }
            AreaMethod::PhongPaperTrinomial(_) => {
                integer_shininess(
                    method,
                    l.shininess,
                    area_phong::TRINOMIAL_MAX_SHININESS as f64,
                )?;
            }
            _ => {}
        }
    }
    Ok((n, lobe))
}

/// Evaluates `method` for `light` at `p` with normal `n`: the irradiance `E`
/// for Lambert methods, the lobe integral `S` for Phong methods, and for Monte
/// Carlo whichever `lobe` selects (`S` if given, else `E`). Directions are
/// normalized; `seed` only affects Monte Carlo.
pub fn evaluate_area(
    method: AreaMethod,
    light: &Emitter,
    p: DVec3,
    n: DVec3,
    lobe: Option<Lobe>,
    seed: u64,
) -> Result<Estimate, ShadingError> {
    let (n, lobe) = check_area_inputs(method, p, n, lobe)?;
    let (pv, nv) = (V3::from_d(p), V3::from_d(n));
    // Only read by the Phong methods, which were checked above to have a lobe.
    let l = lobe.unwrap_or(Lobe {
        r: n,
        shininess: 0.0,
    });
    let closed = |g: &dyn Fn(&LightGeom<f64>) -> f64| Estimate {
        rgb: light.apply(g),
        stderr: None,
    };
    Ok(match method {
        AreaMethod::LambertExact => closed(&|g| area_lambert::lambert_exact(g, pv, nv)),
        AreaMethod::LambertPaper(m) => closed(&|g| area_lambert::lambert_paper(g, pv, nv, m)),
        AreaMethod::PhongExact => {
            let s = integer_shininess(method, l.shininess, 1e6)?;
            let r = V3::from_d(l.r);
            closed(&|g| area_phong::phong_exact(g, pv, nv, r, s))
        }
        AreaMethod::PhongPaperTrinomial(m) => {
            let s = integer_shininess(
                method,
                l.shininess,
                area_phong::TRINOMIAL_MAX_SHININESS as f64,
            )?;
            let r = V3::from_d(l.r);
            closed(&|g| area_phong::phong_paper_trinomial(g, pv, nv, r, s, m))
        }
        AreaMethod::PhongPaperStable(m) => {
            let r = V3::from_d(l.r);
            closed(&|g| area_phong::phong_paper_stable(g, pv, nv, r, l.shininess, m))
        }
        AreaMethod::McArea(samples) | AreaMethod::McSolidAngle(samples) => {
            let f = match lobe {
                Some(l) => Integrand::Lobe {
                    r: l.r,
                    shininess: l.shininess,
                },
                None => Integrand::Irradiance,
            };
            let mut rng = Rng::new(seed);
            let run = |g: &LightGeom<f64>, rng: &mut Rng| -> McEstimate {
                if matches!(method, AreaMethod::McArea(_)) {
                    monte_carlo::mc_area(g, p, n, &f, samples, rng)
                } else {
                    monte_carlo::mc_solid_angle(g, p, n, &f, samples, rng)
                }
            };
            let geom = light.geom::<f64>();
            let mut est = run(&geom, &mut rng);
            if light.is_two_sided() {
                let back = run(&geom.flipped(), &mut rng);
                est = McEstimate {
                    mean: est.mean + back.mean,
                    stderr: est.stderr.hypot(back.stderr),
                };
            }
            let i = light.intensity();
            Estimate {
                rgb: i.map(|x| x * est.mean),
                stderr: Some(i.map(|x| x * est.stderr)),
            }
        }
    })
}
