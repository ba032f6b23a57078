//! `phong-exact`: the lobe integral `S` by Arvo's irradiance-tensor
//! recurrence, integer shininess (docs/math.md section 4). GLSL:
//! `shaders/inc/area_phong.glsl`, `phong_exact`; f64 twin
//! [`crate::shading::area_phong::phong_exact`]. Shades with `lambert-exact`'s
//! `E`; the reference of every `S` method.

use super::{AreaMethod, AreaTechnique, KernelArgs, Quantity, kernels};
use crate::geometry::real::Real;
use crate::shading::area_phong::phong_exact;
use crate::technique::bounds::{Regimes, StiffBound};

pub struct PhongExact;

/// On lavapipe, against its f64 twin (measured worst in brackets).
pub const STIFF_BOUNDS: &[StiffBound] = &[
    StiffBound {
        regimes: Regimes::Ending("over its centre"),
        bound: Some(5e-3),
        why: "a light nearly touching p, 1e-6 .. 1e-3 over its centre [2.7e-3]",
    },
    StiffBound {
        regimes: Regimes::Ending("off its centre"),
        bound: None,
        why: "a light nearly touching p, 1e-4 .. 1e-3 over a point off its centre [0.39, 1e-4 over a corner]: a known failure, reported by the sweep",
    },
];

/// The recurrence's cost is linear in `s`; past 1e6 the lobe is a mirror
/// to far below f32's resolution anyway.
const MAX_SHININESS: f64 = 1e6;

fn kernel<T: Real>(_: &PhongExact, a: &KernelArgs<T>) -> T {
    phong_exact(a.g, a.p, a.n, a.r, a.s as u32)
}

impl AreaTechnique for PhongExact {
    fn name(&self) -> &'static str {
        "phong-exact"
    }
    fn method(&self, _: Option<usize>) -> AreaMethod {
        AreaMethod::PhongExact
    }
    fn quantity(&self) -> Quantity {
        Quantity::Lobe
    }
    fn irradiance_pair(&self) -> AreaMethod {
        AreaMethod::LambertExact
    }
    fn integer_shininess_max(&self) -> Option<f64> {
        Some(MAX_SHININESS)
    }
    fn stiff_bounds(&self) -> &'static [StiffBound] {
        STIFF_BOUNDS
    }
    kernels!(kernel);
}
