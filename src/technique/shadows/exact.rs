//! `exact-shadowed`: the visibility the shadowed references trace, a jittered
//! 32 x 32 grid of rays per light and 2048 draws per map term at each
//! point (docs/math.md section 12.2); CPU only,
//! `crate::reference::visibility::Samples::Reference`.

use super::{ShadowTechnique, Shadows};

pub struct Exact;

impl ShadowTechnique for Exact {
    fn name(&self) -> &'static str {
        "exact-shadowed"
    }
    fn method(&self, _: Option<usize>) -> Shadows {
        Shadows::Exact
    }
    fn shadows(&self) -> bool {
        true
    }
}
