//! `env-sh:L`: spherical-harmonics irradiance to order `L` (Ramamoorthi and
//! Hanrahan 2001; docs/math.md section 6). GLSL: `shaders/inc/env_sh.glsl`,
//! `sh_irradiance`; f64 twin [`crate::shading::env_sh::sh_irradiance`].

use super::{Coefficients, EnvMethod, EnvTechnique, Eval, clamped, rgb_vec4};
use crate::env::{EnvError, Environment};
use crate::shading::env_sh::{sh_irradiance, sh_irradiance_gpu_coefficients};

pub struct Sh;

impl EnvTechnique for Sh {
    fn tables(&self) -> super::EnvTables {
        super::EnvTables::Sh
    }
    fn name(&self) -> &'static str {
        "env-sh"
    }
    fn method(&self, p: Option<usize>) -> EnvMethod {
        EnvMethod::Sh(p.unwrap_or(0))
    }
    fn prepare<'a>(&self, env: &'a Environment, p: Option<usize>) -> Result<Eval<'a>, EnvError> {
        let l = p.unwrap_or(0);
        Ok(Box::new(move |n, _| clamped(sh_irradiance(n, &env.sh, l))))
    }
    fn gpu_data(&self, env: &Environment, p: Option<usize>) -> Result<Vec<[f32; 4]>, EnvError> {
        Ok(rgb_vec4(&sh_irradiance_gpu_coefficients(
            &env.sh,
            p.unwrap_or(0),
        )))
    }
    fn coefficients(&self, p: usize) -> Coefficients {
        Coefficients::Count((p + 1) * (p + 1))
    }
    /// Every order the shader takes.
    fn stiff_params(&self) -> &'static [usize] {
        &[0, 1, 2, 3, 4, 5, 6, 7, 8]
    }
    fn is_monte_carlo(&self) -> bool {
        false
    }
}
