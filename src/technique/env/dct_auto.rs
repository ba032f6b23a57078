//! `env-dct-auto:1e-P`: `env-dct` with each face's residual truncated to
//! its own `K_f`, the cheapest truncation (from the smallest uniform `K`
//! that meets the budget down, face by face) whose error against
//! `env-reference`, measured on the budget normals, is at most `EPS` times
//! the map's mean irradiance (docs/math.md section 5.5). GLSL:
//! `shaders/inc/env_dct.glsl`, `env_dct_auto`; f64 twin
//! [`crate::shading::env_dct::env_dct`] on
//! [`Environment::dct_auto_tables`]'s tables.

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
        let c = env.dct_auto_tables(p.unwrap_or(1))?;
        Ok(Box::new(move |n, _| clamped(env_dct(n, &c, &env.exact))))
    }
    fn gpu_data(&self, env: &Environment, p: Option<usize>) -> Result<Vec<[f32; 4]>, EnvError> {
        Ok(env
            .dct_auto_tables(p.unwrap_or(1))?
            .gpu_data_per_face(&env.exact))
    }
    /// The truncation depends on the map.
    fn coefficients(&self, _: usize) -> Coefficients {
        Coefficients::Adaptive
    }
    /// EPS = 1e-1 and 1e-2 (the stiff maps' DCT floors lie near 1e-3).
    fn stiff_params(&self) -> &'static [usize] {
        &[1, 2]
    }
    /// The uniform `env-dct:K` of about the same measured error, where the
    /// shader takes it.
    fn timing_companion(
        &self,
        env: &Environment,
        p: Option<usize>,
    ) -> Result<Option<EnvMethod>, EnvError> {
        let k = env.dct_auto_choice(p.unwrap_or(1))?.uniform_k;
        let m = EnvMethod::Dct(k);
        Ok(
            crate::methods::find(crate::methods::ENV_METHODS, m.entry().name)
                .and_then(|e| e.param)
                .filter(|param| k <= param.gpu_max)
                .map(|_| m),
        )
    }
    fn is_monte_carlo(&self) -> bool {
        false
    }
}
