//! Textured rectangle-light techniques (docs/math.md section 17). Each
//! method of the registry's `TEXTURED_METHODS` (but the frame setting
//! `none`) is one [`TexturedTechnique`] in its own file here, beside the
//! GLSL its registry entry names; [`TECHNIQUES`] lists them and
//! [`TexturedMethod`] is the handle, resolved in one place,
//! [`TexturedMethod::technique`].
//!
//! A textured method returns per-channel kernels: the light's texture
//! weighted by the `E` or `S` kernel and averaged over the light, so that
//! channel `c` is the light's intensity times kernel `c`. Its reference is
//! the texel sum of its quantity ([`TexturedMethod::reference`]). Monte
//! Carlo (`mc-area:N`, `mc-solid-angle:N`) honours textures as an area
//! method ([`super::area`]).

mod blocks;
mod dct;
mod ltc;
mod reference;

use super::area::{AreaMethod, Quantity, check_area_inputs};
use super::{data, handle};
use crate::geometry::real::V3;
use crate::methods::{self, Entry, TEXTURED_METHODS};
use crate::shading::light_texture::LightTexture;
use crate::shading::{Emitter, Estimate, LightGeom, Lobe, ShadingError};
use glam::DVec3;
use std::sync::OnceLock;

/// A textured kernel's inputs: the light, its texture, the shading point
/// and normal, the lobe's mirror direction and shininess (read only by
/// lobe methods) and the handle's parameter.
pub struct TexturedArgs<'a> {
    pub g: &'a LightGeom<f64>,
    pub tex: &'a LightTexture,
    pub p: V3<f64>,
    pub n: V3<f64>,
    pub r: V3<f64>,
    pub s: f64,
    pub param: Option<usize>,
}

/// The largest shininess of the methods whose lobe is `phong-exact`'s
/// (its own limit).
pub const EXACT_MAX_SHININESS: f64 = 1e6;

/// One textured-light method. No defaults.
pub trait TexturedTechnique: Sync {
    /// Its registry name (`methods::table::TEXTURED_METHODS`).
    fn name(&self) -> &'static str;
    /// The handle of this technique with the parameter the registry parsed.
    fn method(&self, param: Option<usize>) -> TexturedMethod;
    /// `E` or `S` (never Monte Carlo's either).
    fn quantity(&self) -> Quantity;
    /// The method that supplies `E` when a material is shaded with this one.
    fn irradiance_pair(&self, param: Option<usize>) -> TexturedMethod;
    /// Whether it takes only integer shininess (its lobe is `phong-exact`'s).
    fn integer_shininess(&self) -> bool;
    /// The per-channel mean kernel in f64 (the oracle and the twin of its GLSL).
    fn kernel(&self, a: &TexturedArgs) -> [f64; 3];
    /// What its GLSL reads for one light from `env_data` at the light's
    /// base, as vec4s (`None` for a CPU-only method).
    fn gpu_data(&self, tex: &LightTexture, param: Option<usize>) -> Option<Vec<[f32; 4]>>;
    /// The data of `slot`, one of the frame-data slots its registry row
    /// declares (`technique::data`; a test asks every declared slot).
    fn frame_data(&self, _slot: crate::methods::DataSlot) -> Vec<[f32; 4]> {
        Vec::new()
    }
    /// Its GPU form's bounds on `report gpu-stiff`'s regimes where it does
    /// not hold [`crate::technique::bounds::DEFAULT_BOUND`].
    fn stiff_bounds(&self) -> &'static [crate::technique::bounds::StiffBound] {
        &[]
    }
}

/// Every textured technique.
pub static TECHNIQUES: &[&dyn TexturedTechnique] = &[
    &reference::LAMBERT,
    &dct::LambertDct,
    &blocks::LAMBERT,
    &ltc::LAMBERT,
    &reference::PHONG,
    &blocks::PHONG,
    &ltc::PHONG,
];

/// The technique named `name`.
pub fn find(name: &str) -> Option<&'static dyn TexturedTechnique> {
    TECHNIQUES.iter().copied().find(|t| t.name() == name)
}

/// A textured-light method (a technique's handle).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum TexturedMethod {
    LambertReference,
    LambertDct(usize),
    LambertBlocks(usize),
    LambertLtc,
    PhongReference,
    PhongBlocks(usize),
    PhongLtc,
}

impl TexturedMethod {
    /// The technique this handle names: the one place a handle is matched.
    pub fn technique(self) -> &'static dyn TexturedTechnique {
        match self {
            TexturedMethod::LambertReference => &reference::LAMBERT,
            TexturedMethod::LambertDct(_) => &dct::LambertDct,
            TexturedMethod::LambertBlocks(_) => &blocks::LAMBERT,
            TexturedMethod::LambertLtc => &ltc::LAMBERT,
            TexturedMethod::PhongReference => &reference::PHONG,
            TexturedMethod::PhongBlocks(_) => &blocks::PHONG,
            TexturedMethod::PhongLtc => &ltc::PHONG,
        }
    }

    pub fn param(self) -> Option<usize> {
        match self {
            TexturedMethod::LambertDct(k)
            | TexturedMethod::LambertBlocks(k)
            | TexturedMethod::PhongBlocks(k) => Some(k),
            _ => None,
        }
    }

    pub fn entry(self) -> &'static Entry {
        methods::find(TEXTURED_METHODS, self.technique().name())
            .expect("every technique is registered")
    }

    pub fn quantity(self) -> Quantity {
        self.technique().quantity()
    }

    /// Whether it computes the lobe integral `S`.
    pub fn is_phong(self) -> bool {
        self.quantity() == Quantity::Lobe
    }

    /// The largest shininess it takes if it takes only integers: the
    /// exact lobe forms' (an `E` method takes no shininess).
    pub fn integer_shininess_max(self) -> Option<f64> {
        (self.is_phong() && self.technique().integer_shininess()).then_some(EXACT_MAX_SHININESS)
    }

    /// Its GPU form's stated bounds ([`TexturedTechnique::stiff_bounds`]).
    pub fn stiff_bounds(self) -> &'static [crate::technique::bounds::StiffBound] {
        self.technique().stiff_bounds()
    }

    /// None is (Monte Carlo on a textured light is an area method's).
    pub fn is_monte_carlo(self) -> bool {
        false
    }

    /// The method that gives `E` when shading with this one.
    pub fn irradiance_method(self) -> TexturedMethod {
        self.technique().irradiance_pair(self.param())
    }

    /// The texel sum of the same quantity: its reference.
    pub fn reference(self) -> TexturedMethod {
        reference_of(self.quantity())
    }

    /// Parses a name the shader accepts.
    pub fn parse_gpu(s: &str) -> Result<TexturedMethod, ShadingError> {
        handle::parse(s, true)
    }

    /// A `render`/`view --textured-method` value: `none` (textured lights
    /// off) or a GPU method.
    pub fn parse_frame(s: &str) -> Result<Option<TexturedMethod>, ShadingError> {
        if s == methods::NONE_NAME {
            return Ok(None);
        }
        TexturedMethod::parse_gpu(s)
            .map_err(|gpu_err| match s.parse::<TexturedMethod>() {
                Ok(m) => ShadingError::Invalid(format!("{m} is CPU-only (closedlight eval)")),
                Err(_) => gpu_err,
            })
            .map(Some)
    }

    /// The data the lighting shader reads for one light with `tex`.
    pub fn gpu_data(self, tex: &LightTexture) -> Option<Vec<[f32; 4]>> {
        self.technique().gpu_data(tex, self.param())
    }
}

/// The texel sum of quantity `q`: the reference of every textured method
/// of that quantity.
pub fn reference_of(q: Quantity) -> TexturedMethod {
    match q {
        Quantity::Lobe => TexturedMethod::PhongReference,
        _ => TexturedMethod::LambertReference,
    }
}

handle::kind_handle!(
    TexturedMethod,
    TEXTURED_METHODS,
    "textured-light method",
    "",
    ShadingError,
    ShadingError::Invalid
);

data::method_frame_data!(TexturedMethod, |m, slot, _env| Ok(Some(
    m.technique().frame_data(slot)
)));

/// Every GPU textured method at `K` (for the parameterised ones), in
/// registry order.
pub fn gpu_methods_at(k: usize) -> Vec<TexturedMethod> {
    TEXTURED_METHODS
        .iter()
        .filter(|e| e.gpu.is_some())
        .filter_map(|e| find(e.name).map(|t| t.method(e.param.map(|_| k))))
        .collect()
}

/// The constant texture 1: what a light without a texture is to these methods.
pub fn white() -> &'static LightTexture {
    static WHITE: OnceLock<LightTexture> = OnceLock::new();
    WHITE.get_or_init(|| LightTexture::new("(constant)", 1, 1, vec![[1.0; 3]]).expect("valid"))
}

/// The inputs `method` takes for `light` at `p`, `n` (the CPU's and the
/// GPU's: `eval` and `eval --gpu` refuse the same lines): the unit normal
/// and the mirror direction and shininess (`n` and 0 for a Lambert method).
pub fn check_textured_inputs(
    method: TexturedMethod,
    light: &Emitter,
    p: DVec3,
    n: DVec3,
    lobe: Option<Lobe>,
) -> Result<(DVec3, DVec3, f64), ShadingError> {
    // The checks every area method makes (p finite, n and r unit, the
    // shininess finite and non-negative), then the textured ones.
    let (n, lobe) = check_area_inputs(AreaMethod::LambertExact, p, n, lobe)?;
    if light.shape() != crate::shading::LightShape::Area {
        return Err(ShadingError::Invalid(format!(
            "{method} takes a rectangle light (a point or line light has no texture)"
        )));
    }
    if light.is_two_sided() && light.texture().is_some() {
        return Err(ShadingError::Invalid(
            "a textured light is one-sided (\"two_sided\" with a texture)".into(),
        ));
    }
    let (r, s) = match lobe {
        Some(l) => (l.r, l.shininess),
        None if method.is_phong() => {
            return Err(ShadingError::Invalid(format!(
                "{method} needs \"r\" and \"shininess\""
            )));
        }
        None => (n, 0.0),
    };
    if method
        .integer_shininess_max()
        .is_some_and(|max| s.fract() != 0.0 || s > max)
    {
        return Err(ShadingError::Invalid(format!(
            "{method} needs an integer shininess <= {EXACT_MAX_SHININESS}, got {s}"
        )));
    }
    Ok((n, r, s))
}

/// Evaluates `method` for `light` (its texture, or the constant 1) at `p`
/// with normal `n`: `E` for Lambert methods, `S` for Phong methods, which
/// need `lobe` (and the integer-shininess ones an integer `s`).
pub fn evaluate_textured(
    method: TexturedMethod,
    light: &Emitter,
    p: DVec3,
    n: DVec3,
    lobe: Option<Lobe>,
) -> Result<Estimate, ShadingError> {
    let (n, r, s) = check_textured_inputs(method, light, p, n, lobe)?;
    let tex: &LightTexture = match light.texture() {
        Some(t) => t,
        None => white(),
    };
    let g = light.geom::<f64>();
    let k = method.technique().kernel(&TexturedArgs {
        g: &g,
        tex,
        p: V3::from_d(p),
        n: V3::from_d(n),
        r: V3::from_d(r),
        s,
        param: method.param(),
    });
    let i = light.intensity();
    let mut rgb = [0.0; 3];
    let mut k = k;
    if light.is_two_sided() {
        // Untextured and two-sided: the flipped face as well.
        let back = method.technique().kernel(&TexturedArgs {
            g: &g.flipped(),
            tex,
            p: V3::from_d(p),
            n: V3::from_d(n),
            r: V3::from_d(r),
            s,
            param: method.param(),
        });
        for c in 0..3 {
            k[c] += back[c];
        }
    }
    for c in 0..3 {
        rgb[c] = i[c] * k[c];
    }
    Ok(Estimate { rgb, stderr: None })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gpu_methods_have_gpu_data_and_pair_with_an_irradiance_method() {
        for e in TEXTURED_METHODS
            .iter()
            .filter(|e| e.name != methods::NONE_NAME)
        {
            let m = find(e.name)
                .expect("checked by technique::tests")
                .method(e.param.map(|p| p.min));
            assert_eq!(m.gpu_data(white()).is_some(), e.gpu.is_some(), "{}", e.name);
            let pair = m.irradiance_method();
            assert_eq!(pair.quantity(), Quantity::Irradiance);
        }
    }
}
