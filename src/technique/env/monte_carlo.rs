//! `env-mc:N`: cosine-weighted Monte Carlo with `N` samples of the cube
//! (docs/math.md section 6). GLSL: `shaders/inc/monte_carlo.glsl`,
//! `mc_env_cosine`; f64 twin [`crate::shading::env_reference::mc_env_cosine`]
//! (which draws other samples: its gpu-stiff rows count only NaN, Inf and
//! negative outputs).

use super::{Coefficients, EnvMethod, EnvTechnique, Eval, rgb_vec4};
use crate::env::{EnvError, Environment};
use crate::shading::Estimate;
use crate::shading::env_reference::mc_env_cosine;

pub struct MonteCarlo;

impl EnvTechnique for MonteCarlo {
    fn name(&self) -> &'static str {
        "env-mc"
    }
    fn method(&self, p: Option<usize>) -> EnvMethod {
        EnvMethod::Mc(p.unwrap_or(1))
    }
    fn prepare<'a>(&self, env: &'a Environment, p: Option<usize>) -> Result<Eval<'a>, EnvError> {
        let count = p.unwrap_or(1);
        Ok(Box::new(move |n, seed| {
            let est = mc_env_cosine(n, &env.cube, count, seed);
            Estimate {
                rgb: est.map(|e| e.mean),
                stderr: Some(est.map(|e| e.stderr)),
            }
        }))
    }
    /// The shader samples the cube's texels themselves.
    fn gpu_data(&self, env: &Environment, _: Option<usize>) -> Result<Vec<[f32; 4]>, EnvError> {
        Ok(rgb_vec4(&env.cube.texels))
    }
    fn coefficients(&self, p: usize) -> Coefficients {
        // One sample is one texel read: Fig. 5 puts N on the same axis.
        Coefficients::Count(p)
    }
    fn stiff_params(&self) -> &'static [usize] {
        &[16, 1024]
    }
    fn is_monte_carlo(&self) -> bool {
        true
    }
}
