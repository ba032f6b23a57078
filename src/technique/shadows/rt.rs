//! `rt:N`: `N` rays per light and pixel through a BVH of the scene by the
//! ratio estimator, each light's closed form kept; the map's light is
//! shadowed the same way, its directions drawn from its importance table
//! (docs/math.md sections 12.2 and 12.3). GLSL:
//! `shaders/inc/visibility.glsl`; twins `crate::reference::visibility`.

use super::{ShadowTechnique, Shadows};
use crate::env::Environment;
use crate::methods::DataSlot;

pub struct Rt;

impl ShadowTechnique for Rt {
    fn name(&self) -> &'static str {
        "rt"
    }
    fn method(&self, p: Option<usize>) -> Shadows {
        // The registry's default count where none is given.
        let default = crate::methods::find(crate::methods::SHADOW_METHODS, self.name())
            .and_then(|e| e.param?.default)
            .unwrap_or(1);
        Shadows::Rt(p.unwrap_or(default) as u32)
    }
    fn shadows(&self) -> bool {
        true
    }
    fn traces_rays(&self) -> bool {
        true
    }
    fn is_monte_carlo(&self) -> bool {
        true
    }
    /// Its one slot: the map's importance table.
    fn slot_data(&self, _: DataSlot, env: Option<&Environment>) -> Option<Vec<[f32; 4]>> {
        env.map(Environment::importance_data)
    }
}
