//! `env-dct-plain:K`: the Jacobian-folded DCT truncated to `K x K` on every
//! face, as first written (docs/math.md section 5.2). GLSL:
//! `shaders/inc/env_dct.glsl`, `env_dct_paper` with `d = 1` on the folded
//! coefficients; f64 twin [`crate::shading::env_dct::env_dct_plain`].

use super::dct::DCT_STIFF;
use super::{Coefficients, EnvMethod, EnvTechnique, Eval, clamped, dct_tables};
use crate::env::dct::DctImage;
use crate::env::{EnvError, Environment};
use crate::shading::env_dct::env_dct_plain;

pub struct DctPlain;

impl EnvTechnique for DctPlain {
    fn tables(&self) -> super::EnvTables {
        super::EnvTables::Dct
    }
    fn name(&self) -> &'static str {
        "env-dct-plain"
    }
    fn method(&self, p: Option<usize>) -> EnvMethod {
        EnvMethod::DctPlain(p.unwrap_or(1))
    }
    fn prepare<'a>(&self, env: &'a Environment, p: Option<usize>) -> Result<Eval<'a>, EnvError> {
        let c = dct_tables(env, DctImage::Folded, p)?;
        Ok(Box::new(move |n, _| clamped(env_dct_plain(n, &c))))
    }
    fn gpu_data(&self, env: &Environment, p: Option<usize>) -> Result<Vec<[f32; 4]>, EnvError> {
        // env_dct_paper with d = 1 on the folded coefficients is the plain folded sum.
        Ok(dct_tables(env, DctImage::Folded, p)?.gpu_data())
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
