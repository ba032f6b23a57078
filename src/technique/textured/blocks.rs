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
use crate::technique::bounds::StiffBound;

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
/// None looser than the default either. Each block is `phong_exact_df`
/// from its corner as a double-float at the light's height: a block small
/// and smooth enough by `phong_small_light`'s quadrature (the one-texel hot
/// spot's block at K = 16, a sixteenth of a light at d2/A 0.25, s = 24,
/// was 1.5e-3 off by the f32 recurrence, which cancels there), near the
/// plane otherwise by `phong_planar_df`; the worst measured anywhere is
/// 5.1e-5, edge-on at K = 16.
const PHONG_BOUNDS: &[StiffBound] = &[];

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
