//! `env-phong-reference-source`: the ground truth of the map itself, the
//! lobe over the source equirect's own texels with both clips
//! (docs/math.md section 14.1); CPU only, [`source_lobe`].

use super::{EnvPhongMethod, EnvPhongTechnique, LobeEval};
use crate::env::source::source_lobe;
use crate::env::{EnvError, Environment};
use crate::shading::Estimate;

pub struct ReferenceSource;

impl EnvPhongTechnique for ReferenceSource {
    fn name(&self) -> &'static str {
        "env-phong-reference-source"
    }
    fn method(&self, _: Option<usize>) -> EnvPhongMethod {
        EnvPhongMethod::ReferenceSource
    }
    fn prepare<'a>(
        &self,
        env: &'a Environment,
        _: Option<usize>,
    ) -> Result<LobeEval<'a>, EnvError> {
        let img = env.source_image()?;
        Ok(Box::new(move |n, r, s, _| Estimate {
            rgb: source_lobe(&img, n, r, s),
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
