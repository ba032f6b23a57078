//! `env-phong-prefiltered:R`: what engines ship, cubes prefiltered with the
//! lobe at `s = 2^j` and read along `R`, blended in `log2 s`; no horizon
//! clip (docs/math.md section 14.2). GLSL: `shaders/inc/env_phong.glsl`,
//! `env_phong_prefiltered`; f64 twin
//! [`crate::shading::env_phong::env_phong_prefiltered`].

use super::{EnvPhongMethod, EnvPhongTechnique, LobeEval};
use crate::env::prefilter::prefilter;
use crate::env::{EnvError, Environment};
use crate::shading::Estimate;
use crate::shading::env_phong::{PREFILTER_LEVELS, env_phong_prefiltered, prefilter_level_offset};
use std::sync::Arc;

pub struct Prefiltered;

fn gpu_key(r: usize) -> String {
    format!("phong-prefiltered-gpu-r{r}")
}

/// The levels of `env-phong-prefiltered:R`: the GPU's bake where
/// [`bake_on`] made it for this map, else the CPU's.
fn cubes(env: &Environment, r: usize) -> Result<Arc<Vec<[f64; 3]>>, EnvError> {
    if let Some(v) = env.derived_made(&gpu_key(r)) {
        return Ok(v);
    }
    let len = prefilter_level_offset(r, PREFILTER_LEVELS);
    env.derived(&format!("phong-prefiltered-r{r}"), Some(len), |cube| {
        Ok(prefilter(cube, r))
    })
}

/// A bake of `env-phong-prefiltered:R`'s levels from a cube and `R`.
pub type Bake<'a> =
    &'a dyn Fn(&crate::env::cubemap::Cubemap, usize) -> Result<Vec<[f64; 3]>, EnvError>;

/// Makes the levels of `method`, if it is `env-phong-prefiltered:R`, for
/// `env` by `bake` (the GPU's pass, `crate::render::env_compute`;
/// docs/math.md section 14.2.1), kept and cached under their own key, so
/// that this map's frames read them; whether it did.
pub fn bake_on(env: &Environment, method: EnvPhongMethod, bake: Bake) -> Result<bool, EnvError> {
    let EnvPhongMethod::Prefiltered(r) = method else {
        return Ok(false);
    };
    let len = prefilter_level_offset(r, PREFILTER_LEVELS);
    env.derived(&gpu_key(r), Some(len), |cube| bake(cube, r))
        .map(|_| true)
}

impl EnvPhongTechnique for Prefiltered {
    fn name(&self) -> &'static str {
        "env-phong-prefiltered"
    }
    fn method(&self, p: Option<usize>) -> EnvPhongMethod {
        EnvPhongMethod::Prefiltered(p.unwrap_or(1))
    }
    fn prepare<'a>(
        &self,
        env: &'a Environment,
        p: Option<usize>,
    ) -> Result<LobeEval<'a>, EnvError> {
        let r = p.unwrap_or(1);
        let data = cubes(env, r)?;
        Ok(Box::new(move |_, rd, s, _| Estimate {
            rgb: env_phong_prefiltered(rd, s, &data, r),
            stderr: None,
        }))
    }
    fn gpu_data(&self, env: &Environment, p: Option<usize>) -> Result<Vec<[f32; 4]>, EnvError> {
        Ok(crate::technique::env::rgb_vec4(&cubes(
            env,
            p.unwrap_or(1),
        )?))
    }
    fn stiff_params(&self) -> &'static [usize] {
        &[8, 32]
    }
    fn is_monte_carlo(&self) -> bool {
        false
    }
    fn clips_horizon(&self) -> bool {
        false
    }
}
