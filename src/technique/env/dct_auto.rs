//! `env-dct-auto:1e-P`: `env-dct` over the residual coefficients (of all
//! `M x M` per face) whose bounded contribution to `E` matters, the dropped
//! ones bounded by `EPS` times the map's mean irradiance (docs/math.md
//! section 5.5). GLSL: `shaders/inc/env_dct.glsl`, `env_dct_auto`; f64 twin
//! [`crate::shading::env_dct::env_dct`] on [`Environment::dct_auto`]'s tables.

use super::{Coefficients, EnvMethod, EnvTechnique, Eval, clamped};
use crate::env::{EnvError, Environment};
use crate::shading::env_dct::env_dct;

pub struct DctAuto;

impl EnvTechnique for DctAuto {
    fn name(&self) -> &'static str {
        "env-dct-auto"
    }
    fn method(&self, p: Option<usize>) -> EnvMethod {
        EnvMethod::DctAuto(p.unwrap_or(1))
    }
    fn prepare<'a>(&self, env: &'a Environment, p: Option<usize>) -> Result<Eval<'a>, EnvError> {
        let c = env.dct_auto(p.unwrap_or(1)).0;
        Ok(Box::new(move |n, _| clamped(env_dct(n, &c, &env.exact))))
    }
    fn gpu_data(&self, env: &Environment, p: Option<usize>) -> Result<Vec<[f32; 4]>, EnvError> {
        Ok(env.dct_auto(p.unwrap_or(1)).0.gpu_data_sparse(&env.exact))
    }
    /// The kept count depends on the map.
    fn coefficients(&self, _: usize) -> Coefficients {
        Coefficients::Adaptive
    }
    /// EPS = 1e-2 and 1e-4.
    fn stiff_params(&self) -> &'static [usize] {
        &[2, 4]
    }
    fn is_monte_carlo(&self) -> bool {
        false
    }
}
