//! Materials (the Phong-like model of docs/math.md section 0) and their
//! textures: sRGB or linear texels, mip chains, samplers, UV transforms
//! (`KHR_texture_transform`), and the per-pixel glTF terms the G-buffer
//! pass evaluates (docs/math.md section 13): metallic-roughness mapped to
//! the Phong-like material, tangent-space normal maps, occlusion and
//! emission.

use std::sync::Arc;

/// A material: `albedo/pi` diffuse plus the normalised Phong-like lobe,
/// and emitted radiance. Without [`Material::pbr`] the albedo is multiplied
/// by the base colour texture where there is one; with it the G-buffer
/// pass maps base colour, metallic and roughness (factor times texture) to
/// albedo, specular and shininess per pixel.
#[derive(Clone, Debug, Default)]
pub struct Material {
    pub albedo: [f64; 3],
    pub specular: [f64; 3],
    pub shininess: f64,
    pub base_color_texture: Option<TextureRef>,
    /// glTF metallic-roughness factors (and texture), mapped per pixel.
    pub pbr: Option<Pbr>,
    /// A tangent-space normal map (the mesh then has tangents).
    pub normal_texture: Option<NormalTexture>,
    /// Ambient occlusion, applied to environment light only.
    pub occlusion_texture: Option<OcclusionTexture>,
    /// Emitted radiance (glTF `emissiveFactor` times
    /// `KHR_materials_emissive_strength`), times `emissive_texture`.
    pub emissive: [f64; 3],
    pub emissive_texture: Option<TextureRef>,
}

/// glTF metallic-roughness inputs: the G-buffer pass evaluates
/// [`material_from_pbr`] per pixel from `base_color` times the base colour
/// texture, `metallic` times the texture's blue channel and `roughness`
/// times its green channel.
#[derive(Clone, Debug)]
pub struct Pbr {
    pub base_color: [f64; 3],
    pub metallic: f64,
    pub roughness: f64,
    pub metallic_roughness_texture: Option<TextureRef>,
}

#[derive(Clone, Debug)]
pub struct NormalTexture {
    pub texture: TextureRef,
    /// glTF `normalTexture.scale`: multiplies the map's x and y.
    pub scale: f64,
}

#[derive(Clone, Debug)]
pub struct OcclusionTexture {
    pub texture: TextureRef,
    /// glTF `occlusionTexture.strength`: `ao = 1 + strength (texel.r - 1)`.
    pub strength: f64,
}

/// The texture slots of a material, in the G-buffer pass's binding order.
pub const TEXTURE_SLOTS: [&str; 5] = [
    "base colour",
    "metallic-roughness",
    "normal",
    "occlusion",
    "emissive",
];

/// A texture as one material slot uses it: the image and the UV transform.
#[derive(Clone, Debug)]
pub struct TextureRef {
    pub texture: Arc<Texture>,
    pub transform: UvTransform,
}

impl std::ops::Deref for TextureRef {
    type Target = Texture;
    fn deref(&self) -> &Texture {
        &self.texture
    }
}

impl TextureRef {
    /// `texture` with the identity UV transform.
    pub fn new(texture: Arc<Texture>) -> TextureRef {
        TextureRef {
            texture,
            transform: UvTransform::default(),
        }
    }
}

/// `KHR_texture_transform`: `uv' = T(offset) R(rotation) S(scale) uv`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct UvTransform {
    pub offset: [f64; 2],
    /// Radians; positive rotates the UVs clockwise in the image (the
    /// extension's matrix `[cos sin; -sin cos]`).
    pub rotation: f64,
    pub scale: [f64; 2],
}

impl Default for UvTransform {
    fn default() -> UvTransform {
        UvTransform {
            offset: [0.0; 2],
            rotation: 0.0,
            scale: [1.0; 2],
        }
    }
}

impl UvTransform {
    /// The two rows of the 2x3 matrix the G-buffer pass applies.
    pub fn rows(&self) -> [[f64; 3]; 2] {
        let (s, c) = self.rotation.sin_cos();
        let [sx, sy] = self.scale;
        [
            [c * sx, s * sy, self.offset[0]],
            [-s * sx, c * sy, self.offset[1]],
        ]
    }
}

/// The Rust twin of `uv_transform` in `shaders/gbuffer.frag`: `rows`
/// applied to `(u, v, 1)`.
pub fn uv_transform(rows: [[f64; 3]; 2], uv: [f64; 2]) -> [f64; 2] {
    let f = |r: [f64; 3]| r[0] * uv[0] + r[1] * uv[1] + r[2];
    [f(rows[0]), f(rows[1])]
}

/// The Rust twin of `uv_linear` in `shaders/gbuffer.frag`: the linear part
/// of `rows` applied to a UV difference `d` (how the pass carries UV
/// derivatives through a transform), so that
/// `uv_transform(rows, a) - uv_transform(rows, b) = uv_linear(rows, a - b)`.
pub fn uv_linear(rows: [[f64; 3]; 2], d: [f64; 2]) -> [f64; 2] {
    let f = |r: [f64; 3]| r[0] * d[0] + r[1] * d[1];
    [f(rows[0]), f(rows[1])]
}

/// The Rust twin of `material_from_pbr` in `shaders/gbuffer.frag`: the
/// Phong-like albedo, specular and shininess of a glTF metallic-roughness
/// material (docs/math.md section 13.1):
///
/// ```text
/// albedo    = base (1 - metallic)
/// specular  = 0.04 (1 - metallic) + base metallic
/// shininess = round(2 / alpha^2 - 2), alpha = max(roughness^2, 1e-3), in [0, 10000]
/// ```
pub fn material_from_pbr(base: [f64; 3], metallic: f64, roughness: f64) -> Material {
    let metallic = metallic.clamp(0.0, 1.0);
    let alpha = roughness.clamp(0.0, 1.0).powi(2).max(1e-3);
    let shininess = (2.0 / (alpha * alpha) - 2.0).clamp(0.0, 10000.0).round();
    Material {
        albedo: base.map(|c| c * (1.0 - metallic)),
        specular: base.map(|c| 0.04 * (1.0 - metallic) + c * metallic),
        shininess,
        ..Material::default()
    }
}

/// The Rust twin of `perturb_normal` in `shaders/gbuffer.frag`: the
/// MikkTSpace pixel-shader convention (docs/math.md section 13.2). `n` and
/// `t` are the interpolated, unnormalised vertex normal and tangent, `sign`
/// the tangent's handedness, `texel` the normal map's linear value in
/// [0, 1]^3:
///
/// ```text
/// m = (2 texel - 1) (scale, scale, 1),  b = sign (n x t),
/// n' = normalize(m.x t + m.y b + m.z n)
/// ```
pub fn perturb_normal(
    n: glam::DVec3,
    t: glam::DVec3,
    sign: f64,
    texel: [f64; 3],
    scale: f64,
) -> glam::DVec3 {
    let m = glam::DVec3::new(
        (2.0 * texel[0] - 1.0) * scale,
        (2.0 * texel[1] - 1.0) * scale,
        2.0 * texel[2] - 1.0,
    );
    let b = sign * n.cross(t);
    (m.x * t + m.y * b + m.z * n).normalize_or(n.normalize_or_zero())
}

impl Material {
    /// Whether the material has a specular term (any channel above 0;
    /// a metallic-roughness material always has, its dielectric 0.04).
    pub fn has_specular(&self) -> bool {
        self.pbr.is_some() || self.specular.iter().any(|&c| c > 0.0)
    }

    /// Whether the material emits light.
    pub fn has_emission(&self) -> bool {
        self.emissive.iter().any(|&c| c > 0.0)
    }

    /// The texture of each slot, in [`TEXTURE_SLOTS`] order.
    pub fn texture_slots(&self) -> [Option<&TextureRef>; 5] {
        [
            self.base_color_texture.as_ref(),
            self.pbr
                .as_ref()
                .and_then(|p| p.metallic_roughness_texture.as_ref()),
            self.normal_texture.as_ref().map(|t| &t.texture),
            self.occlusion_texture.as_ref().map(|t| &t.texture),
            self.emissive_texture.as_ref(),
        ]
    }
}

/// How a texture is sampled (glTF sampler semantics).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Wrap {
    Repeat,
    ClampToEdge,
    MirroredRepeat,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct SamplerDesc {
    pub wrap_s: Wrap,
    pub wrap_t: Wrap,
    /// Linear (true) or nearest magnification.
    pub mag_linear: bool,
    /// Linear (true) or nearest minification within a level.
    pub min_linear: bool,
    /// Linear (true) or nearest between mip levels; `None`: base level only.
    pub mip_linear: Option<bool>,
}

/// An RGBA8 image with its mip chain (level 0 first; each level half the
/// previous, averaged in linear light): sRGB-encoded colour (base colour,
/// emission) or linear data (normal, occlusion, metallic-roughness maps).
#[derive(Debug)]
pub struct Texture {
    pub name: String,
    pub levels: Vec<(u32, u32, Vec<u8>)>,
    pub sampler: SamplerDesc,
    /// Whether texels are sRGB-encoded (the GPU image is then `_SRGB`).
    pub srgb: bool,
}

fn srgb_to_linear(c: u8) -> f64 {
    let x = c as f64 / 255.0;
    if x <= 0.04045 {
        x / 12.92
    } else {
        ((x + 0.055) / 1.055).powf(2.4)
    }
}

fn linear_to_srgb(x: f64) -> u8 {
    let y = if x <= 0.0031308 {
        12.92 * x
    } else {
        1.055 * x.powf(1.0 / 2.4) - 0.055
    };
    (y.clamp(0.0, 1.0) * 255.0 + 0.5) as u8
}

impl Texture {
    /// Builds the mip chain of an sRGB RGBA8 image (box filter in linear
    /// light; alpha averaged linearly).
    pub fn new(
        name: String,
        width: u32,
        height: u32,
        rgba: Vec<u8>,
        sampler: SamplerDesc,
    ) -> Texture {
        Texture::with_encoding(name, width, height, rgba, sampler, true)
    }

    /// [`Texture::new`] for sRGB (`srgb`) or linear texels.
    pub fn with_encoding(
        name: String,
        width: u32,
        height: u32,
        rgba: Vec<u8>,
        sampler: SamplerDesc,
        srgb: bool,
    ) -> Texture {
        let decode = |c: u8| {
            if srgb {
                srgb_to_linear(c)
            } else {
                c as f64 / 255.0
            }
        };
        let encode = |x: f64| {
            if srgb {
                linear_to_srgb(x)
            } else {
                (x.clamp(0.0, 1.0) * 255.0 + 0.5) as u8
            }
        };
        let mut levels = vec![(width, height, rgba)];
        while sampler.mip_linear.is_some() {
            let (w, h, ref prev) = *levels.last().unwrap();
            if w == 1 && h == 1 {
                break;
            }
            let (nw, nh) = ((w / 2).max(1), (h / 2).max(1));
            let mut next = vec![0u8; (nw * nh * 4) as usize];
            for y in 0..nh {
                for x in 0..nw {
                    let mut acc = [0.0f64; 4];
                    for (dx, dy) in [(0, 0), (1, 0), (0, 1), (1, 1)] {
                        let sx = (2 * x + dx).min(w - 1);
                        let sy = (2 * y + dy).min(h - 1);
                        let i = ((sy * w + sx) * 4) as usize;
                        for c in 0..3 {
                            acc[c] += decode(prev[i + c]);
                        }
                        acc[3] += prev[i + 3] as f64 / 255.0;
                    }
                    let o = ((y * nw + x) * 4) as usize;
                    for c in 0..3 {
                        next[o + c] = encode(acc[c] / 4.0);
                    }
                    next[o + 3] = (acc[3] / 4.0 * 255.0 + 0.5) as u8;
                }
            }
            levels.push((nw, nh, next));
        }
        Texture {
            name,
            levels,
            sampler,
            srgb,
        }
    }

    /// The texture as a function of `uv` (unnormalised coordinates, wrapped
    /// by its sampler): level 0's linear texels (decoded before filtering,
    /// as the GPU's sRGB formats are), bilinear between texel centres, or
    /// the nearest texel where the sampler magnifies by nearest (its
    /// magnification filter decides, whatever its minification). The CPU
    /// footprint reference reads textures so: what the pixel's footprint
    /// then averages is the image itself, not a mip level.
    pub fn sample_level0(&self, uv: [f64; 2]) -> [f64; 3] {
        let (w, h, _) = self.levels[0];
        let wrap = |i: i64, n: u32, mode: Wrap| -> u32 {
            let n = n as i64;
            (match mode {
                Wrap::Repeat => i.rem_euclid(n),
                Wrap::ClampToEdge => i.clamp(0, n - 1),
                Wrap::MirroredRepeat => {
                    let k = i.rem_euclid(2 * n);
                    if k < n { k } else { 2 * n - 1 - k }
                }
            }) as u32
        };
        let texel = |x: i64, y: i64| {
            self.linear_texel(
                wrap(x, w, self.sampler.wrap_s),
                wrap(y, h, self.sampler.wrap_t),
            )
        };
        let (x, y) = (uv[0] * w as f64 - 0.5, uv[1] * h as f64 - 0.5);
        if !self.sampler.mag_linear {
            return texel((x + 0.5).floor() as i64, (y + 0.5).floor() as i64);
        }
        let (x0, y0) = (x.floor(), y.floor());
        let (fx, fy) = (x - x0, y - y0);
        let (x0, y0) = (x0 as i64, y0 as i64);
        let (a, b) = (texel(x0, y0), texel(x0 + 1, y0));
        let (c, d) = (texel(x0, y0 + 1), texel(x0 + 1, y0 + 1));
        std::array::from_fn(|k| {
            (a[k] * (1.0 - fx) + b[k] * fx) * (1.0 - fy) + (c[k] * (1.0 - fx) + d[k] * fx) * fy
        })
    }

    /// The linear RGB of texel `(x, y)` of level 0 (what the GPU's decode
    /// returns, for tests).
    pub fn linear_texel(&self, x: u32, y: u32) -> [f64; 3] {
        let (w, _, ref data) = self.levels[0];
        let i = ((y * w + x) * 4) as usize;
        let d = |c: u8| {
            if self.srgb {
                srgb_to_linear(c)
            } else {
                c as f64 / 255.0
            }
        };
        [d(data[i]), d(data[i + 1]), d(data[i + 2])]
    }
}
