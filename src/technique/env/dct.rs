//! `env-dct:K`: the Jacobian-folded DCT, `K x K` per face; faces the
//! horizon does not cut exactly by their moments, cut faces by their mean
//! plus the residual truncated to `K x K` (docs/math.md section 5.3). GLSL:
//! `shaders/inc/env_dct.glsl`, `env_dct`; f64 twin
//! [`crate::shading::env_dct::env_dct`].

use super::{Coefficients, EnvMethod, EnvTechnique, Eval, clamped, dct_tables, rgb_vec4};
use crate::env::dct::DctImage;
use crate::env::{EnvError, Environment};
use crate::shading::env_dct::env_dct;

pub struct Dct;

/// Every K the shader takes (`DCT_K <= 16`).
pub(super) const DCT_STIFF: &[usize] = &[1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16];

impl EnvTechnique for Dct {
    fn tables(&self) -> super::EnvTables {
        super::EnvTables::Dct
    }
    fn name(&self) -> &'static str {
        "env-dct"
    }
    fn method(&self, p: Option<usize>) -> EnvMethod {
        EnvMethod::Dct(p.unwrap_or(1))
    }
    fn prepare<'a>(&self, env: &'a Environment, p: Option<usize>) -> Result<Eval<'a>, EnvError> {
        let c = dct_tables(env, DctImage::FoldedResidual, p)?;
        Ok(Box::new(move |n, _| clamped(env_dct(n, &c, &env.exact))))
    }
    fn gpu_data(&self, env: &Environment, p: Option<usize>) -> Result<Vec<[f32; 4]>, EnvError> {
        let k = p.unwrap_or(1);
        let mut data = dct_tables(env, DctImage::FoldedResidual, Some(k))?.gpu_data();
        data.extend(rgb_vec4(&env.exact.mean));
        for face in 0..6 {
            for ch in 0..3 {
                let m = env.exact.moment[face][ch];
                data.push([m.x as f32, m.y as f32, m.z as f32, 0.0]);
            }
        }
        Ok(data)
    }
    fn coefficients(&self, p: usize) -> Coefficients {
        Coefficients::Count(6 * p * p)
    }
    fn stiff_params(&self) -> &'static [usize] {
        DCT_STIFF
    }
    fn is_monte_carlo(&self) -> bool {
        false
    }
}
