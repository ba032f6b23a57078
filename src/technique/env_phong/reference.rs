//! `env-phong-reference`: the ground truth over the cube, every texel's
//! lobe integral by the exact closed form with both clips, texels beyond
//! the lobe's reach bounded and skipped (docs/math.md section 14.1); CPU
//! only, [`env_phong_reference`].

use super::{EnvPhongMethod, EnvPhongTechnique, LobeEval};
use crate::env::{EnvError, Environment};
use crate::shading::Estimate;
use crate::shading::env_phong::env_phong_reference;

pub struct Reference;

impl EnvPhongTechnique for Reference {
    fn name(&self) -> &'static str {
        "env-phong-reference"
    }
    fn method(&self, _: Option<usize>) -> EnvPhongMethod {
        EnvPhongMethod::Reference
    }
    fn prepare<'a>(
        &self,
        env: &'a Environment,
        _: Option<usize>,
    ) -> Result<LobeEval<'a>, EnvError> {
        Ok(Box::new(move |n, r, s, _| Estimate {
            rgb: env_phong_reference(n, r, s, &env.cube),
            stderr: None,
        }))
    }
    fn gpu_data(&self, _: &Environment, _: Option<usize>) -> Result<Vec<[f32; 4]>, EnvError> {
        Err(crate::technique::env::cpu_only(self.name()))
    }
    fn stiff_params(&self) -> &'static [usize] {
        &[]
    }
    fn is_monte_carlo(&self) -> bool {
        false
    }
    fn clips_horizon(&self) -> bool {
        true
    }
}
