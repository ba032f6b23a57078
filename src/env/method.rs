//! Environment methods: [`EnvMethod`] (named and parsed through the method
//! registry, [`crate::methods::table`]), the CPU evaluation of each
//! ([`Environment::prepare`], [`Prepared::eval`]) and the data each GPU form
//! reads ([`Environment::gpu_data`]). A new environment method adds its
//! variant and one arm in each match of this file.

use super::cubemap::sample_bilinear;
use super::dct::DctImage;
use super::{EnvError, Environment};
use crate::methods::{self, ENV_METHODS, Entry};
use crate::shading::env_dct::{DctTables, auto_keep, env_dct, env_dct_paper, env_dct_plain};
use crate::shading::env_reference::mc_env_cosine;
use crate::shading::env_sh::sh_irradiance;
use crate::shading::{DistanceModel, Estimate};
use glam::DVec3;
use std::fmt;
use std::str::FromStr;
use std::sync::Arc;

/// An environment method: how `E(n)` is computed.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum EnvMethod {
    /// Folded DCT, exact parts exact, residual truncated to `K x K`.
    Dct(usize),
    /// Folded DCT on every face, truncated (docs/math.md section 5.2).
    DctPlain(usize),
    /// The paper's constant-distance DCT model.
    DctPaper(DistanceModel, usize),
    /// `env-dct` over the coefficients an error budget `1e-P` keeps.
    DctAuto(usize),
    /// SH irradiance to order `L`.
    Sh(usize),
    /// Prefiltered irradiance cubemap of size `R`, bilinear.
    IrradianceMap(usize),
    /// Cosine-weighted Monte Carlo, `N` samples.
    Mc(usize),
    /// The exact texel sum over the cube.
    Reference,
    /// The exact texel sum over the source equirect.
    ReferenceSource,
}

impl EnvMethod {
    /// The method's registry name and parameter (see [`crate::methods::table`]).
    pub fn registry_name(&self) -> (&'static str, Option<usize>) {
        match *self {
            EnvMethod::Dct(k) => ("env-dct", Some(k)),
            EnvMethod::DctPlain(k) => ("env-dct-plain", Some(k)),
            EnvMethod::DctPaper(DistanceModel::Centre, k) => ("env-dct-paper-centre", Some(k)),
            EnvMethod::DctPaper(DistanceModel::Mean, k) => ("env-dct-paper-mean", Some(k)),
            EnvMethod::DctAuto(p) => ("env-dct-auto", Some(p)),
            EnvMethod::Sh(l) => ("env-sh", Some(l)),
            EnvMethod::IrradianceMap(r) => ("env-irradiance-map", Some(r)),
            EnvMethod::Mc(n) => ("env-mc", Some(n)),
            EnvMethod::Reference => ("env-reference", None),
            EnvMethod::ReferenceSource => ("env-reference-source", None),
        }
    }

    /// The inverse of [`EnvMethod::registry_name`] (for a name the registry
    /// parsed, so the parameter is present exactly when the entry has one).
    fn from_registry(name: &str, p: Option<usize>) -> EnvMethod {
        let k = p.unwrap_or(0);
        match name {
            "env-dct" => EnvMethod::Dct(k),
            "env-dct-plain" => EnvMethod::DctPlain(k),
            "env-dct-paper-centre" => EnvMethod::DctPaper(DistanceModel::Centre, k),
            "env-dct-paper-mean" => EnvMethod::DctPaper(DistanceModel::Mean, k),
            "env-dct-auto" => EnvMethod::DctAuto(k),
            "env-sh" => EnvMethod::Sh(k),
            "env-irradiance-map" => EnvMethod::IrradianceMap(k),
            "env-mc" => EnvMethod::Mc(k),
            "env-reference" => EnvMethod::Reference,
            "env-reference-source" => EnvMethod::ReferenceSource,
            other => unreachable!("registry entry {other} without an EnvMethod"),
        }
    }

    /// Its registry entry.
    pub fn entry(&self) -> &'static Entry {
        methods::find(ENV_METHODS, self.registry_name().0).expect("every EnvMethod is registered")
    }

    /// Parses a name the shader accepts (parameter within its GPU range).
    pub fn parse_gpu(s: &str) -> Result<EnvMethod, EnvError> {
        let (e, p) = methods::parse(ENV_METHODS, s, "environment method", true)
            .map_err(EnvError::Invalid)?;
        Ok(EnvMethod::from_registry(e.name, p))
    }
}

impl fmt::Display for EnvMethod {
    fn fmt(&self, f: &mut fmt::Formatter) -> fmt::Result {
        match self.registry_name() {
            (_, Some(p)) => write!(f, "{}", methods::spell(self.entry(), p)),
            (name, None) => write!(f, "{name}"),
        }
    }
}

/// Every CPU method name pattern, for error messages and `--help`.
pub fn env_method_names() -> String {
    methods::names(ENV_METHODS, false)
}

impl FromStr for EnvMethod {
    type Err = EnvError;
    fn from_str(s: &str) -> Result<Self, EnvError> {
        let (e, p) = methods::parse(ENV_METHODS, s, "environment method", false)
            .map_err(EnvError::Invalid)?;
        Ok(EnvMethod::from_registry(e.name, p))
    }
}

impl Environment {
    /// `E` averaged over all normals, per channel: `pi` times the map's
    /// solid-angle mean radiance (`sum_t L_t omega_t / 4`).
    pub fn mean_irradiance(&self) -> [f64; 3] {
        let c = &self.cube;
        std::array::from_fn(|ch| {
            c.texels
                .iter()
                .zip(&c.solid_angle)
                .map(|(t, w)| t[ch] * w)
                .sum::<f64>()
                / 4.0
        })
    }

    /// `env-dct-auto:1e-P`'s tables (docs/math.md section 5.5): the residual's
    /// coefficients, of all `M x M` per face, kept by [`auto_keep`] at
    /// `EPS = 1e-P`; with the kept count per face and the dropped bound per
    /// channel (at most `EPS` times [`Environment::mean_irradiance`]).
    pub fn dct_auto(&self, p: usize) -> (DctTables, [usize; 6], [f64; 3]) {
        let eps = 10f64.powi(-(p as i32));
        let (kept, dropped) = auto_keep(&self.residual_dct, self.mean_irradiance(), eps);
        let counts = std::array::from_fn(|f| kept[f].len());
        (
            DctTables::sparse(&self.residual_dct, &kept),
            counts,
            dropped,
        )
    }

    /// Readies `method` for evaluation: truncates coefficients, builds the
    /// irradiance map (once per size), checks parameters against `M`.
    pub fn prepare(&self, method: EnvMethod) -> Result<Prepared<'_>, EnvError> {
        let data = match method {
            EnvMethod::Dct(k) => {
                PreparedData::Coefficients(DctTables::new(&self.dct(DctImage::FoldedResidual, k)?))
            }
            EnvMethod::DctPlain(k) => {
                PreparedData::Coefficients(DctTables::new(&self.dct(DctImage::Folded, k)?))
            }
            EnvMethod::DctPaper(_, k) => {
                PreparedData::Coefficients(DctTables::new(&self.dct(DctImage::Radiance, k)?))
            }
            EnvMethod::DctAuto(p) => PreparedData::Coefficients(self.dct_auto(p).0),
            EnvMethod::IrradianceMap(r) => {
                PreparedData::Map(self.irradiance_map(r, &mut |_, _, _| {})?)
            }
            EnvMethod::ReferenceSource => PreparedData::Source(self.source_image()?),
            _ => PreparedData::None,
        };
        Ok(Prepared {
            env: self,
            method,
            data,
        })
    }

    /// `E(n)` by `method` (`n` need not be unit; it must be non-zero and
    /// finite). `seed` seeds Monte Carlo.
    pub fn evaluate(&self, method: EnvMethod, n: DVec3, seed: u64) -> Result<Estimate, EnvError> {
        self.prepare(method)?.eval(n, seed)
    }

    /// The data the lighting shader reads for `method` (its `env_data`
    /// buffer), as vec4s, in the layout its GLSL include expects.
    pub fn gpu_data(&self, method: EnvMethod) -> Result<Vec<[f32; 4]>, EnvError> {
        let env = self;
        let rgb = |v: &[[f64; 3]]| -> Vec<[f32; 4]> {
            v.iter()
                .map(|c| [c[0] as f32, c[1] as f32, c[2] as f32, 0.0])
                .collect()
        };
        let coeffs = |c| DctTables::new(&c).gpu_data();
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
            EnvMethod::DctAuto(p) => env.dct_auto(p).0.gpu_data_sparse(&env.exact),
            EnvMethod::Sh(l) => rgb(&crate::shading::env_sh::sh_irradiance_gpu_coefficients(
                &env.sh, l,
            )),
            EnvMethod::IrradianceMap(r) => rgb(&env.irradiance_map(r, &mut |_, _, _| {})?),
            EnvMethod::Mc(_) => rgb(&env.cube.texels),
            EnvMethod::Reference | EnvMethod::ReferenceSource => {
                return Err(EnvError::Invalid(format!("{method} is CPU-only")));
            }
        })
    }
}

enum PreparedData {
    None,
    Coefficients(DctTables),
    Map(Arc<Vec<[f64; 3]>>),
    Source(Arc<super::load::HdrImage>),
}

/// A method bound to an environment with its data ready (see [`Environment::prepare`]).
pub struct Prepared<'a> {
    env: &'a Environment,
    pub method: EnvMethod,
    data: PreparedData,
}

impl Prepared<'_> {
    /// `E(n)`; `n` must be finite and non-zero (it is normalised here).
    pub fn eval(&self, n: DVec3, seed: u64) -> Result<Estimate, EnvError> {
        let len = n.length();
        if !(len.is_finite() && len > 0.0) {
            return Err(EnvError::Invalid(format!(
                "normal must be finite and non-zero, got {n:?}"
            )));
        }
        Ok(self.eval_unit(n / len, seed))
    }

    /// `E(n)` for a unit `n` (unchecked).
    pub fn eval_unit(&self, n: DVec3, seed: u64) -> Estimate {
        let env = self.env;
        let rgb = match (self.method, &self.data) {
            (EnvMethod::Dct(_) | EnvMethod::DctAuto(_), PreparedData::Coefficients(c)) => {
                env_dct(n, c, &env.exact)
            }
            (EnvMethod::DctPlain(_), PreparedData::Coefficients(c)) => env_dct_plain(n, c),
            (EnvMethod::DctPaper(model, _), PreparedData::Coefficients(c)) => {
                let d_sq = match model {
                    DistanceModel::Centre => 1.0,
                    DistanceModel::Mean => 5.0 / 3.0,
                };
                env_dct_paper(n, c, d_sq)
            }
            (EnvMethod::Sh(l), _) => sh_irradiance(n, &env.sh, l),
            (EnvMethod::IrradianceMap(r), PreparedData::Map(map)) => sample_bilinear(r, map, n),
            (EnvMethod::Mc(count), _) => {
                let est = mc_env_cosine(n, &env.cube, count, seed);
                return Estimate {
                    rgb: est.map(|e| e.mean),
                    stderr: Some(est.map(|e| e.stderr)),
                };
            }
            (EnvMethod::Reference, _) => env.reference(n),
            (EnvMethod::ReferenceSource, PreparedData::Source(img)) => {
                super::source::source_irradiance(img, n)
            }
            _ => unreachable!("prepare() pairs every method with its data"),
        };
        // A truncated expansion (DCT, SH) can ring below zero where the map
        // is dark; irradiance cannot (docs/math.md section 6). The shader
        // clamps the same way.
        Estimate {
            rgb: rgb.map(|x| x.max(0.0)),
            stderr: None,
        }
    }
}
