//! `env-phong-mc:N`: lobe-importance Monte Carlo with `N` samples of the
//! cube's texels (docs/math.md section 14.5). GLSL:
//! `shaders/inc/env_phong.glsl`, `env_phong_mc`; f64 twin
//! [`crate::shading::env_phong::env_phong_mc`] (other random numbers: its
//! comparisons are in distribution).

use super::{EnvPhongMethod, EnvPhongTechnique, LobeEval};
use crate::env::{EnvError, Environment};
use crate::shading::Estimate;
use crate::shading::env_phong::env_phong_mc;

pub struct MonteCarlo;

impl EnvPhongTechnique for MonteCarlo {
    fn name(&self) -> &'static str {
        "env-phong-mc"
    }
    fn method(&self, p: Option<usize>) -> EnvPhongMethod {
        EnvPhongMethod::Mc(p.unwrap_or(1))
    }
    fn prepare<'a>(
        &self,
        env: &'a Environment,
        p: Option<usize>,
    ) -> Result<LobeEval<'a>, EnvError> {
        let count = p.unwrap_or(1);
        Ok(Box::new(move |n, r, s, seed| {
            let est = env_phong_mc(n, r, s, &env.cube, count, seed);
            Estimate {
                rgb: est.map(|e| e.mean),
                stderr: Some(est.map(|e| e.stderr)),
            }
        }))
    }
    /// The shader samples the cube's texels themselves.
    fn gpu_data(&self, env: &Environment, _: Option<usize>) -> Result<Vec<[f32; 4]>, EnvError> {
        Ok(crate::technique::env::rgb_vec4(&env.cube.texels))
    }
    fn stiff_params(&self) -> &'static [usize] {
        &[16, 1024]
    }
    fn is_monte_carlo(&self) -> bool {
        true
    }
    fn clips_horizon(&self) -> bool {
        true
    }
}
