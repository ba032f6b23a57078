//! `lambert-textured-dct:K`: the paper's non-constant light at finite
//! distance (docs/math.md section 17.3): the texture's cosine series
//! truncated to `K x K`, integrated against the receiver's cosine over the
//! horizon-clipped light in closed form by section 5.4's sides and chord,
//! and scaled by the exact untextured `E`, so that its constant part is
//! exact. GLSL: `shaders/inc/area_textured.glsl`, `lambert_textured_dct`;
//! f64 twin [`crate::shading::area_textured::lambert_textured_dct`].

use super::{TexturedArgs, TexturedMethod, TexturedTechnique};
use crate::shading::area_textured::lambert_textured_dct;
use crate::shading::light_texture::{DCT_MAX, LightTexture};
use crate::technique::area::Quantity;
use crate::technique::bounds::{Regimes, StiffBound};

pub struct LambertDct;

/// On lavapipe, against its f64 twin (measured worst in brackets).
const STIFF_BOUNDS: &[StiffBound] = &[StiffBound {
    regimes: Regimes::Ending("nearly touching p"),
    bound: None,
    why: "nearly touching p (1e-6 .. 1e-3) [0.39 .. 3.3 on the fixed lights, 1.3e-5 on the random corners and edges]: the f32 face sum on a horizon through the light 1e-4 from p",
}];

impl TexturedTechnique for LambertDct {
    fn name(&self) -> &'static str {
        "lambert-textured-dct"
    }
    fn method(&self, p: Option<usize>) -> TexturedMethod {
        TexturedMethod::LambertDct(p.unwrap_or(1))
    }
    fn quantity(&self) -> Quantity {
        Quantity::Irradiance
    }
    fn irradiance_pair(&self, p: Option<usize>) -> TexturedMethod {
        TexturedMethod::LambertDct(p.unwrap_or(1))
    }
    fn integer_shininess(&self) -> bool {
        false
    }
    fn kernel(&self, a: &TexturedArgs) -> [f64; 3] {
        lambert_textured_dct(a.g, a.p, a.n, a.tex, a.param.unwrap_or(1))
    }
    /// `(K, mean rgb)`, then the face block `shaders/inc/env_dct.glsl`'s
    /// `face_dct_sum` reads ([`DctFace::gpu_block`]).
    fn stiff_bounds(&self) -> &'static [StiffBound] {
        STIFF_BOUNDS
    }
    fn gpu_data(&self, tex: &LightTexture, p: Option<usize>) -> Option<Vec<[f32; 4]>> {
        let k = p.unwrap_or(1).min(DCT_MAX);
        let m = tex.mean;
        let mut out = vec![[k as f32, m[0] as f32, m[1] as f32, m[2] as f32]];
        out.extend(tex.dct_face(k).gpu_block());
        Some(out)
    }
}
