//! `point`: the GPU timing baseline, each rectangle as a point light of
//! intensity `L A` at its centre (docs/math.md section 8). GLSL:
//! `shaders/inc/point_light.glsl`, `point_baseline_e`; f64 twin
//! [`crate::shading::point_light::point_baseline_e`]. GPU-only in the
//! registry (`closedlight eval` does not take it); its kernel is the
//! gpu-stiff sweep's twin.

use super::{AreaMethod, AreaTechnique, KernelArgs, Quantity};
use crate::shading::point_light::point_baseline_e;

pub struct Point;

impl AreaTechnique for Point {
    fn name(&self) -> &'static str {
        "point"
    }
    fn method(&self, _: Option<usize>) -> AreaMethod {
        AreaMethod::Point
    }
    fn quantity(&self) -> Quantity {
        Quantity::Irradiance
    }
    fn irradiance_pair(&self) -> AreaMethod {
        AreaMethod::Point
    }
    fn integer_shininess_max(&self) -> Option<f64> {
        None
    }
    fn kernel_f64(&self, a: &KernelArgs<f64>) -> f64 {
        baseline(a)
    }
    /// The baseline has no f32 twin of its own (four products and a
    /// division: nothing to lose to rounding); this is the f64 value rounded.
    fn kernel_f32(&self, a: &KernelArgs<f32>) -> f32 {
        baseline(a) as f32
    }
    fn is_baseline(&self) -> bool {
        true
    }
}

fn baseline<T: crate::geometry::real::Real>(a: &KernelArgs<T>) -> f64 {
    let g = a.g;
    point_baseline_e(
        g.corner.to_d(),
        g.edge1.to_d(),
        g.edge2.to_d(),
        a.p.to_d(),
        a.n.to_d(),
    )
}
