//! `env-dct-paper-centre:K` and `env-dct-paper-mean:K`: the paper's DCT
//! model, each face at the constant distance `d = 1` (its centre) or
//! `d^2 = 5/3` (its mean) (docs/math.md section 5.1). GLSL:
//! `shaders/inc/env_dct.glsl`, `env_dct_paper`; f64 twin
//! [`crate::shading::env_dct::env_dct_paper`].

use super::dct::DCT_STIFF;
use super::{Coefficients, EnvMethod, EnvTechnique, Eval, clamped, dct_tables};
use crate::env::dct::DctImage;
use crate::env::{EnvError, Environment};
use crate::shading::DistanceModel;
use crate::shading::env_dct::env_dct_paper;

pub struct DctPaper(pub DistanceModel);
pub const CENTRE: DctPaper = DctPaper(DistanceModel::Centre);
pub const MEAN: DctPaper = DctPaper(DistanceModel::Mean);

impl DctPaper {
    /// The constant squared distance of the model.
    fn d_sq(&self) -> f64 {
        match self.0 {
            DistanceModel::Centre => 1.0,
            DistanceModel::Mean => 5.0 / 3.0,
        }
    }
}

impl EnvTechnique for DctPaper {
    fn tables(&self) -> super::EnvTables {
        super::EnvTables::Dct
    }
    fn name(&self) -> &'static str {
        match self.0 {
            DistanceModel::Centre => "env-dct-paper-centre",
            DistanceModel::Mean => "env-dct-paper-mean",
        }
    }
    fn method(&self, p: Option<usize>) -> EnvMethod {
        EnvMethod::DctPaper(self.0, p.unwrap_or(1))
    }
    fn prepare<'a>(&self, env: &'a Environment, p: Option<usize>) -> Result<Eval<'a>, EnvError> {
        let c = dct_tables(env, DctImage::Radiance, p)?;
        let d_sq = self.d_sq();
        Ok(Box::new(move |n, _| clamped(env_dct_paper(n, &c, d_sq))))
    }
    fn gpu_data(&self, env: &Environment, p: Option<usize>) -> Result<Vec<[f32; 4]>, EnvError> {
        Ok(dct_tables(env, DctImage::Radiance, p)?.gpu_data())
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
