//! `env-phong-sh:L`: the map's spherical harmonics to order `L` times the
//! lobe's zonal factors (docs/math.md section 14.4); no horizon clip. GLSL:
//! `shaders/inc/env_phong.glsl`, `env_phong_sh`; f64 twin
//! [`crate::shading::env_phong::env_phong_sh`].

use super::{EnvPhongMethod, EnvPhongTechnique, LobeEval};
use crate::env::{EnvError, Environment};
use crate::shading::Estimate;
use crate::shading::env_phong::env_phong_sh;
use crate::shading::env_sh::sh_scaled_coefficients;

pub struct Sh;

impl EnvPhongTechnique for Sh {
    fn tables(&self) -> crate::technique::env::EnvTables {
        crate::technique::env::EnvTables::Sh
    }
    fn name(&self) -> &'static str {
        "env-phong-sh"
    }
    fn method(&self, p: Option<usize>) -> EnvPhongMethod {
        EnvPhongMethod::Sh(p.unwrap_or(0))
    }
    fn prepare<'a>(
        &self,
        env: &'a Environment,
        p: Option<usize>,
    ) -> Result<LobeEval<'a>, EnvError> {
        let l = p.unwrap_or(0);
        Ok(Box::new(move |_, r, s, _| Estimate {
            rgb: env_phong_sh(r, s, &env.sh, l).map(|x| x.max(0.0)),
            stderr: None,
        }))
    }
    /// `K_lm L_lm` (sqrt 2 for m != 0): the shader applies the zonal factors.
    fn gpu_data(&self, env: &Environment, p: Option<usize>) -> Result<Vec<[f32; 4]>, EnvError> {
        Ok(crate::technique::env::rgb_vec4(&sh_scaled_coefficients(
            &env.sh,
            p.unwrap_or(0),
            |_| 1.0,
        )))
    }
    fn stiff_params(&self) -> &'static [usize] {
        &[0, 2, 8]
    }
    fn is_monte_carlo(&self) -> bool {
        false
    }
    fn clips_horizon(&self) -> bool {
        false
    }
}
