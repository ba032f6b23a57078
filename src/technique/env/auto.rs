//! `env-auto:1e-P`: the cheapest environment method and parameter whose
//! error against `env-reference`, measured on the budget normals, is at
//! most `EPS` times the map's mean irradiance (docs/math.md section 5.5):
//! chosen per map at precompute by [`Environment::auto_choice`], then
//! evaluated, on the CPU and in the shader, as that method. It has no GLSL
//! of its own: the frame resolves it (`Environment::resolve`) before it
//! picks a shader variant.

use super::{Coefficients, EnvMethod, EnvTechnique, Eval};
use crate::env::{EnvError, Environment};

pub struct Auto;

impl EnvTechnique for Auto {
    fn name(&self) -> &'static str {
        "env-auto"
    }
    fn method(&self, p: Option<usize>) -> EnvMethod {
        EnvMethod::Auto(p.unwrap_or(1))
    }
    fn prepare<'a>(&self, env: &'a Environment, p: Option<usize>) -> Result<Eval<'a>, EnvError> {
        let m = env.auto_choice(p.unwrap_or(1))?.method;
        m.technique().prepare(env, m.param())
    }
    fn gpu_data(&self, env: &Environment, p: Option<usize>) -> Result<Vec<[f32; 4]>, EnvError> {
        let m = env.auto_choice(p.unwrap_or(1))?.method;
        m.technique().gpu_data(env, m.param())
    }
    /// The method depends on the map.
    fn coefficients(&self, _: usize) -> Coefficients {
        Coefficients::Adaptive
    }
    /// EPS = 1e-1 and 1e-2 (what the stiff maps' candidates reach).
    fn stiff_params(&self) -> &'static [usize] {
        &[1, 2]
    }
    fn is_monte_carlo(&self) -> bool {
        false
    }
}
