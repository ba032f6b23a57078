//! `lambert-exact`: the irradiance `E` by Lambert's polygon formula on the
//! horizon-clipped light (docs/math.md section 2). GLSL:
//! `shaders/inc/area_lambert.glsl`, `lambert_exact`; f64 twin
//! [`crate::shading::area_lambert::lambert_exact`]. The reference of every
//! `E` method.

use super::{AreaMethod, AreaTechnique, KernelArgs, Quantity, kernels};
use crate::geometry::real::Real;
use crate::shading::area_lambert::lambert_exact;

pub struct LambertExact;

fn kernel<T: Real>(_: &LambertExact, a: &KernelArgs<T>) -> T {
    lambert_exact(a.g, a.p, a.n)
}

impl AreaTechnique for LambertExact {
    fn name(&self) -> &'static str {
        "lambert-exact"
    }
    fn method(&self, _: Option<usize>) -> AreaMethod {
        AreaMethod::LambertExact
    }
    fn quantity(&self) -> Quantity {
        Quantity::Irradiance
    }
    fn irradiance_pair(&self) -> AreaMethod {
        AreaMethod::LambertExact
    }
    fn integer_shininess_max(&self) -> Option<f64> {
        None
    }
    kernels!(kernel);
}
