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
use crate::technique::bounds::{Regimes, StiffBound};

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
    fn stiff_bounds(&self) -> &'static [StiffBound] {
        &[StiffBound {
            regimes: Regimes::Every,
            bound: None,
            why: "the paper's trinomial expansion as written: in f32 its alternating sum loses every digit by s = 100 [median 0.4 on the random lights at s = 1, 24, 100; worst 1.0 at s = 100]",
        }]
    }
    kernels!(kernel);
}

/// Median f32 relative error of the trinomial expansion (vs the stable
/// evaluation of the same integral in f64) over `count` configurations at
/// `d^2/A = 4`, for shininess `s` (`report trinomial-f32`).
pub fn trinomial_f32_median_error(s: u32, count: usize) -> f64 {
    use super::{AreaMethod as M, mean_kernel};
    use crate::shading::cases::cases_at;
    let mut errs: Vec<f64> = cases_at(4.0, s, count, 77)
        .iter()
        .map(|c| {
            let want = mean_kernel::<f64>(M::PhongPaperStable(DistanceModel::Mean), c);
            let got = mean_kernel::<f32>(M::PhongPaperTrinomial(DistanceModel::Mean), c) as f64;
            if want == 0.0 {
                if got == 0.0 { 0.0 } else { f64::INFINITY }
            } else {
                (got - want).abs() / want.abs()
            }
        })
        .collect();
    errs.sort_by(f64::total_cmp);
    errs.get(errs.len() / 2).copied().unwrap_or(f64::NAN)
}

/// The first integer shininess at which the f32 trinomial's median error
/// passes 1%.
pub fn trinomial_f32_threshold(count: usize) -> Option<u32> {
    (0..=TRINOMIAL_MAX_SHININESS).find(|&s| trinomial_f32_median_error(s, count) > 0.01)
}
