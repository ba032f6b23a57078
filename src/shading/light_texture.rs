//! [`LightTexture`]: the radiance pattern of a textured rectangle light
//! (docs/math.md section 17). The light's radiance at `q(u, v)` is its
//! `radiance` times the texel that covers `(u, v)`: texel `(i, j)`, row `i`
//! from the image's top and column `j` from its left, covers
//! `u in [j/W, (j+1)/W]` along `edge1` and `v in [i/H, (i+1)/H]` along
//! `edge2`. The texture is piecewise constant; every prepared form here
//! (block means, the mip pyramid, the DCT) is computed from that function
//! exactly, not from point samples.

use super::env_dct::DctFace;
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex, OnceLock};
use thiserror::Error;

/// The largest side a light texture may have.
pub const MAX_SIDE: usize = 4096;
/// The most texels a light texture may have (2048^2: the reference sums
/// every texel's rectangle, and the GPU data holds the mip pyramid).
pub const MAX_TEXELS: usize = 2048 * 2048;
/// The most DCT terms per axis the methods take (`lambert-textured-dct:K`).
pub const DCT_MAX: usize = 32;

/// Why a texture was refused: each one line, naming the file.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum TextureError {
    #[error("light texture {}: {reason}", path.display())]
    Io { path: PathBuf, reason: String },
    #[error("light texture {}: {reason}", path.display())]
    Decode { path: PathBuf, reason: String },
    #[error("light texture {}: {count} texel values are NaN or infinite", path.display())]
    NonFinite { path: PathBuf, count: usize },
    #[error("light texture {}: {count} texel values are negative", path.display())]
    Negative { path: PathBuf, count: usize },
    #[error(
        "light texture {}: {width}x{height} is too large (at most {MAX_SIDE} per side and {MAX_TEXELS} texels)",
        path.display()
    )]
    TooLarge {
        path: PathBuf,
        width: usize,
        height: usize,
    },
    #[error("light texture {}: the image is empty ({width}x{height})", path.display())]
    Empty {
        path: PathBuf,
        width: usize,
        height: usize,
    },
}

/// A light's texture: linear RGB texels, row-major from the top row.
#[derive(Debug)]
pub struct LightTexture {
    /// Where it came from (errors and reports name it).
    pub name: String,
    pub width: usize,
    pub height: usize,
    pub texels: Vec<[f64; 3]>,
    /// The mean texel: the light's mean radiance factor.
    pub mean: [f64; 3],
    /// Negative values of the file clamped to 0 (as environment maps'; a
    /// filtered EXR often has a few), for the loader's warning.
    pub clamped_negative: usize,
    /// A 64-bit fingerprint of the size and texels (FNV-1a of their bits):
    /// tells one texture from another without comparing them (the
    /// renderer keys its GPU copies by it).
    pub content_id: u64,
    dct: OnceLock<Vec<[f64; 3]>>,
    pyramid: OnceLock<Vec<Level>>,
    blocks: Mutex<Vec<(usize, Blocks)>>,
    dct_faces: Mutex<Vec<(usize, Arc<DctFace>)>>,
}

/// A `k x k` grid of block means, shared.
pub type Blocks = Arc<Vec<[f64; 3]>>;

impl PartialEq for LightTexture {
    fn eq(&self, other: &Self) -> bool {
        self.width == other.width && self.height == other.height && self.texels == other.texels
    }
}

/// One level of the mip pyramid: the texture's exact area means over a
/// `w x h` grid of the unit square.
#[derive(Debug, Clone)]
pub struct Level {
    pub w: usize,
    pub h: usize,
    pub texels: Vec<[f64; 3]>,
}

fn srgb_decode(c: f32) -> f64 {
    let c = c as f64;
    if c <= 0.04045 {
        c / 12.92
    } else {
        ((c + 0.055) / 1.055).powf(2.4)
    }
}

impl LightTexture {
    /// A texture from texels (row-major, top row first); `name` for messages.
    pub fn new(
        name: &str,
        width: usize,
        height: usize,
        texels: Vec<[f64; 3]>,
    ) -> Result<LightTexture, TextureError> {
        let path = PathBuf::from(name);
        if width == 0 || height == 0 || texels.len() != width * height {
            return Err(TextureError::Empty {
                path,
                width,
                height,
            });
        }
        if width > MAX_SIDE || height > MAX_SIDE || width * height > MAX_TEXELS {
            return Err(TextureError::TooLarge {
                path,
                width,
                height,
            });
        }
        let count = texels.iter().flatten().filter(|x| !x.is_finite()).count();
        if count > 0 {
            return Err(TextureError::NonFinite { path, count });
        }
        let count = texels.iter().flatten().filter(|&&x| x < 0.0).count();
        if count > 0 {
            return Err(TextureError::Negative { path, count });
        }
        let mut mean = [0.0; 3];
        for t in &texels {
            for c in 0..3 {
                mean[c] += t[c];
            }
        }
        let n = texels.len() as f64;
        let mut content_id: u64 = 0xcbf2_9ce4_8422_2325;
        let bits = [width as u64, height as u64]
            .into_iter()
            .chain(texels.iter().flatten().map(|x| x.to_bits()));
        for b in bits {
            content_id = (content_id ^ b).wrapping_mul(0x0000_0100_0000_01b3);
        }
        Ok(LightTexture {
            content_id,
            name: name.to_string(),
            width,
            height,
            texels,
            mean: mean.map(|m| m / n),
            clamped_negative: 0,
            dct: OnceLock::new(),
            pyramid: OnceLock::new(),
            blocks: Mutex::new(Vec::new()),
            dct_faces: Mutex::new(Vec::new()),
        })
    }

    /// Reads PNG (decoded from sRGB), OpenEXR or Radiance HDR (linear);
    /// negative values are clamped to 0 and counted in `clamped_negative`.
    pub fn load(path: &Path) -> Result<Arc<LightTexture>, TextureError> {
        let bytes = std::fs::read(path).map_err(|e| TextureError::Io {
            path: path.to_path_buf(),
            reason: e.to_string(),
        })?;
        let png = bytes.starts_with(b"\x89PNG");
        let img = crate::image_io::decode_hdr_image(path, &bytes).map_err(|e| {
            use crate::image_io::ImageError;
            match e {
                ImageError::NonFinite { count, .. } => TextureError::NonFinite {
                    path: path.to_path_buf(),
                    count,
                },
                ImageError::Decode { reason, .. } | ImageError::Io { reason, .. } => {
                    TextureError::Decode {
                        path: path.to_path_buf(),
                        reason,
                    }
                }
            }
        })?;
        let texels = img
            .texels
            .iter()
            .map(|t| t.map(|c| if png { srgb_decode(c) } else { c as f64 }))
            .collect();
        let name = path.display().to_string();
        let mut t = LightTexture::new(&name, img.width, img.height, texels)?;
        t.clamped_negative = img.clamped_negative;
        Ok(Arc::new(t))
    }

    /// The texel at `(u, v)` (clamped to the square): what the light
    /// emits there, per unit of its radiance.
    pub fn at(&self, u: f64, v: f64) -> [f64; 3] {
        let j = ((u * self.width as f64).floor().max(0.0) as usize).min(self.width - 1);
        let i = ((v * self.height as f64).floor().max(0.0) as usize).min(self.height - 1);
        self.texels[i * self.width + j]
    }

    /// The exact means of the texture over a `kw x kh` grid of equal
    /// cells of the unit square (row-major, top row first): texels a cell
    /// boundary cuts count by the fraction inside.
    pub fn block_means(&self, kw: usize, kh: usize) -> Vec<[f64; 3]> {
        let wu = overlap_weights(self.width, kw);
        let wv = overlap_weights(self.height, kh);
        // Rows first: per texture row, the kw column means.
        let mut rows = vec![[0.0; 3]; self.height * kw];
        for i in 0..self.height {
            for &(b, j, w) in &wu {
                let t = self.texels[i * self.width + j];
                let r = &mut rows[i * kw + b];
                for c in 0..3 {
                    r[c] += w * t[c];
                }
            }
        }
        let mut out = vec![[0.0; 3]; kw * kh];
        for &(b, i, w) in &wv {
            for a in 0..kw {
                let t = rows[i * kw + a];
                let o = &mut out[b * kw + a];
                for c in 0..3 {
                    o[c] += w * t[c];
                }
            }
        }
        out
    }

    /// [`LightTexture::block_means`] on a `k x k` grid, computed once per
    /// `k` and kept (the block methods read it at every shading point).
    pub fn blocks(&self, k: usize) -> Blocks {
        let mut cache = self.blocks.lock().unwrap_or_else(|e| e.into_inner());
        if let Some((_, b)) = cache.iter().find(|(kk, _)| *kk == k) {
            return b.clone();
        }
        let b = Arc::new(self.block_means(k, k));
        cache.push((k, b.clone()));
        b
    }

    /// The mip pyramid: level 0 is the texture, each next level halves
    /// both sides (rounding up) down to 1 x 1, every level the exact area
    /// means of the texture over its grid.
    pub fn pyramid(&self) -> &[Level] {
        self.pyramid.get_or_init(|| {
            let mut levels = vec![Level {
                w: self.width,
                h: self.height,
                texels: self.texels.clone(),
            }];
            let (mut w, mut h) = (self.width, self.height);
            while w > 1 || h > 1 {
                w = w.div_ceil(2);
                h = h.div_ceil(2);
                levels.push(Level {
                    w,
                    h,
                    texels: self.block_means(w, h),
                });
            }
            levels
        })
    }

    /// The DCT coefficients of the piecewise-constant texture, `DCT_MAX`
    /// per axis: index `j DCT_MAX + i`, `c_ij = a_i a_j integral t(u, v)
    /// cos(pi i u) cos(pi j v) du dv` with `a_0 = 1`, `a_i = 2`, so that
    /// `t ~= sum c_ij cos(pi i u) cos(pi j v)` converges to `t` in the
    /// mean as the truncation grows (docs/math.md section 17.3).
    pub fn dct(&self) -> &[[f64; 3]] {
        self.dct.get_or_init(|| {
            let k = DCT_MAX;
            let bu = cosine_cell_integrals(self.width, k);
            let bv = cosine_cell_integrals(self.height, k);
            let mut rows = vec![[0.0; 3]; self.height * k];
            for i in 0..self.height {
                for jj in 0..self.width {
                    let t = self.texels[i * self.width + jj];
                    for a in 0..k {
                        let w = bu[a * self.width + jj];
                        let r = &mut rows[i * k + a];
                        for c in 0..3 {
                            r[c] += w * t[c];
                        }
                    }
                }
            }
            let mut out = vec![[0.0; 3]; k * k];
            for i in 0..self.height {
                for b in 0..k {
                    let w = bv[b * self.height + i];
                    for a in 0..k {
                        let t = rows[i * k + a];
                        let o = &mut out[b * k + a];
                        for c in 0..3 {
                            o[c] += w * t[c];
                        }
                    }
                }
            }
            out
        })
    }

    /// The side-and-chord tables of [`LightTexture::dct`] truncated to
    /// `k x k` (`k <= DCT_MAX`), made once per `k` and kept.
    pub fn dct_face(&self, k: usize) -> Arc<DctFace> {
        let mut cache = self.dct_faces.lock().unwrap_or_else(|e| e.into_inner());
        if let Some((_, f)) = cache.iter().find(|(kk, _)| *kk == k) {
            return f.clone();
        }
        let f = Arc::new(DctFace::new(self.dct(), DCT_MAX, k));
        cache.push((k, f.clone()));
        f
    }
}

/// `(cell, texel, weight)`: texel `t` of `n` covers the fraction `weight`
/// of cell `b` of `k` (so each cell's weights sum to 1).
fn overlap_weights(n: usize, k: usize) -> Vec<(usize, usize, f64)> {
    let mut out = Vec::new();
    for b in 0..k {
        // Cell b is [b/k, (b+1)/k]: texels [b n/k, (b+1) n/k] in texel units.
        let (lo, hi) = (
            b as f64 * n as f64 / k as f64,
            (b + 1) as f64 * n as f64 / k as f64,
        );
        let first = lo.floor() as usize;
        let last = (hi.ceil() as usize).min(n);
        for t in first..last {
            let w = (hi.min((t + 1) as f64) - lo.max(t as f64)).max(0.0);
            if w > 0.0 {
                out.push((b, t, w / (hi - lo)));
            }
        }
    }
    out
}

/// `a_i integral over cell t of [0, 1]'s n cells of cos(pi i x) dx`, index
/// `i n + t`: `1/n` for `i = 0`, `2 (sin(pi i (t+1)/n) - sin(pi i t/n))/(pi i)`.
fn cosine_cell_integrals(n: usize, k: usize) -> Vec<f64> {
    use std::f64::consts::PI;
    let mut out = vec![0.0; k * n];
    for i in 0..k {
        for t in 0..n {
            out[i * n + t] = if i == 0 {
                1.0 / n as f64
            } else {
                let w = PI * i as f64;
                let (a, b) = (t as f64 / n as f64, (t + 1) as f64 / n as f64);
                // sin(w b) - sin(w a) = 2 cos(w (a+b)/2) sin(w (b-a)/2): no cancellation.
                2.0 * 2.0 * (w * 0.5 * (a + b)).cos() * (w * 0.5 * (b - a)).sin() / w
            };
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn checker() -> LightTexture {
        let texels = (0..15)
            .map(|k| [(k % 2) as f64, (k % 3) as f64 * 0.5, 1.0 + k as f64])
            .collect();
        LightTexture::new("checker", 5, 3, texels).unwrap()
    }

    #[test]
    fn block_means_are_area_means_and_keep_the_total() {
        let t = checker();
        for (kw, kh) in [(1, 1), (2, 2), (3, 2), (5, 3), (7, 4)] {
            let b = t.block_means(kw, kh);
            let mean: f64 = b.iter().map(|x| x[2]).sum::<f64>() / (kw * kh) as f64;
            assert!((mean - t.mean[2]).abs() < 1e-12, "{kw}x{kh}");
        }
        // At the texture's own size the blocks are the texels.
        assert_eq!(t.block_means(5, 3), t.texels);
        // A cell inside one texel is that texel: 10 x 6 halves each texel.
        let b = t.block_means(10, 6);
        assert_eq!(b[0], t.texels[0]);
        assert_eq!(b[6 * 10 - 1], t.texels[14]);
    }

    #[test]
    fn dct_reconstructs_the_texture_in_the_mean() {
        use std::f64::consts::PI;
        let t = checker();
        let c = t.dct();
        // c_00 is the mean; the series at a texel centre nears the texel
        // as the truncation grows (to the error of a jump's cosine series).
        assert!((c[0][2] - t.mean[2]).abs() < 1e-12);
        // The exact L2 identity: integral t^2 = sum c_ij^2 / (a_i a_j) over
        // all terms; the truncated sum is below it and close.
        let l2: f64 = t.texels.iter().map(|x| x[0] * x[0]).sum::<f64>() / 15.0;
        let mut s = 0.0;
        for j in 0..DCT_MAX {
            for i in 0..DCT_MAX {
                let a = if i == 0 { 1.0 } else { 2.0 } * if j == 0 { 1.0 } else { 2.0 };
                s += c[j * DCT_MAX + i][0].powi(2) / a;
            }
        }
        assert!(s <= l2 * (1.0 + 1e-12) && s > 0.95 * l2, "{s} vs {l2}");
        // Reconstruction at a texel's centre, far from its edges' ringing.
        let (u, v) = (0.5 / 5.0 + 2.0 / 5.0, 0.5 / 3.0 + 1.0 / 3.0);
        let mut r = 0.0;
        for j in 0..DCT_MAX {
            for i in 0..DCT_MAX {
                r += c[j * DCT_MAX + i][2] * (PI * i as f64 * u).cos() * (PI * j as f64 * v).cos();
            }
        }
        assert!((r - t.at(u, v)[2]).abs() < 0.05 * t.at(u, v)[2], "{r}");
    }

    #[test]
    fn bad_textures_are_refused_with_one_line() {
        let e = LightTexture::new("x.exr", 2, 1, vec![[1.0; 3], [f64::NAN, 0.0, 0.0]]).unwrap_err();
        assert!(matches!(e, TextureError::NonFinite { count: 1, .. }));
        let e = LightTexture::new("x.exr", 1, 1, vec![[-1.0, 0.0, 0.0]]).unwrap_err();
        assert!(matches!(e, TextureError::Negative { .. }));
        let e = LightTexture::new("x.exr", 0, 0, vec![]).unwrap_err();
        assert!(e.to_string().contains("x.exr") && !e.to_string().contains('\n'));
        let e = LightTexture::new("big.exr", MAX_SIDE + 1, 1, vec![[0.0; 3]; MAX_SIDE + 1]);
        assert!(matches!(e, Err(TextureError::TooLarge { .. })));
    }

    #[test]
    fn the_content_id_tells_textures_apart() {
        let a = checker();
        let mut texels = a.texels.clone();
        texels[7][1] += 1e-9;
        let b = LightTexture::new("b", 5, 3, texels).unwrap();
        assert_ne!(a.content_id, b.content_id);
        assert_eq!(a.content_id, checker().content_id);
        let c = LightTexture::new("c", 3, 5, a.texels.clone()).unwrap();
        assert_ne!(a.content_id, c.content_id, "the size counts");
    }

    #[test]
    fn the_pyramid_ends_at_the_mean() {
        let t = checker();
        let p = t.pyramid();
        let top = p.last().unwrap();
        assert_eq!((top.w, top.h), (1, 1));
        for c in 0..3 {
            assert!((top.texels[0][c] - t.mean[c]).abs() < 1e-12);
        }
        assert_eq!((p[1].w, p[1].h), (3, 2));
    }
}
