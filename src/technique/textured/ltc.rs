//! `lambert-textured-ltc` and `phong-textured-ltc`: what engines ship for
//! textured lights (Heitz, Dupuy, Hill and Neubelt 2016, section 5.3): the
//! untextured kernel (`lambert-exact`, `phong-ltc`) times the texture
//! prefiltered to the footprint and fetched at the shading point's foot on
//! the light, after the LTC's transform for the lobe (docs/math.md section
//! 17.4). GLSL: `shaders/inc/area_textured.glsl`, `lambert_textured_ltc`,
//! `phong_textured_ltc`; f64 twins
//! [`crate::shading::area_textured::lambert_textured_ltc`],
//! [`crate::shading::area_textured::phong_textured_ltc`].

use super::{TexturedArgs, TexturedMethod, TexturedTechnique};
use crate::shading::area_textured::{lambert_textured_ltc, phong_textured_ltc};
use crate::shading::light_texture::LightTexture;
use crate::technique::area::Quantity;
use crate::technique::bounds::{Regimes, StiffBound};

pub struct Ltc {
    lobe: bool,
}
pub const LAMBERT: Ltc = Ltc { lobe: false };
pub const PHONG: Ltc = Ltc { lobe: true };

/// The LTC forms' bound, phong-ltc's (measured worst in brackets).
const LTC_BOUND: StiffBound = StiffBound {
    regimes: Regimes::Every,
    bound: Some(5e-3),
    why: "phong-ltc's bound [1.4e-3 on random lights, 1.3e-3 near a touching light]",
};
const LAMBERT_BOUNDS: &[StiffBound] = &[LTC_BOUND];
const PHONG_BOUNDS: &[StiffBound] = &[
    StiffBound {
        regimes: Regimes::Ending("random lights edge-on"),
        bound: None,
        why: "random lights seen edge-on from 1e-7 of their size [3.7]: phong-ltc's clip in the LTC's space from f32 vertices relative to p",
    },
    StiffBound {
        regimes: Regimes::Ending("corner or an edge, nearly touching p"),
        bound: None,
        why: "random lights 1e-7 .. 1e-3 from p at a corner or an edge [0.11]: the same",
    },
    LTC_BOUND,
];

impl TexturedTechnique for Ltc {
    fn name(&self) -> &'static str {
        if self.lobe {
            "phong-textured-ltc"
        } else {
            "lambert-textured-ltc"
        }
    }
    fn method(&self, _: Option<usize>) -> TexturedMethod {
        if self.lobe {
            TexturedMethod::PhongLtc
        } else {
            TexturedMethod::LambertLtc
        }
    }
    fn quantity(&self) -> Quantity {
        if self.lobe {
            Quantity::Lobe
        } else {
            Quantity::Irradiance
        }
    }
    fn irradiance_pair(&self, _: Option<usize>) -> TexturedMethod {
        TexturedMethod::LambertLtc
    }
    fn integer_shininess(&self) -> bool {
        false
    }
    fn kernel(&self, a: &TexturedArgs) -> [f64; 3] {
        if self.lobe {
            phong_textured_ltc(a.g, a.p, a.n, a.r, a.s, a.tex)
        } else {
            lambert_textured_ltc(a.g, a.p, a.n, a.tex)
        }
    }
    /// The mip pyramid: `(levels, 0, 0, 0)`, one header per level
    /// `(offset from the base, w, h, 0)`, then each level's texels row by
    /// row (`(rgb, 0)`).
    fn stiff_bounds(&self) -> &'static [StiffBound] {
        if self.lobe {
            PHONG_BOUNDS
        } else {
            LAMBERT_BOUNDS
        }
    }
    fn gpu_data(&self, tex: &LightTexture, _: Option<usize>) -> Option<Vec<[f32; 4]>> {
        let levels = tex.pyramid();
        let mut out = vec![[levels.len() as f32, 0.0, 0.0, 0.0]];
        let mut at = 1 + levels.len();
        for l in levels {
            out.push([at as f32, l.w as f32, l.h as f32, 0.0]);
            at += l.w * l.h;
        }
        for l in levels {
            out.extend(
                l.texels
                    .iter()
                    .map(|t| [t[0] as f32, t[1] as f32, t[2] as f32, 0.0]),
            );
        }
        Some(out)
    }
    /// `phong-textured-ltc`'s one slot, `DATA_LTC`: the fitted table.
    fn frame_data(&self, _: crate::methods::DataSlot) -> Vec<[f32; 4]> {
        if self.lobe {
            crate::shading::ltc::ltc_gpu_data()
        } else {
            Vec::new()
        }
    }
}
