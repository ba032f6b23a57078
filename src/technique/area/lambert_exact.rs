//! `lambert-exact`: the irradiance `E` by Lambert's polygon formula on the
//! horizon-clipped light (docs/math.md section 2). GLSL:
//! `shaders/inc/area_lambert.glsl`, `lambert_exact`; f64 twin
//! [`crate::shading::area_lambert::lambert_exact`]. The reference of every
//! `E` method.

use super::{AreaMethod, AreaTechnique, KernelArgs, Quantity, kernels};
use crate::geometry::real::Real;
use crate::shading::area_lambert::lambert_exact;
use crate::technique::bounds::StiffBound;

pub struct LambertExact;

/// On lavapipe, against its f64 twin: none looser than the default. Near
/// the light's plane (edge-on, nearly touching) the shader takes
/// `lambert_planar` (docs/math.md section 2.1); the worst measured there is
/// 3.1e-6, at 1e-7 over a random light's corner.
pub const STIFF_BOUNDS: &[StiffBound] = &[];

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
    fn stiff_bounds(&self) -> &'static [StiffBound] {
        STIFF_BOUNDS
    }
    kernels!(kernel);
}
