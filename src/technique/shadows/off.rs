//! `off`: unshadowed, the closed forms alone (docs/math.md section 12).

use super::{ShadowTechnique, Shadows};

pub struct Off;

impl ShadowTechnique for Off {
    fn name(&self) -> &'static str {
        "off"
    }
    fn method(&self, _: Option<usize>) -> Shadows {
        Shadows::Off
    }
    fn shadows(&self) -> bool {
        false
    }
}
