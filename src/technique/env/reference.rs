//! `env-reference`: the ground truth over the cube, the exact sum over its
//! texels with horizon-cut texels clipped (docs/math.md section 7); CPU
//! only, [`Environment::reference`]. The reference of every environment method.

use super::{Coefficients, EnvMethod, EnvTechnique, Eval, clamped, cpu_only};
use crate::env::{EnvError, Environment};

pub struct Reference;

impl EnvTechnique for Reference {
    fn name(&self) -> &'static str {
        "env-reference"
    }
    fn method(&self, _: Option<usize>) -> EnvMethod {
        EnvMethod::Reference
    }
    fn prepare<'a>(&self, env: &'a Environment, _: Option<usize>) -> Result<Eval<'a>, EnvError> {
        Ok(Box::new(move |n, _| clamped(env.reference(n))))
    }
    fn gpu_data(&self, _: &Environment, _: Option<usize>) -> Result<Vec<[f32; 4]>, EnvError> {
        Err(cpu_only(self.name()))
    }
    fn coefficients(&self, _: usize) -> Coefficients {
        Coefficients::None
    }
    fn stiff_params(&self) -> &'static [usize] {
        &[]
    }
    fn is_monte_carlo(&self) -> bool {
        false
    }
}
