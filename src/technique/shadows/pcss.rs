//! `pcss`: percentage-closer soft shadows from a distance cube per light,
//! the real-time approximation engines ship; the map's light unshadowed
//! (docs/math.md section 12.1). GLSL: `shaders/inc/shadow.glsl`; twins
//! `crate::render::shadow`.

use super::{ShadowTechnique, Shadows};

pub struct Pcss;

impl ShadowTechnique for Pcss {
    fn name(&self) -> &'static str {
        "pcss"
    }
    fn method(&self, _: Option<usize>) -> Shadows {
        Shadows::Pcss
    }
    fn shadows(&self) -> bool {
        true
    }
    fn renders_cubes(&self) -> bool {
        true
    }
}
