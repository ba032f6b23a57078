//! Materials (the Phong-like model of docs/math.md section 0) and base
//! colour textures: sRGB texels, mip chains built in linear light, samplers.

/// A material: `albedo/pi` diffuse plus the normalised Phong-like lobe;
/// the albedo is multiplied by the base colour texture where there is one.
#[derive(Clone, Debug)]
pub struct Material {
    pub albedo: [f64; 3],
    pub specular: [f64; 3],
    pub shininess: f64,
    pub base_color_texture: Option<std::sync::Arc<Texture>>,
}

impl Material {
    /// Whether the material has a specular term (any channel above 0).
    pub fn has_specular(&self) -> bool {
        self.specular.iter().any(|&c| c > 0.0)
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

/// An sRGB-encoded RGBA8 image with its mip chain (level 0 first; each
/// level half the previous, averaged in linear space).
#[derive(Debug)]
pub struct Texture {
    pub name: String,
    pub levels: Vec<(u32, u32, Vec<u8>)>,
    pub sampler: SamplerDesc,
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
                            acc[c] += srgb_to_linear(prev[i + c]);
                        }
                        acc[3] += prev[i + 3] as f64 / 255.0;
                    }
                    let o = ((y * nw + x) * 4) as usize;
                    for c in 0..3 {
                        next[o + c] = linear_to_srgb(acc[c] / 4.0);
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
        }
    }

    /// The linear RGB of texel `(x, y)` of level 0 (what the GPU's sRGB
    /// decode returns, for tests).
    pub fn linear_texel(&self, x: u32, y: u32) -> [f64; 3] {
        let (w, _, ref data) = self.levels[0];
        let i = ((y * w + x) * 4) as usize;
        [
            srgb_to_linear(data[i]),
            srgb_to_linear(data[i + 1]),
            srgb_to_linear(data[i + 2]),
        ]
    }
}
