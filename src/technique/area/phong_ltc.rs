//! `phong-ltc`: the lobe integral `S` by a linearly transformed cosine
//! fitted to this project's lobe (docs/math.md section 16), the
//! approximation engines ship for rectangle lights (Heitz, Dupuy, Hill and
//! Neubelt 2016). GLSL: `shaders/inc/area_ltc.glsl`, `phong_ltc`; f64 twin
//! [`crate::shading::ltc::phong_ltc`] on the table
//! `assets/ltc/phong_ltc.txt` (`closedlight fit-ltc`). Shades with
//! `lambert-exact`'s `E`, as engines pair an LTC lobe with an exact diffuse
//! term.

use super::{AreaMethod, AreaTechnique, KernelArgs, Quantity, kernels};
use crate::geometry::real::Real;
use crate::shading::ltc::phong_ltc;
use crate::technique::bounds::{Regimes, StiffBound};

pub struct PhongLtc;

fn kernel<T: Real>(_: &PhongLtc, a: &KernelArgs<T>) -> T {
    phong_ltc(a.g, a.p, a.n, a.r, a.s)
}

impl AreaTechnique for PhongLtc {
    fn name(&self) -> &'static str {
        "phong-ltc"
    }
    fn method(&self, _: Option<usize>) -> AreaMethod {
        AreaMethod::PhongLtc
    }
    fn quantity(&self) -> Quantity {
        Quantity::Lobe
    }
    fn irradiance_pair(&self) -> AreaMethod {
        AreaMethod::LambertExact
    }
    /// Real `s`, tabulated up to `S_MAX` (clamped above).
    fn integer_shininess_max(&self) -> Option<f64> {
        None
    }
    /// `lambert-exact` in f32 on the light `M^-1` stretches (up to 76x at
    /// s = 1e4), after an f32 table lookup.
    fn stiff_bounds(&self) -> &'static [StiffBound] {
        &[
            StiffBound {
                regimes: Regimes::Ending("nearly touching p at a corner or an edge"),
                bound: None,
                why: "random lights 1e-7 .. 1e-3 from p at a corner or an edge [1.0 at 1e-7 over a corner]: the clip and Lambert's sum in the LTC's space start from f32 vertices relative to p, where lambert_planar's exact height and edge lines do not reach",
            },
            StiffBound {
                regimes: Regimes::Ending("seen edge-on"),
                bound: None,
                why: "random lights seen edge-on from 1e-7 .. 1e-2 of their size above their plane [7.9 at 1e-7, 4 sizes beside]: the same, for the sliver",
            },
            StiffBound {
                regimes: Regimes::Every,
                bound: Some(5e-3),
                why: "lambert-exact in f32 on the stretched light after an f32 table lookup [2.2e-3 on random lights at s = 100, median 2e-5; 6.3e-4 near a touching light]; its own error against phong-exact is 0.17 (median, tests/ltc.rs), far above either",
            },
        ]
    }
    kernels!(kernel);
    /// Its one slot, `DATA_LTC`: the fitted table.
    fn frame_data(&self, _: crate::methods::DataSlot) -> Vec<[f32; 4]> {
        crate::shading::ltc::ltc_gpu_data()
    }
}
