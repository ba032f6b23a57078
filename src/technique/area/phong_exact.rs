//! `phong-exact`: the lobe integral `S` by Arvo's irradiance-tensor
//! recurrence, integer shininess (docs/math.md section 4). GLSL:
//! `shaders/inc/area_phong.glsl`, `phong_exact`; f64 twin
//! [`crate::shading::area_phong::phong_exact`]. Shades with `lambert-exact`'s
//! `E`; the reference of every `S` method.

use super::{AreaMethod, AreaTechnique, KernelArgs, Quantity, kernels};
use crate::geometry::real::Real;
use crate::shading::area_phong::phong_exact;
use crate::technique::bounds::StiffBound;

pub struct PhongExact;

/// On lavapipe, against its f64 twin: none looser than the default. Near
/// the light's plane the shader takes `phong_planar_df` (docs/math.md
/// section 4.1), a light small or far from `R` `phong_small_light`'s
/// quadrature (section 4); the worst measured anywhere is 6.0e-5 (random
/// lights and normals at s = 100: the recurrence's own growth).
pub const STIFF_BOUNDS: &[StiffBound] = &[];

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
