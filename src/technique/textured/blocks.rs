//! `lambert-textured-blocks:K` and `phong-textured-blocks:K`: the texture's
//! exact `K x K` block means, each block a constant rectangle by
//! `lambert-exact` or `phong-exact` (docs/math.md section 17.2). GLSL:
//! `shaders/inc/area_textured.glsl`, `lambert_textured_blocks`,
//! `phong_textured_blocks`; f64 twins
//! [`crate::shading::area_textured::lambert_textured_blocks`],
//! [`crate::shading::area_textured::phong_textured_blocks`]. At `K` equal
//! to a square texture's side they are the reference.

use super::{TexturedArgs, TexturedMethod, TexturedTechnique};
use crate::shading::area_textured::{lambert_textured_blocks, phong_textured_blocks};
use crate::shading::light_texture::LightTexture;
use crate::technique::area::Quantity;
use crate::technique::bounds::{Regimes, StiffBound};

pub struct Blocks {
    lobe: bool,
}
pub const LAMBERT: Blocks = Blocks { lobe: false };
pub const PHONG: Blocks = Blocks { lobe: true };

/// On lavapipe, against its f64 twin: none looser than the default. Near
/// the light's plane every block is taken by `lambert_planar_df` from its
/// corner as a double-float (`planar_block_corner`); the worst measured
/// anywhere is 2.5e-5.
const LAMBERT_BOUNDS: &[StiffBound] = &[];
/// On lavapipe, against its f64 twin (measured worst in brackets).
const PHONG_BOUNDS: &[StiffBound] = &[
    StiffBound {
        regimes: Regimes::Ending("textured: random lights"),
        bound: Some(5e-3),
        why: "K^2 f32 phong_exact sums, the one-texel hot spot's block dominating [1.5e-3 on random lights at d2/A 0.25]: the recurrence on a block a sixteenth of the light, off its axis at s = 24",
    },
    StiffBound {
        regimes: Regimes::Ending("random lights edge-on"),
        bound: Some(5e-3),
        why: "the same on a random light seen edge-on from 1e-7 of its size, 10 sizes beside, K = 16 [7.0e-4]",
    },
];

impl TexturedTechnique for Blocks {
    fn name(&self) -> &'static str {
        if self.lobe {
            "phong-textured-blocks"
        } else {
            "lambert-textured-blocks"
        }
    }
    fn method(&self, p: Option<usize>) -> TexturedMethod {
        let k = p.unwrap_or(1);
        if self.lobe {
            TexturedMethod::PhongBlocks(k)
        } else {
            TexturedMethod::LambertBlocks(k)
        }
    }
    fn quantity(&self) -> Quantity {
        if self.lobe {
            Quantity::Lobe
        } else {
            Quantity::Irradiance
        }
    }
    fn irradiance_pair(&self, p: Option<usize>) -> TexturedMethod {
        TexturedMethod::LambertBlocks(p.unwrap_or(1))
    }
    fn integer_shininess(&self) -> bool {
        self.lobe
    }
    fn kernel(&self, a: &TexturedArgs) -> [f64; 3] {
        let k = a.param.unwrap_or(1);
        if self.lobe {
            phong_textured_blocks(a.g, a.p, a.n, a.r, a.s as u32, a.tex, k)
        } else {
            lambert_textured_blocks(a.g, a.p, a.n, a.tex, k)
        }
    }
    /// `(K, 0, 0, 0)`, then the `K^2` block means row by row (`(rgb, 0)`).
    fn stiff_bounds(&self) -> &'static [StiffBound] {
        if self.lobe {
            PHONG_BOUNDS
        } else {
            LAMBERT_BOUNDS
        }
    }
    fn gpu_data(&self, tex: &LightTexture, p: Option<usize>) -> Option<Vec<[f32; 4]>> {
        let k = p.unwrap_or(1);
        let mut out = vec![[k as f32, 0.0, 0.0, 0.0]];
        out.extend(
            tex.blocks(k)
                .iter()
                .map(|t| [t[0] as f32, t[1] as f32, t[2] as f32, 0.0]),
        );
        Some(out)
    }
}
