//! `lambert-auto:EPS` and `phong-auto:EPS`: per light and point, the
//! cheapest form whose a priori relative error bound is at most the budget
//! `EPS = 1e-P`, else the exact form (docs/math.md section 15). GLSL:
//! `shaders/inc/area_auto.glsl`, `lambert_auto` and `phong_auto`; f64 twins
//! [`crate::shading::error_bounds::lambert_auto`] and
//! [`crate::shading::error_bounds::phong_auto`]. `phong-auto` shades with
//! `lambert-auto` of the same budget.

use super::choice::{LightChoice, irradiance_form, lobe_form};
use super::{AreaMethod, AreaTechnique, KernelArgs, Quantity, kernels};
use crate::geometry::real::Real;
use crate::shading::error_bounds::Reach;
use crate::shading::error_bounds::{budget, lambert_auto, phong_auto};
use crate::technique::bounds::StiffBound;
use glam::DVec3;

pub struct LambertAuto;
pub struct PhongAuto;

/// The budget of a handle's parameter (`P` of `1e-P`; the registry's
/// smallest where none is given).
fn eps<T: Real>(a: &KernelArgs<T>) -> T {
    T::c(budget(a.param.unwrap_or(1)))
}

fn lambert_kernel<T: Real>(_: &LambertAuto, a: &KernelArgs<T>) -> T {
    lambert_auto(a.g, a.p, a.n, eps(a))
}

fn phong_kernel<T: Real>(_: &PhongAuto, a: &KernelArgs<T>) -> T {
    phong_auto(a.g, a.p, a.n, a.r, a.s as u32, eps(a))
}

/// As phong-exact's: past 1e6 the lobe is a mirror far below f32's
/// resolution, and the recurrence's cost is linear in `s`.
const MAX_SHININESS: f64 = 1e6;

impl AreaTechnique for LambertAuto {
    fn name(&self) -> &'static str {
        "lambert-auto"
    }
    fn method(&self, param: Option<usize>) -> AreaMethod {
        AreaMethod::LambertAuto(param.unwrap_or(1))
    }
    fn quantity(&self) -> Quantity {
        Quantity::Irradiance
    }
    fn irradiance_pair(&self) -> AreaMethod {
        AreaMethod::LambertAuto(1)
    }
    fn integer_shininess_max(&self) -> Option<f64> {
        None
    }
    /// Its exact form's: the cheap forms it takes are the paper's models
    /// and the point light, whose bounds are 2e-4 but off a touching
    /// light's centre (5e-4, within the exact form's 5e-3 there).
    fn stiff_bounds(&self) -> &'static [StiffBound] {
        super::lambert_exact::STIFF_BOUNDS
    }
    fn chooses_per_light(&self) -> bool {
        true
    }
    fn light_choice(&self, p: Option<usize>, e1: DVec3, e2: DVec3, reach: &[Reach]) -> LightChoice {
        LightChoice {
            e: irradiance_form(budget(p.unwrap_or(1)), e1, e2, reach),
            ..LightChoice::EXACT
        }
    }
    kernels!(lambert_kernel);
}

impl AreaTechnique for PhongAuto {
    fn name(&self) -> &'static str {
        "phong-auto"
    }
    fn method(&self, param: Option<usize>) -> AreaMethod {
        AreaMethod::PhongAuto(param.unwrap_or(1))
    }
    fn quantity(&self) -> Quantity {
        Quantity::Lobe
    }
    /// `lambert-auto`; [`AreaMethod::irradiance_method`] gives it this
    /// method's budget.
    fn irradiance_pair(&self) -> AreaMethod {
        AreaMethod::LambertAuto(1)
    }
    fn integer_shininess_max(&self) -> Option<f64> {
        Some(MAX_SHININESS)
    }
    /// Its exact form's, as `lambert-auto`'s.
    fn stiff_bounds(&self) -> &'static [StiffBound] {
        super::phong_exact::STIFF_BOUNDS
    }
    fn chooses_per_light(&self) -> bool {
        true
    }
    /// `E` as `lambert-auto`'s of the same budget.
    fn light_choice(&self, p: Option<usize>, e1: DVec3, e2: DVec3, reach: &[Reach]) -> LightChoice {
        let eps = budget(p.unwrap_or(1));
        LightChoice {
            e: irradiance_form(eps, e1, e2, reach),
            s: lobe_form(eps, e1, e2, reach),
        }
    }
    kernels!(phong_kernel);
}

impl super::AreaMethod {
    /// The method that stands in for this one where a frame may be `1e-p`
    /// off (the preview's motion tier, `render::budget::motion_settings`):
    /// an exact method, or a tighter budget, gives its family's budget at
    /// `1e-p`, which shades a light by a cheaper form only where the bound
    /// allows it over the whole view and costs what the exact method costs
    /// elsewhere (docs/math.md section 15.1). Every other method (the
    /// paper's models, LTC, Monte Carlo, the point baseline) is kept: none
    /// of them has a bound to loosen.
    pub fn within(self, p: usize) -> AreaMethod {
        use super::AreaMethod;
        match self {
            AreaMethod::LambertExact => AreaMethod::LambertAuto(p),
            AreaMethod::LambertAuto(q) => AreaMethod::LambertAuto(q.min(p)),
            AreaMethod::PhongExact => AreaMethod::PhongAuto(p),
            AreaMethod::PhongAuto(q) => AreaMethod::PhongAuto(q.min(p)),
            m => m,
        }
    }
}

#[cfg(test)]
mod motion_tests {
    use super::super::AreaMethod;

    #[test]
    fn within_loosens_the_exact_forms_and_the_budgets_alone() {
        let within = |m: &str| {
            let m = AreaMethod::parse_frame(m).unwrap().unwrap();
            m.within(2).to_string()
        };
        assert_eq!(within("phong-exact"), "phong-auto:1e-2");
        assert_eq!(within("lambert-exact"), "lambert-auto:1e-2");
        // A tighter budget is loosened, a looser one kept.
        assert_eq!(within("phong-auto:1e-4"), "phong-auto:1e-2");
        assert_eq!(within("lambert-auto:1e-1"), "lambert-auto:1e-1");
        // No bound to loosen: kept.
        for m in [
            "lambert-paper-mean",
            "phong-ltc",
            "phong-paper-stable-mean",
            "point",
        ] {
            assert_eq!(within(m), m);
        }
    }
}
