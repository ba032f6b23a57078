//! `lambert-textured-reference` and `phong-textured-reference`: every
//! texel's rectangle by the exact constant-light formula (`lambert-exact`,
//! `phong-exact`), summed (docs/math.md section 17.1). CPU only; f64:
//! [`crate::shading::area_textured::lambert_textured_reference`],
//! [`crate::shading::area_textured::phong_textured_reference`]. The
//! reference of every textured method of its quantity.

use super::{TexturedArgs, TexturedMethod, TexturedTechnique};
use crate::shading::area_textured::{lambert_textured_reference, phong_textured_reference};
use crate::shading::light_texture::LightTexture;
use crate::technique::area::Quantity;

pub struct Reference {
    lobe: bool,
}
pub const LAMBERT: Reference = Reference { lobe: false };
pub const PHONG: Reference = Reference { lobe: true };

impl TexturedTechnique for Reference {
    fn name(&self) -> &'static str {
        if self.lobe {
            "phong-textured-reference"
        } else {
            "lambert-textured-reference"
        }
    }
    fn method(&self, _: Option<usize>) -> TexturedMethod {
        if self.lobe {
            TexturedMethod::PhongReference
        } else {
            TexturedMethod::LambertReference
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
        TexturedMethod::LambertReference
    }
    fn integer_shininess(&self) -> bool {
        self.lobe
    }
    fn kernel(&self, a: &TexturedArgs) -> [f64; 3] {
        if self.lobe {
            phong_textured_reference(a.g, a.p, a.n, a.r, a.s as u32, a.tex)
        } else {
            lambert_textured_reference(a.g, a.p, a.n, a.tex)
        }
    }
    fn gpu_data(&self, _: &LightTexture, _: Option<usize>) -> Option<Vec<[f32; 4]>> {
        None
    }
}
