//! Glossy environment techniques: `S_env(n, R, s)`, the Phong lobe under
//! the map (docs/math.md section 14). Each method of the registry's
//! `ENV_PHONG_METHODS` (but the frame setting `none`) is one
//! [`EnvPhongTechnique`] in its own file here; [`TECHNIQUES`] lists them
//! and [`EnvPhongMethod`] is the handle, resolved in one place,
//! [`EnvPhongMethod::technique`]. Every glossy method's reference is
//! `env-phong-reference`.

mod blocks;
mod monte_carlo;
mod prefiltered;
pub use prefiltered::bake_on;
mod reference;
mod reference_source;
mod sh;

use super::{data, handle};
use crate::env::{EnvError, Environment};
use crate::methods::{self, ENV_PHONG_METHODS, Entry};
use crate::shading::Estimate;
use crate::shading::env_phong::lobe_exponent;
use glam::DVec3;

/// `S_env(n, R, s)` for unit `n`, `R` and the integer shininess `s`, with
/// its data bound; the `u64` seeds Monte Carlo.
pub type LobeEval<'a> = Box<dyn Fn(DVec3, DVec3, u32, u64) -> Estimate + Send + Sync + 'a>;

/// The prefix of every glossy method's name; `render --env-phong-method`
/// takes the names without it (`blocks:8`).
pub const PREFIX: &str = "env-phong-";

/// One glossy environment method. No defaults.
pub trait EnvPhongTechnique: Sync {
    /// Its registry name (`methods::table::ENV_PHONG_METHODS`).
    fn name(&self) -> &'static str;
    /// The handle of this technique with the parameter the registry parsed.
    fn method(&self, param: Option<usize>) -> EnvPhongMethod;
    /// Readies `S_env` on `env` (builds what it reads, checks the parameter).
    fn prepare<'a>(
        &self,
        env: &'a Environment,
        param: Option<usize>,
    ) -> Result<LobeEval<'a>, EnvError>;
    /// What its GLSL function reads from `env_data` (after the diffuse
    /// method's data), as vec4s; an error for a CPU-only method.
    fn gpu_data(&self, env: &Environment, param: Option<usize>) -> Result<Vec<[f32; 4]>, EnvError>;
    /// The parameters `report gpu-stiff` sweeps (empty for a CPU-only method).
    fn stiff_params(&self) -> &'static [usize];
    /// Whether it is a Monte Carlo estimator.
    fn is_monte_carlo(&self) -> bool;
    /// Whether it clips the lobe by the horizon `n.w >= 0` (the reference
    /// does; prefiltering and SH cannot: they know `R` only).
    fn clips_horizon(&self) -> bool;
    /// Why the driver named `device` (the Vulkan device name) renders it
    /// wrong at `param`, if it does.
    fn driver_limit(&self, _param: Option<usize>, _device: &str) -> Option<String> {
        None
    }
    /// The map's tables it reads that the GPU's passes can make (as
    /// [`crate::technique::env::EnvTechnique::tables`]).
    fn tables(&self) -> crate::technique::env::EnvTables {
        crate::technique::env::EnvTables::Neither
    }
}

/// Every glossy technique.
pub static TECHNIQUES: &[&dyn EnvPhongTechnique] = &[
    &prefiltered::Prefiltered,
    &blocks::Blocks,
    &sh::Sh,
    &monte_carlo::MonteCarlo,
    &reference::Reference,
    &reference_source::ReferenceSource,
];

/// The technique named `name`.
pub fn find(name: &str) -> Option<&'static dyn EnvPhongTechnique> {
    TECHNIQUES.iter().copied().find(|t| t.name() == name)
}

/// A glossy environment method (a technique's handle).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum EnvPhongMethod {
    /// Lobe-prefiltered cubes up to `R x R` per face.
    Prefiltered(usize),
    /// The faces as `K x K` blocks by the exact closed form.
    Blocks(usize),
    /// Spherical harmonics to order `L` with the lobe's zonal factors.
    Sh(usize),
    /// Lobe-importance Monte Carlo, `N` samples.
    Mc(usize),
    /// The exact texel sum over the cube.
    Reference,
    /// The texel sum over the source equirect's own texels.
    ReferenceSource,
}

impl EnvPhongMethod {
    /// The technique this handle names: the one place a handle is matched.
    pub fn technique(self) -> &'static dyn EnvPhongTechnique {
        match self {
            EnvPhongMethod::Prefiltered(_) => &prefiltered::Prefiltered,
            EnvPhongMethod::Blocks(_) => &blocks::Blocks,
            EnvPhongMethod::Sh(_) => &sh::Sh,
            EnvPhongMethod::Mc(_) => &monte_carlo::MonteCarlo,
            EnvPhongMethod::Reference => &reference::Reference,
            EnvPhongMethod::ReferenceSource => &reference_source::ReferenceSource,
        }
    }

    /// An error where the driver named `device` would render it wrong
    /// (a frame that is silently wrong is refused, not drawn).
    pub fn check_driver(self, device: &str) -> Result<(), String> {
        match self.technique().driver_limit(self.param(), device) {
            Some(why) => Err(format!("{self} on {device}: {why}")),
            None => Ok(()),
        }
    }

    /// Its reference: the exact sum over the cube's texels (every
    /// method's, Monte Carlo's too).
    pub fn reference(self) -> EnvPhongMethod {
        REFERENCE
    }

    pub fn param(self) -> Option<usize> {
        match self {
            EnvPhongMethod::Prefiltered(k)
            | EnvPhongMethod::Blocks(k)
            | EnvPhongMethod::Sh(k)
            | EnvPhongMethod::Mc(k) => Some(k),
            EnvPhongMethod::Reference | EnvPhongMethod::ReferenceSource => None,
        }
    }

    /// Its registry entry.
    pub fn entry(self) -> &'static Entry {
        methods::find(ENV_PHONG_METHODS, self.technique().name())
            .expect("every technique is registered")
    }

    /// Whether it is a Monte Carlo estimator.
    pub fn is_monte_carlo(self) -> bool {
        self.technique().is_monte_carlo()
    }

    /// None: it takes any shininess, rounded and clamped to
    /// `MAX_SHININESS` ([`lobe_exponent`]).
    pub fn integer_shininess_max(self) -> Option<f64> {
        None
    }

    /// None: its GPU form holds the default bound on every regime.
    pub fn stiff_bounds(self) -> &'static [crate::technique::bounds::StiffBound] {
        &[]
    }

    /// Parses a name the shader accepts (parameter within its GPU range).
    pub fn parse_gpu(s: &str) -> Result<EnvPhongMethod, EnvError> {
        handle::parse(s, true)
    }

    /// A `render`/`view --env-phong-method` value: `none` (no glossy
    /// environment light) or a GPU method written without `env-phong-`
    /// (`blocks:8`).
    pub fn parse_frame(s: &str) -> Result<Option<EnvPhongMethod>, EnvError> {
        handle::parse_frame(s)
    }
}

/// Every method's reference: the exact sum over the cube's texels.
pub const REFERENCE: EnvPhongMethod = EnvPhongMethod::Reference;
/// The same sum over the source map's texels (the cube's resampling
/// error apart).
pub const SOURCE_REFERENCE: EnvPhongMethod = EnvPhongMethod::ReferenceSource;

handle::kind_handle!(
    EnvPhongMethod,
    ENV_PHONG_METHODS,
    "glossy environment method",
    PREFIX,
    EnvError,
    EnvError::Invalid
);

// Its one slot, DATA_LOBE.
data::method_frame_data!(EnvPhongMethod, |m, _slot, env| env
    .map(|e| e.lobe_gpu_data(m))
    .transpose());

/// Every GPU glossy method at every parameter the gpu-stiff sweep runs.
pub fn stiff_methods() -> Vec<EnvPhongMethod> {
    ENV_PHONG_METHODS
        .iter()
        .filter(|e| e.gpu.is_some())
        .filter_map(|e| find(e.name))
        .flat_map(|t| t.stiff_params().iter().map(move |&p| t.method(Some(p))))
        .collect()
}

/// A glossy method bound to an environment with its data ready.
pub struct PreparedLobe<'a> {
    pub method: EnvPhongMethod,
    eval: LobeEval<'a>,
}

impl Environment {
    /// Readies `method` for evaluation (see [`EnvPhongTechnique::prepare`]).
    pub fn prepare_lobe(&self, method: EnvPhongMethod) -> Result<PreparedLobe<'_>, EnvError> {
        Ok(PreparedLobe {
            method,
            eval: method.technique().prepare(self, method.param())?,
        })
    }

    /// The data the lighting shader reads for `method`, as vec4s.
    pub fn lobe_gpu_data(&self, method: EnvPhongMethod) -> Result<Vec<[f32; 4]>, EnvError> {
        method.technique().gpu_data(self, method.param())
    }
}

impl PreparedLobe<'_> {
    /// `S_env(n, R, s)`: `n` and `r` finite and non-zero (normalised here),
    /// `s` rounded and clamped by [`lobe_exponent`].
    pub fn eval(&self, n: DVec3, r: DVec3, s: f64, seed: u64) -> Result<Estimate, EnvError> {
        let unit = |what: &str, v: DVec3| {
            let len = v.length();
            if len.is_finite() && len > 0.0 {
                Ok(v / len)
            } else {
                Err(EnvError::Invalid(format!(
                    "{what} must be finite and non-zero, got {v:?}"
                )))
            }
        };
        Ok(self.eval_unit(unit("normal", n)?, unit("r", r)?, lobe_exponent(s), seed))
    }

    /// `S_env` for unit `n`, `r` and integer `s` (unchecked).
    pub fn eval_unit(&self, n: DVec3, r: DVec3, s: u32, seed: u64) -> Estimate {
        (self.eval)(n, r, s, seed)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_gpu_method_and_no_cpu_one_is_in_the_stiff_sweep() {
        for e in ENV_PHONG_METHODS
            .iter()
            .filter(|e| e.name != methods::NONE_NAME)
        {
            let t = find(e.name).expect("checked by technique::tests");
            assert_eq!(!t.stiff_params().is_empty(), e.gpu.is_some(), "{}", e.name);
            for &v in t.stiff_params() {
                let name = methods::spell(e, v);
                assert!(EnvPhongMethod::parse_gpu(&name).is_ok(), "{name}");
            }
        }
    }

    /// The shader clamps the shininess to the same bound.
    #[test]
    fn the_shaders_shininess_bound_is_the_twins() {
        assert_eq!(
            crate::layout::MAX_SHININESS,
            crate::shading::env_phong::MAX_SHININESS
        );
    }

    #[test]
    fn frame_names_parse_and_refuse_cpu_only_methods() {
        assert_eq!(EnvPhongMethod::parse_frame("none").unwrap(), None);
        assert_eq!(
            EnvPhongMethod::parse_frame("blocks:8").unwrap(),
            Some(EnvPhongMethod::Blocks(8))
        );
        let e = EnvPhongMethod::parse_frame("reference")
            .unwrap_err()
            .to_string();
        assert!(e.contains("CPU-only"), "{e}");
        assert!(EnvPhongMethod::parse_frame("blocks:65").is_err());
    }
}
