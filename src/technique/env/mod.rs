//! Environment techniques. Each method of the registry's `ENV_METHODS`
//! (but the frame setting `none`) is one [`EnvTechnique`] in its own file
//! here, beside the GLSL include its registry entry names; [`TECHNIQUES`]
//! lists them and [`EnvMethod`] is the handle the rest of the crate passes
//! around, resolved to its technique in one place, [`EnvMethod::technique`].
//!
//! A technique says how it readies `E(n)` from an [`Environment`]'s shared
//! precomputation (the cube, its three DCT images, the exact parts, SH), what
//! its shader reads, how many coefficients it stores (Fig. 5's axis), which
//! parameters the gpu-stiff sweep runs, and whether it is Monte Carlo.
//! Every environment method's reference is `env-reference`.

mod auto;
pub mod budget;
mod dct;
mod dct_auto;
mod dct_paper;
mod dct_plain;
mod irradiance_map;
pub use irradiance_map::make_on;
mod monte_carlo;
mod reference;
mod reference_source;
mod sh;

use super::{data, handle};
use crate::env::{EnvError, Environment};
use crate::methods::{self, ENV_METHODS, Entry};
use crate::shading::{DistanceModel, Estimate};
use glam::DVec3;

/// `E(n)` for a unit `n`, with its data bound; the `u64` seeds Monte Carlo.
pub type Eval<'a> = Box<dyn Fn(DVec3, u64) -> Estimate + Send + Sync + 'a>;

/// How many numbers (per channel) a method stores for its shader.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Coefficients {
    /// A fixed count for the parameter.
    Count(usize),
    /// A count that depends on the map (an error budget's choice): not a
    /// point on a fixed-count axis.
    Adaptive,
    /// Not stored: the method reads the map itself.
    None,
}

/// One environment method. No defaults: a technique that forgets to state
/// any of these does not compile.
pub trait EnvTechnique: Sync {
    /// Its registry name (`methods::table::ENV_METHODS`).
    fn name(&self) -> &'static str;
    /// The handle of this technique with the parameter the registry parsed.
    fn method(&self, param: Option<usize>) -> EnvMethod;
    /// Readies `E(n)` on `env`: truncates or builds what it reads and
    /// checks the parameter against the cube.
    fn prepare<'a>(&self, env: &'a Environment, param: Option<usize>)
    -> Result<Eval<'a>, EnvError>;
    /// [`prepare`](Self::prepare), valid only at `normals` (what a budget
    /// measures a candidate with): a technique whose data is a table over
    /// directions may build only the entries those normals read.
    fn prepare_at<'a>(
        &self,
        env: &'a Environment,
        param: Option<usize>,
        _normals: &[DVec3],
    ) -> Result<Eval<'a>, EnvError> {
        self.prepare(env, param)
    }
    /// What its GLSL include reads (the `env_data` buffer) as vec4s; an
    /// error for a CPU-only method.
    fn gpu_data(&self, env: &Environment, param: Option<usize>) -> Result<Vec<[f32; 4]>, EnvError>;
    /// Stored coefficients per channel at parameter `p`.
    fn coefficients(&self, p: usize) -> Coefficients;
    /// The parameters `report gpu-stiff` sweeps (empty for a CPU-only method).
    fn stiff_params(&self) -> &'static [usize];
    /// Whether it is a Monte Carlo estimator (seeded, with a standard error).
    fn is_monte_carlo(&self) -> bool;
    /// The fixed method gpu-timings times beside it on `env` (env-dct-auto:
    /// the uniform `env-dct:K` its choice starts from), if it has one.
    fn timing_companion(
        &self,
        _env: &Environment,
        _param: Option<usize>,
    ) -> Result<Option<EnvMethod>, EnvError> {
        Ok(None)
    }
    /// The map's tables its frame reads that the GPU's compute passes can
    /// make in place of the CPU's (`render --precompute gpu`). None for
    /// the budgets: they measure on the CPU's tables, cached for a static
    /// map.
    fn tables(&self) -> EnvTables {
        EnvTables::Neither
    }
}

/// See [`EnvTechnique::tables`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum EnvTables {
    /// The faces' DCT tables.
    Dct,
    /// The SH coefficients.
    Sh,
    Neither,
}

/// A truncated expansion (DCT, SH) can ring below zero where the map is
/// dark; irradiance cannot (docs/math.md section 6). The shaders clamp the
/// same way.
pub(crate) fn clamped(rgb: [f64; 3]) -> Estimate {
    Estimate {
        rgb: rgb.map(|x| x.max(0.0)),
        stderr: None,
    }
}

/// Every environment technique (registry order is the table's; the tests
/// check that the two name the same methods).
pub static TECHNIQUES: &[&dyn EnvTechnique] = &[
    &dct::Dct,
    &dct_plain::DctPlain,
    &dct_paper::CENTRE,
    &dct_paper::MEAN,
    &dct_auto::DctAuto,
    &auto::Auto,
    &sh::Sh,
    &irradiance_map::IrradianceMap,
    &monte_carlo::MonteCarlo,
    &reference::Reference,
    &reference_source::ReferenceSource,
];

/// The technique named `name` (a registry name).
pub fn find(name: &str) -> Option<&'static dyn EnvTechnique> {
    TECHNIQUES.iter().copied().find(|t| t.name() == name)
}

/// An environment method: how `E(n)` is computed (a technique's handle).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum EnvMethod {
    /// Folded DCT, exact parts exact, residual truncated to `K x K`.
    Dct(usize),
    /// Folded DCT on every face, truncated (docs/math.md section 5.2).
    DctPlain(usize),
    /// The paper's constant-distance DCT model.
    DctPaper(DistanceModel, usize),
    /// `env-dct` truncated per face to an error budget `1e-P`.
    DctAuto(usize),
    /// The cheapest method that meets an error budget `1e-P` on the map.
    Auto(usize),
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
    /// The technique this handle names: the one place a handle is matched.
    pub fn technique(self) -> &'static dyn EnvTechnique {
        match self {
            EnvMethod::Dct(_) => &dct::Dct,
            EnvMethod::DctPlain(_) => &dct_plain::DctPlain,
            EnvMethod::DctPaper(DistanceModel::Centre, _) => &dct_paper::CENTRE,
            EnvMethod::DctPaper(DistanceModel::Mean, _) => &dct_paper::MEAN,
            EnvMethod::DctAuto(_) => &dct_auto::DctAuto,
            EnvMethod::Auto(_) => &auto::Auto,
            EnvMethod::Sh(_) => &sh::Sh,
            EnvMethod::IrradianceMap(_) => &irradiance_map::IrradianceMap,
            EnvMethod::Mc(_) => &monte_carlo::MonteCarlo,
            EnvMethod::Reference => &reference::Reference,
            EnvMethod::ReferenceSource => &reference_source::ReferenceSource,
        }
    }

    /// Its parameter.
    /// Its reference: the exact sum over the cube's texels (every
    /// method's, Monte Carlo's too).
    pub fn reference(self) -> EnvMethod {
        REFERENCE
    }

    pub fn param(self) -> Option<usize> {
        match self {
            EnvMethod::Dct(k)
            | EnvMethod::DctPlain(k)
            | EnvMethod::DctPaper(_, k)
            | EnvMethod::DctAuto(k)
            | EnvMethod::Auto(k)
            | EnvMethod::Sh(k)
            | EnvMethod::IrradianceMap(k)
            | EnvMethod::Mc(k) => Some(k),
            EnvMethod::Reference | EnvMethod::ReferenceSource => None,
        }
    }

    /// The method's registry name and parameter (see [`crate::methods::table`]).
    pub fn registry_name(self) -> (&'static str, Option<usize>) {
        (self.technique().name(), self.param())
    }

    /// Its registry entry.
    pub fn entry(self) -> &'static Entry {
        methods::find(ENV_METHODS, self.technique().name()).expect("every technique is registered")
    }

    /// Whether it is chosen by measurements on the map (an error budget),
    /// which a cross-fade of maps cannot mix.
    pub fn is_budgeted(self) -> bool {
        matches!(self, EnvMethod::Auto(_) | EnvMethod::DctAuto(_))
    }

    /// Whether it is a Monte Carlo estimator.
    pub fn is_monte_carlo(self) -> bool {
        self.technique().is_monte_carlo()
    }

    /// None: it takes no shininess.
    pub fn integer_shininess_max(self) -> Option<f64> {
        None
    }

    /// None: its GPU form holds the default bound on every regime.
    pub fn stiff_bounds(self) -> &'static [crate::technique::bounds::StiffBound] {
        &[]
    }

    /// Parses a name the shader accepts (parameter within its GPU range).
    pub fn parse_gpu(s: &str) -> Result<EnvMethod, EnvError> {
        handle::parse(s, true)
    }
}

impl EnvMethod {
    /// A `render`/`view --env-method` value: `none` (the frame setting "no
    /// environment") or a GPU method of the registry written without its
    /// `env-` prefix (`dct:4`).
    pub fn parse_frame(s: &str) -> Result<Option<EnvMethod>, EnvError> {
        handle::parse_frame(s)
    }
}

/// Every method's reference: the exact sum over the cube's texels.
pub const REFERENCE: EnvMethod = EnvMethod::Reference;
/// The same sum over the source map's texels (the cube's resampling
/// error apart).
pub const SOURCE_REFERENCE: EnvMethod = EnvMethod::ReferenceSource;

handle::kind_handle!(
    EnvMethod,
    ENV_METHODS,
    "environment method",
    methods::ENV_PREFIX,
    EnvError,
    EnvError::Invalid
);

// Its one slot, DATA_ENV (env-auto's data is its choice's).
data::method_frame_data!(EnvMethod, |m, _slot, env| env
    .map(|e| e.gpu_data(m))
    .transpose());

/// Every GPU environment method at every parameter the gpu-stiff sweep
/// runs, in registry order.
pub fn stiff_methods() -> Vec<EnvMethod> {
    ENV_METHODS
        .iter()
        .filter(|e| e.gpu.is_some())
        .filter_map(|e| find(e.name))
        .flat_map(|t| t.stiff_params().iter().map(move |&p| t.method(Some(p))))
        .collect()
}

impl Environment {
    /// Readies `method` for evaluation (see [`EnvTechnique::prepare`]).
    pub fn prepare(&self, method: EnvMethod) -> Result<Prepared<'_>, EnvError> {
        Ok(Prepared {
            method,
            eval: method.technique().prepare(self, method.param())?,
        })
    }

    /// [`Environment::prepare`], valid only at `normals` (see
    /// [`EnvTechnique::prepare_at`]).
    pub fn prepare_at(
        &self,
        method: EnvMethod,
        normals: &[DVec3],
    ) -> Result<Prepared<'_>, EnvError> {
        Ok(Prepared {
            method,
            eval: method
                .technique()
                .prepare_at(self, method.param(), normals)?,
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
        method.technique().gpu_data(self, method.param())
    }
}

/// The tables of `env`'s `image` truncated to `K x K` per face (`K = p`).
pub(crate) fn dct_tables(
    env: &Environment,
    image: crate::env::dct::DctImage,
    p: Option<usize>,
) -> Result<crate::shading::env_dct::DctTables, EnvError> {
    Ok(crate::shading::env_dct::DctTables::new(
        &env.dct(image, p.unwrap_or(1))?,
    ))
}

/// RGB triples as the shader's vec4s.
pub(crate) fn rgb_vec4(v: &[[f64; 3]]) -> Vec<[f32; 4]> {
    v.iter()
        .map(|c| [c[0] as f32, c[1] as f32, c[2] as f32, 0.0])
        .collect()
}

/// The error of a CPU-only method's `gpu_data`.
pub(crate) fn cpu_only(name: &str) -> EnvError {
    EnvError::Invalid(format!("{name} is CPU-only"))
}

/// A method bound to an environment with its data ready (see [`Environment::prepare`]).
pub struct Prepared<'a> {
    pub method: EnvMethod,
    eval: Eval<'a>,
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
        (self.eval)(n, seed)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_gpu_method_and_no_cpu_one_is_in_the_stiff_sweep() {
        for e in ENV_METHODS.iter().filter(|e| e.name != methods::NONE_NAME) {
            let t = find(e.name).expect("checked by technique::tests");
            assert_eq!(!t.stiff_params().is_empty(), e.gpu.is_some(), "{}", e.name);
            for &v in t.stiff_params() {
                let name = methods::spell(e, v);
                assert!(EnvMethod::parse_gpu(&name).is_ok(), "{name}");
            }
        }
    }
}
