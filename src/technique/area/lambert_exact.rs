//! `lambert-exact`: the irradiance `E` by Lambert's polygon formula on the
//! horizon-clipped light (docs/math.md section 2). GLSL:
//! `shaders/inc/area_lambert.glsl`, `lambert_exact`; f64 twin
//! [`crate::shading::area_lambert::lambert_exact`]. The reference of every
//! `E` method.

use super::{AreaMethod, AreaTechnique, KernelArgs, Quantity, kernels};
use crate::geometry::real::Real;
use crate::shading::area_lambert::lambert_exact;
use crate::technique::bounds::{Regimes, StiffBound};

pub struct LambertExact;

/// On lavapipe, against its f64 twin (measured worst in brackets).
pub const STIFF_BOUNDS: &[StiffBound] = &[
    StiffBound {
        regimes: Regimes::Starting("distance"),
        bound: Some(5e-3),
        why: "a unit light 1e-6 .. 1e-5 from its own plane, seen edge-on [3.9e-3]: the spherical polygon is a sliver 1e-5 rad thin whose long edges cancel to 1e-5 in either form of Lambert's sum (docs/math.md section 2)",
    },
    StiffBound {
        regimes: Regimes::Ending("off its centre"),
        bound: Some(5e-3),
        why: "a light nearly touching p, 1e-4 over a point off its centre [1.3e-3]: the f32 light normal's rounding times the centre's offset over the height (docs/math.md section 1)",
    },
];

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
