//! `mc-area:N` and `mc-solid-angle:N`: unbiased Monte Carlo estimators of
//! `E` or `S` (whichever a lobe selects), `N` points uniform on the
//! light's area or directions uniform in its solid angle (docs/math.md
//! section 6), a textured light's texture honoured (section 17.5). CPU
//! only; [`crate::shading::monte_carlo`].

use super::{AreaMethod, AreaTechnique, KernelArgs, Quantity, Sampler};
use crate::shading::monte_carlo::{mc_area_weighted, mc_solid_angle_weighted};

pub struct MonteCarlo {
    name: &'static str,
    sampler: Sampler,
    handle: fn(usize) -> AreaMethod,
}
pub const AREA: MonteCarlo = MonteCarlo {
    name: "mc-area",
    sampler: mc_area_weighted,
    handle: AreaMethod::McArea,
};
pub const SOLID_ANGLE: MonteCarlo = MonteCarlo {
    name: "mc-solid-angle",
    sampler: mc_solid_angle_weighted,
    handle: AreaMethod::McSolidAngle,
};

impl AreaTechnique for MonteCarlo {
    fn name(&self) -> &'static str {
        self.name
    }
    fn method(&self, param: Option<usize>) -> AreaMethod {
        (self.handle)(param.unwrap_or(1))
    }
    fn quantity(&self) -> Quantity {
        Quantity::Either
    }
    /// Monte Carlo estimates `E` when shading without a lobe: its own pair.
    fn irradiance_pair(&self) -> AreaMethod {
        (self.handle)(1)
    }
    fn integer_shininess_max(&self) -> Option<f64> {
        None
    }
    fn kernel_f64(&self, _: &KernelArgs<f64>) -> f64 {
        f64::NAN
    }
    fn kernel_f32(&self, _: &KernelArgs<f32>) -> f32 {
        f32::NAN
    }
    fn sampler(&self) -> Option<Sampler> {
        Some(self.sampler)
    }
}
