//! `env-reference-source`: the ground truth of the map itself, the exact
//! sum over the source equirect's texels with horizon-cut texels clipped
//! (docs/math.md section 7); CPU only, [`crate::env::source::source_irradiance`].

use super::{Coefficients, EnvMethod, EnvTechnique, Eval, clamped, cpu_only};
use crate::env::source::source_irradiance;
use crate::env::{EnvError, Environment};

pub struct ReferenceSource;

impl EnvTechnique for ReferenceSource {
    fn name(&self) -> &'static str {
        "env-reference-source"
    }
    fn method(&self, _: Option<usize>) -> EnvMethod {
        EnvMethod::ReferenceSource
    }
    fn prepare<'a>(&self, env: &'a Environment, _: Option<usize>) -> Result<Eval<'a>, EnvError> {
        let img = env.source_image()?;
        Ok(Box::new(move |n, _| clamped(source_irradiance(&img, n))))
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
