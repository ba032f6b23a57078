//! `lambert-paper-centre` and `lambert-paper-mean`: the paper's
//! constant-distance irradiance, `d` the distance to the light's centre or
//! `d^2` the mean squared distance over it (docs/math.md section 1). GLSL:
//! `shaders/inc/area_lambert.glsl`, `lambert_paper`; f64 twin
//! [`crate::shading::area_lambert::lambert_paper`].

use super::{AreaMethod, AreaTechnique, KernelArgs, Quantity, kernels};
use crate::geometry::real::Real;
use crate::shading::DistanceModel;
use crate::shading::area_lambert::lambert_paper;

pub struct LambertPaper(pub DistanceModel);
pub const CENTRE: LambertPaper = LambertPaper(DistanceModel::Centre);
pub const MEAN: LambertPaper = LambertPaper(DistanceModel::Mean);

fn kernel<T: Real>(t: &LambertPaper, a: &KernelArgs<T>) -> T {
    lambert_paper(a.g, a.p, a.n, t.0)
}

impl AreaTechnique for LambertPaper {
    fn name(&self) -> &'static str {
        match self.0 {
            DistanceModel::Centre => "lambert-paper-centre",
            DistanceModel::Mean => "lambert-paper-mean",
        }
    }
    fn method(&self, _: Option<usize>) -> AreaMethod {
        AreaMethod::LambertPaper(self.0)
    }
    fn quantity(&self) -> Quantity {
        Quantity::Irradiance
    }
    fn irradiance_pair(&self) -> AreaMethod {
        AreaMethod::LambertPaper(self.0)
    }
    fn integer_shininess_max(&self) -> Option<f64> {
        None
    }
    kernels!(kernel);
}
