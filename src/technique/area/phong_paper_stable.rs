//! `phong-paper-stable-centre|mean`: the paper's constant-distance lobe
//! integral `S` evaluated without cancellation, real `s` (docs/math.md
//! section 3). GLSL: `shaders/inc/area_phong.glsl`, `phong_paper_stable`;
//! f64 twin [`crate::shading::area_phong::phong_paper_stable`]. Shades with
//! the paper's `E` of the same distance.

use super::{AreaMethod, AreaTechnique, KernelArgs, Quantity, kernels};
use crate::geometry::real::Real;
use crate::shading::DistanceModel;
use crate::shading::area_phong::phong_paper_stable;

pub struct PhongPaperStable(pub DistanceModel);
pub const CENTRE: PhongPaperStable = PhongPaperStable(DistanceModel::Centre);
pub const MEAN: PhongPaperStable = PhongPaperStable(DistanceModel::Mean);

fn kernel<T: Real>(t: &PhongPaperStable, a: &KernelArgs<T>) -> T {
    phong_paper_stable(a.g, a.p, a.n, a.r, T::c(a.s), t.0)
}

impl AreaTechnique for PhongPaperStable {
    fn name(&self) -> &'static str {
        match self.0 {
            DistanceModel::Centre => "phong-paper-stable-centre",
            DistanceModel::Mean => "phong-paper-stable-mean",
        }
    }
    fn method(&self, _: Option<usize>) -> AreaMethod {
        AreaMethod::PhongPaperStable(self.0)
    }
    fn quantity(&self) -> Quantity {
        Quantity::Lobe
    }
    fn irradiance_pair(&self) -> AreaMethod {
        AreaMethod::LambertPaper(self.0)
    }
    fn integer_shininess_max(&self) -> Option<f64> {
        None
    }
    kernels!(kernel);
}
