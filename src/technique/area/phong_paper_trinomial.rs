//! `phong-paper-trinomial-centre|mean`: the paper's constant-distance lobe
//! integral `S` by its trinomial expansion as written, integer `s <= 1000`
//! (docs/math.md section 3). GLSL: `shaders/inc/area_phong.glsl`,
//! `phong_paper_trinomial`; f64 twin
//! [`crate::shading::area_phong::phong_paper_trinomial`]. Shades with the
//! paper's `E` of the same distance.

use super::{AreaMethod, AreaTechnique, KernelArgs, Quantity, kernels};
use crate::geometry::real::Real;
use crate::shading::DistanceModel;
use crate::shading::area_phong::{TRINOMIAL_MAX_SHININESS, phong_paper_trinomial};

pub struct PhongPaperTrinomial(pub DistanceModel);
pub const CENTRE: PhongPaperTrinomial = PhongPaperTrinomial(DistanceModel::Centre);
pub const MEAN: PhongPaperTrinomial = PhongPaperTrinomial(DistanceModel::Mean);

fn kernel<T: Real>(t: &PhongPaperTrinomial, a: &KernelArgs<T>) -> T {
    phong_paper_trinomial(a.g, a.p, a.n, a.r, a.s as u32, t.0)
}

impl AreaTechnique for PhongPaperTrinomial {
    fn name(&self) -> &'static str {
        match self.0 {
            DistanceModel::Centre => "phong-paper-trinomial-centre",
            DistanceModel::Mean => "phong-paper-trinomial-mean",
        }
    }
    fn method(&self, _: Option<usize>) -> AreaMethod {
        AreaMethod::PhongPaperTrinomial(self.0)
    }
    fn quantity(&self) -> Quantity {
        Quantity::Lobe
    }
    fn irradiance_pair(&self) -> AreaMethod {
        AreaMethod::LambertPaper(self.0)
    }
    fn integer_shininess_max(&self) -> Option<f64> {
        Some(TRINOMIAL_MAX_SHININESS as f64)
    }
    /// It costs O(s^2) terms per fan triangle (a frame at s = 1000 would
    /// take minutes on lavapipe), and in f32 it is already wholly wrong by
    /// s = 100 (`report gpu-stiff`: median relative error 1.0).
    fn report_limit(&self) -> Option<(f64, String)> {
        const MAX_S: f64 = 100.0;
        Some((
            MAX_S,
            format!(
                "the trinomial expansion is O(s^2) per fan triangle; not rendered above s = {MAX_S} (in f32 it is wholly wrong from s ~ 48 on, see report gpu-stiff)"
            ),
        ))
    }
    kernels!(kernel);
}
