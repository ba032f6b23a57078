//! Textured rectangle lights (docs/math.md section 17): the mean kernels
//! `(1/A) integral t_c(u, v) K dA` per channel `c`, `t` the light's
//! [`LightTexture`] and `K` the irradiance (`E`) or lobe (`S`) kernel, so
//! that a channel's value is the light's intensity times its kernel, as
//! for constant lights ([`super::light`]). A light without a texture is
//! the constant texture 1.
//!
//! - `*_reference`: every texel's rectangle by the exact formula
//!   (`lambert_exact`, `phong_exact`), summed: exact for the piecewise-
//!   constant texture.
//! - `*_blocks`: the same on a `K x K` grid of the texture's exact block
//!   means.
//! - `lambert_textured_dct`: the paper's non-constant light at finite
//!   distance, the texture's cosine series truncated to `K x K` and
//!   integrated in closed form against the receiver's cosine over the
//!   horizon-clipped rectangle (section 5.4's sides and chord), scaled so
//!   that the constant part is exact.
//! - `*_ltc`: the engines' approximation (Heitz et al. 2016, section 5.3):
//!   the untextured kernel times the prefiltered texture fetched at the
//!   shading point's foot on the light, with a footprint set by its
//!   distance.

use super::area_lambert::{lambert_exact, square_linear_integral};
use super::area_phong::phong_exact;
use super::env_dct::face_dct_sum;
use super::light::LightGeom;
use super::light_texture::{DCT_MAX, Level, LightTexture};
use super::ltc::{ltc_kernel_moved, ltc_transform, table};
use super::real::V3;

/// Cell `(a, b)` of a `kw x kh` grid on the light: column `a` along `edge1`,
/// row `b` along `edge2`.
fn cell(g: &LightGeom<f64>, a: usize, b: usize, kw: usize, kh: usize) -> LightGeom<f64> {
    let (e1, e2) = (g.edge1 * (1.0 / kw as f64), g.edge2 * (1.0 / kh as f64));
    LightGeom {
        corner: g.corner + e1 * a as f64 + e2 * b as f64,
        edge1: e1,
        edge2: e2,
        normal: g.normal,
        area: g.area / (kw * kh) as f64,
        shape: g.shape,
    }
}

/// `sum over cells of value_c x kernel(cell) / cells`: the mean kernel of a
/// grid of constant cells, each by `kernel`.
fn grid_sum(
    g: &LightGeom<f64>,
    values: &[[f64; 3]],
    kw: usize,
    kh: usize,
    kernel: impl Fn(&LightGeom<f64>) -> f64,
) -> [f64; 3] {
    let mut out = [0.0; 3];
    for b in 0..kh {
        for a in 0..kw {
            let t = values[b * kw + a];
            if t == [0.0; 3] {
                continue;
            }
            let k = kernel(&cell(g, a, b, kw, kh));
            for c in 0..3 {
                out[c] += t[c] * k;
            }
        }
    }
    let cells = (kw * kh) as f64;
    out.map(|x| x / cells)
}

/// `E`'s mean kernel, exact for the texture: every texel's rectangle by
/// Lambert's formula with the horizon clip.
pub fn lambert_textured_reference(
    g: &LightGeom<f64>,
    p: V3<f64>,
    n: V3<f64>,
    tex: &LightTexture,
) -> [f64; 3] {
    grid_sum(g, &tex.texels, tex.width, tex.height, |c| {
        lambert_exact(c, p, n)
    })
}

/// `S`'s mean kernel, exact for the texture (integer `s`): every texel's
/// rectangle by `phong_exact`.
pub fn phong_textured_reference(
    g: &LightGeom<f64>,
    p: V3<f64>,
    n: V3<f64>,
    r: V3<f64>,
    s: u32,
    tex: &LightTexture,
) -> [f64; 3] {
    grid_sum(g, &tex.texels, tex.width, tex.height, |c| {
        phong_exact(c, p, n, r, s)
    })
}

/// `E` on `k x k` block means, each block by Lambert's formula.
pub fn lambert_textured_blocks(
    g: &LightGeom<f64>,
    p: V3<f64>,
    n: V3<f64>,
    tex: &LightTexture,
    k: usize,
) -> [f64; 3] {
    grid_sum(g, &tex.blocks(k), k, k, |c| lambert_exact(c, p, n))
}

/// `S` on `k x k` block means, each block by `phong_exact`.
pub fn phong_textured_blocks(
    g: &LightGeom<f64>,
    p: V3<f64>,
    n: V3<f64>,
    r: V3<f64>,
    s: u32,
    tex: &LightTexture,
    k: usize,
) -> [f64; 3] {
    grid_sum(g, &tex.blocks(k), k, k, |c| phong_exact(c, p, n, r, s))
}

/// The receiver's cosine over the light, `l(u, v) = n.(q(u, v) - p)`, as
/// `[l0, l1, l2]` of `l0 + l1 u + l2 v`, scaled to its largest coefficient
/// (only its sign and ratios matter to the methods that take it).
pub fn receiver_linear_factor(g: &LightGeom<f64>, p: V3<f64>, n: V3<f64>) -> [f64; 3] {
    let l = [n.dot(g.corner - p), n.dot(g.edge1), n.dot(g.edge2)];
    let m = l[0].abs().max(l[1].abs()).max(l[2].abs());
    if m > 0.0 { l.map(|x| x / m) } else { l }
}

/// `E` by the texture's cosine series truncated to `k x k` (docs/math.md
/// section 17.3): `E_exact(untextured) x sum c_ij J_ij / J_00`, `J_ij` the
/// integral of `cos(pi i u) cos(pi j v) l(u, v)` over the horizon-clipped
/// unit square in closed form (section 5.4). Exact for a constant texture
/// at every `k`; what it truncates is the series, what it approximates is
/// the weight `h / r^4` the true integrand puts on each point of the
/// light, taken as constant over it, as the paper's model does. Clamped
/// at 0 (a truncated series can ring below it).
pub fn lambert_textured_dct(
    g: &LightGeom<f64>,
    p: V3<f64>,
    n: V3<f64>,
    tex: &LightTexture,
    k: usize,
) -> [f64; 3] {
    let e = lambert_exact(g, p, n);
    if !(e > 0.0) {
        return [0.0; 3];
    }
    let l = receiver_linear_factor(g, p, n);
    let j00 = square_linear_integral(l[0], l[1], l[2]);
    if !(j00 > 0.0) {
        // The clipped part is below rounding: its mean texel.
        return tex.mean.map(|t| t * e);
    }
    face_dct_sum(l, &tex.dct_face(k.min(DCT_MAX))).map(|x| (e * x / j00).max(0.0))
}

/// The prefiltered texture's value at the foot of the origin on the
/// parallelogram `corner + u e1 + v e2` (`u, v` clamped to the square),
/// read from the pyramid level whose texels match the footprint: a
/// diameter of twice the origin's distance to the plane (where the cosine
/// kernel seen from that distance holds half its weight), trilinear
/// between levels (docs/math.md section 17.4).
pub fn ltc_texture_fetch(corner: V3<f64>, e1: V3<f64>, e2: V3<f64>, levels: &[Level]) -> [f64; 3] {
    let nrm = e1.cross(e2);
    let a2 = nrm.dot(nrm);
    if !(a2 > 0.0) {
        return levels.last().map_or([0.0; 3], |l| l.texels[0]);
    }
    let nc = nrm.dot(corner);
    // The foot of the origin, relative to the corner.
    let (u, v) = parallelogram_uv(e1, e2, nrm * (nc / a2) - corner);
    let (u, v) = (u.clamp(0.0, 1.0), v.clamp(0.0, 1.0));
    let dist = nc.abs() / a2.sqrt();
    let side = a2.sqrt().sqrt();
    let top = (levels.len() - 1) as f64;
    let size = levels[0].w.max(levels[0].h) as f64;
    let lod = (2.0 * dist / side * size).max(1.0).log2().min(top);
    let l0 = lod.floor() as usize;
    let f = lod - l0 as f64;
    let a = bilinear(&levels[l0], u, v);
    if f == 0.0 || l0 + 1 >= levels.len() {
        return a;
    }
    let b = bilinear(&levels[l0 + 1], u, v);
    std::array::from_fn(|c| a[c] * (1.0 - f) + b[c] * f)
}

/// `(u, v)` of the point `rel = u e1 + v e2` of the parallelogram's plane
/// (relative to its corner), by the dual basis.
pub fn parallelogram_uv(e1: V3<f64>, e2: V3<f64>, rel: V3<f64>) -> (f64, f64) {
    let (g11, g12, g22) = (e1.dot(e1), e1.dot(e2), e2.dot(e2));
    let (r1, r2) = (e1.dot(rel), e2.dot(rel));
    let det = g11 * g22 - g12 * g12;
    ((g22 * r1 - g12 * r2) / det, (g11 * r2 - g12 * r1) / det)
}

/// A level's bilinear value at `(u, v)`, texel centres at `(j + 1/2)/w`,
/// clamped to the edge texels.
pub fn bilinear(l: &Level, u: f64, v: f64) -> [f64; 3] {
    let x = (u * l.w as f64 - 0.5).clamp(0.0, (l.w - 1) as f64);
    let y = (v * l.h as f64 - 0.5).clamp(0.0, (l.h - 1) as f64);
    let (x0, y0) = (x.floor() as usize, y.floor() as usize);
    let (x1, y1) = ((x0 + 1).min(l.w - 1), (y0 + 1).min(l.h - 1));
    let (fx, fy) = (x - x0 as f64, y - y0 as f64);
    let t = |i: usize, j: usize| l.texels[j * l.w + i];
    std::array::from_fn(|c| {
        let top = t(x0, y0)[c] * (1.0 - fx) + t(x1, y0)[c] * fx;
        let bot = t(x0, y1)[c] * (1.0 - fx) + t(x1, y1)[c] * fx;
        top * (1.0 - fy) + bot * fy
    })
}

/// `E` as engines take it: the exact untextured `E` times the prefiltered
/// texture at the foot of `p` on the light (Heitz et al. 2016, section 5.3;
/// for `E` the cosine space is the light itself).
pub fn lambert_textured_ltc(
    g: &LightGeom<f64>,
    p: V3<f64>,
    n: V3<f64>,
    tex: &LightTexture,
) -> [f64; 3] {
    let e = lambert_exact(g, p, n);
    if !(e > 0.0) {
        return [0.0; 3];
    }
    let t = ltc_texture_fetch(g.corner - p, g.edge1, g.edge2, tex.pyramid());
    t.map(|x| x * e)
}

/// `S` as engines take it: `phong-ltc`'s kernel times the prefiltered
/// texture fetched at the origin's foot on the light after the LTC's
/// `M^-1` (Heitz et al. 2016, section 5.3).
pub fn phong_textured_ltc(
    g: &LightGeom<f64>,
    p: V3<f64>,
    n: V3<f64>,
    r: V3<f64>,
    s: f64,
    tex: &LightTexture,
) -> [f64; 3] {
    let m = table().lookup(s, n.dot(r));
    // The light through M^-1 once: for the kernel and for the fetch.
    let tr = ltc_transform(n, r, &m);
    let (c, f1, f2) = (tr(g.corner - p), tr(g.edge1), tr(g.edge2));
    let k = ltc_kernel_moved(c, f1, f2, g.area, &m);
    if !(k > 0.0) {
        return [0.0; 3];
    }
    ltc_texture_fetch(c, f1, f2, tex.pyramid()).map(|x| x * k)
}
