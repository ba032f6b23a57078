//! Glossy environment light (docs/math.md section 14): the Phong lobe under
//! the map,
//!
//! `S_env(n, R, s) = integral L(w) max(0, R.w)^s [n.w >= 0] dw`,
//!
//! the area lights' lobe integral `S` with the map in place of a rectangle,
//! at integer `s` (the material's shininess rounded, as `phong-exact`
//! rounds it). The f64 reference and the twins of the GLSL methods of
//! `shaders/inc/env_phong.glsl`.
//!
//! A cube texel (or a block of texels) is a planar rectangle on its face's
//! plane at distance 1 from the centre, so its lobe integral with both
//! clips is exactly the rectangle light's `S` with unit radiance seen from
//! the origin: `phong-exact` (Arvo's recurrence, docs/math.md section 4).
//! What makes a sum over thousands of them affordable is a bound: a patch
//! whose every direction lies farther from `R` than the lobe's reach adds
//! at most `tau/(s+1)` of its radiance times its solid angle, and is skipped
//! ([`lobe_reach_cos`], [`patch_reaches`]).

use crate::geometry::cube::{Cubemap, bilinear_mix, cube_bilinear_taps, face_point, texel_edge};
use crate::rng::Rng;
use crate::shading::env_sh::{SH_MAX_ORDER, sh_basis, sh_count};
use crate::shading::light::{LightGeom, LightShape};
use crate::shading::moments::exact_mean_kernel;
use crate::shading::monte_carlo::McEstimate;
use crate::shading::quadrature::gauss_legendre;
use crate::shading::real::V3;
use glam::DVec3;
use std::f64::consts::PI;

/// The largest shininess the glossy environment methods take: a lobe of
/// width about `1/sqrt(s) = 0.01` rad, below a texel of a 64-sized cube
/// (about 0.03 rad), so `(s+1)/(2 pi) S_env` is the map seen along `R`
/// (the mirror limit) up to the lobe's blur within one texel. Larger
/// shininess is clamped to it.
pub const MAX_SHININESS: u32 = 10_000;

/// The skip threshold of [`env_phong_reference`]: a texel is left out when
/// the lobe is at most `REFERENCE_SKIP/(s+1)` over all of it.
pub const REFERENCE_SKIP: f64 = 1e-12;

/// The skip threshold of the GPU methods' sums (`env-phong-blocks`, the
/// prefilter): `1e-6/(s+1)`.
pub const METHOD_SKIP: f64 = 1e-6;

/// The shininess every method evaluates: `s` rounded to an integer and
/// clamped to `[0, MAX_SHININESS]` (a NaN gives 0).
pub fn lobe_exponent(s: f64) -> u32 {
    if s.is_nan() {
        return 0;
    }
    (s.round().max(0.0) as u64).min(MAX_SHININESS as u64) as u32
}

/// The cosine of the lobe's reach: `max(0, R.w)^s <= tau/(s+1)` wherever
/// `R.w` is below it. For `s = 0` the lobe is 1 on the whole hemisphere
/// about `R`, whose edge is `R.w = 0`.
pub fn lobe_reach_cos(s: u32, tau: f64) -> f64 {
    if s == 0 {
        0.0
    } else {
        (tau / (s as f64 + 1.0)).powf(1.0 / s as f64)
    }
}

/// Whether a planar patch with corners `c` (on a cube face, in order) can
/// add to `S_env`: false when it lies wholly below `n`'s horizon (`n.q` is
/// linear on the plane, so its corners decide) or wholly beyond the lobe's
/// reach. The patch lies within the cone of half-angle `rho` (the largest
/// angle from its centre's direction to a corner's: a convex spherical
/// polygon's farthest point from an inner point is a vertex), so its
/// largest `R.w` is at most `cos(max(0, angle(R, centre) - rho))`.
pub fn patch_reaches(c: &[DVec3; 4], n: DVec3, r: DVec3, reach_cos: f64) -> bool {
    if c.iter().all(|q| n.dot(*q) <= 0.0) {
        return false;
    }
    let (centre, rho) = patch_cone(c);
    let theta = r.dot(centre).clamp(-1.0, 1.0).acos();
    theta - rho <= reach_cos.clamp(-1.0, 1.0).acos()
}

/// The lobe integral `integral_patch max(0, R.w)^s [n.w >= 0] dw` of a
/// planar patch with corners `c` (in order, either winding) seen from the
/// origin: the rectangle light's exact `S` per unit radiance
/// (`phong-exact`'s mean kernel times the area).
pub fn patch_lobe(c: &[DVec3; 4], n: DVec3, r: DVec3, s: u32) -> f64 {
    let (e1, e2) = (c[1] - c[0], c[3] - c[0]);
    let cross = e1.cross(e2);
    let area = cross.length();
    // The emitting side faces the origin.
    let (e1, e2, normal) = if cross.dot(-c[0]) > 0.0 {
        (e1, e2, cross / area)
    } else {
        (e2, e1, -cross / area)
    };
    let g = LightGeom {
        corner: V3::from(c[0]),
        edge1: V3::from(e1),
        edge2: V3::from(e2),
        normal: V3::from(normal),
        area,
        shape: LightShape::Area,
    };
    exact_mean_kernel(&g, V3::from(DVec3::ZERO), V3::from(n), V3::from(r), s) * area
}

/// Gauss-Legendre nodes per arc of [`patch_lobe_polar`].
pub const POLAR_NODES: usize = 16;

/// The largest factor by which the recurrence may subtract moments
/// larger than its result before `env-phong-blocks` leaves it for
/// [`patch_lobe_polar`]: `cos^-s(theta + rho) > POLAR_SWITCH`, `theta`
/// from `R` to the patch's centre, `rho` its angular radius (docs/math.md
/// section 4: a patch far from `R` beside a narrow lobe). f32 keeps 7
/// digits, so 100 leaves 5; the shader's mirror at `s = 1e4` was checkered
/// before (every block far from `R` by its lobe's standards).
pub const POLAR_SWITCH: f64 = 100.0;

/// Whether `env-phong-blocks` takes a patch with cone `(centre, rho)` to
/// [`patch_lobe_polar`] (see [`POLAR_SWITCH`]). Twin of `use_polar`.
pub fn use_polar(centre: DVec3, rho: f64, r: DVec3, s: u32) -> bool {
    let far = r.dot(centre).clamp(-1.0, 1.0).acos() + rho;
    far >= 0.5 * PI || s as f64 * -far.cos().ln() > POLAR_SWITCH.ln()
}

/// The unit centre direction and angular radius of a patch's cone.
pub fn patch_cone(c: &[DVec3; 4]) -> (DVec3, f64) {
    let centre = ((c[0] + c[1] + c[2] + c[3]) * 0.25).normalize();
    let rho = c
        .iter()
        .map(|q| centre.dot(q.normalize()).clamp(-1.0, 1.0).acos())
        .fold(0.0, f64::max);
    (centre, rho)
}

/// The lobe integral of a planar patch with corners `c` (either winding),
/// seen from the origin, clipped to `n.w >= 0`: exact along each great
/// semicircle from `R`, by Gauss-Legendre in the azimuth about `R`. Along
/// azimuth `phi` (direction `w = cos(theta) R + sin(theta) e_phi`) every
/// clip plane `m.w >= 0` (the patch's four edge planes, the horizon,
/// `theta <= pi/2`) keeps one interval of `theta`, so their intersection is
/// `[lo, hi]` and `integral_lo^hi cos^s sin dtheta = (cos^(s+1) lo -
/// cos^(s+1) hi)/(s+1)`: no cancellation at any `s`. `lo` and `hi` are
/// smooth in `phi` but where the clipping plane changes: at the corners'
/// azimuths, where an edge crosses the horizon or `R`'s equator, and where
/// those two meet; the
/// azimuth is split there and each arc gets [`POLAR_NODES`] nodes
/// (docs/math.md section 14.3). Twin of `patch_lobe_polar` in
/// `shaders/inc/env_phong.glsl`.
pub fn patch_lobe_polar(c: &[DVec3; 4], n: DVec3, r: DVec3, s: u32) -> f64 {
    patch_lobe_polar_nodes(c, n, r, s, POLAR_NODES)
}

/// [`patch_lobe_polar`] with `nodes` Gauss-Legendre nodes an arc.
pub fn patch_lobe_polar_nodes(c: &[DVec3; 4], n: DVec3, r: DVec3, s: u32, nodes: usize) -> f64 {
    let centre = c[0] + c[1] + c[2] + c[3];
    let mut planes = [n; 5];
    for k in 0..4 {
        let m = c[k].cross(c[(k + 1) % 4]);
        planes[k] = if m.dot(centre) < 0.0 { -m } else { m };
    }
    let (t, b) = r.any_orthonormal_pair();
    let azimuth = |p: DVec3| {
        let a = p.dot(b).atan2(p.dot(t));
        if a < 0.0 { a + 2.0 * PI } else { a }
    };
    let mut breaks: Vec<f64> = c.iter().map(|&p| azimuth(p)).collect();
    for k in 0..4 {
        let (p, q) = (c[k], c[(k + 1) % 4]);
        for m in [n, r] {
            let (fp, fq) = (m.dot(p), m.dot(q));
            if (fp < 0.0) != (fq < 0.0) {
                breaks.push(azimuth(p + (q - p) * (fp / (fp - fq))));
            }
        }
    }
    // Where the horizon meets R's equator.
    let x = n.cross(r);
    if x.length_squared() > 0.0 {
        breaks.extend([azimuth(x), azimuth(-x)]);
    }
    breaks.sort_by(f64::total_cmp);
    breaks.push(breaks[0] + 2.0 * PI);
    let nodes = gauss_legendre(nodes);
    let e = s as i32 + 1;
    let along = |phi: f64| -> f64 {
        let dir = phi.cos() * t + phi.sin() * b;
        let (mut lo, mut hi) = (0.0f64, 0.5 * PI);
        for m in &planes {
            let (a, bb) = (m.dot(r), m.dot(dir));
            if a >= 0.0 && bb >= 0.0 {
                continue;
            }
            if a < 0.0 && bb < 0.0 {
                return 0.0;
            }
            if a >= 0.0 {
                hi = hi.min(a.atan2(-bb));
            } else {
                lo = lo.max((-a).atan2(bb));
            }
        }
        if hi > lo {
            lo.cos().powi(e) - hi.cos().max(0.0).powi(e)
        } else {
            0.0
        }
    };
    let mut sum = 0.0;
    for w in breaks.windows(2) {
        let (mid, half) = (0.5 * (w[0] + w[1]), 0.5 * (w[1] - w[0]));
        for &(x, wx) in &nodes {
            sum += wx * half * along(mid + half * x);
        }
    }
    sum / (s as f64 + 1.0)
}

/// Gauss-Legendre nodes an arc of the reference's polar rule (measured
/// within 1.4e-7 of the lobe's `2 pi/(s+1)` of the closed form: test).
pub const REFERENCE_POLAR_NODES: usize = 64;

/// The reference's lobe integral of a patch: Gauss-Legendre where neither
/// clip cuts it ([`reference_gauss_nodes`]), else the recurrence where its own
/// running bound trusts it (section 4), else the polar rule at
/// [`REFERENCE_POLAR_NODES`] (in place of `phong-exact`'s adaptive
/// quadrature, which is 10 to 100 times slower on the thousands of texels
/// far from `R` that a map has).
pub fn patch_lobe_reference(c: &[DVec3; 4], n: DVec3, r: DVec3, s: u32) -> f64 {
    if let Some(q) = reference_gauss_nodes(c, n, r, s) {
        return patch_lobe_gauss(c, r, s, q);
    }
    let corners = c.map(V3::from);
    let (nv, rv) = (V3::from(n), V3::from(r));
    let planes = [nv, rv];
    let planes: &[V3<f64>] = if n == r { &planes[..1] } else { &planes };
    let poly = crate::geometry::clip::clip_relative(&corners, V3::from(DVec3::ZERO), planes);
    if poly.is_empty() {
        return 0.0;
    }
    let apex = V3::from((c[0] + c[1] + c[2] + c[3]) * 0.25);
    let mo = crate::shading::moments::polygon_moment(&poly, rv, s, apex);
    if mo.is_trusted(s) {
        mo.value.max(0.0)
    } else {
        patch_lobe_polar_nodes(c, n, r, s, REFERENCE_POLAR_NODES)
    }
}

/// The most Gauss-Legendre nodes a side the reference gives an unclipped
/// patch before it takes the recurrence or the polar rule.
pub const REFERENCE_MAX_GAUSS: usize = 48;

/// The nodes a side of the reference's tensor Gauss-Legendre rule for a
/// patch that neither clip cuts (every corner above `n`'s horizon and on
/// `R`'s side: `n.q` and `R.q` are linear on the patch's plane, so its
/// corners decide), or `None` for a cut patch or one the rule would need
/// more than [`REFERENCE_MAX_GAUSS`] nodes for. Over such a patch the lobe
/// is smooth, and its log varies by about `k = 2 rho (sqrt s + s tan theta)`
/// (`theta` from `R` to the patch's centre, `rho` its angular radius), the
/// solid angle's density `|q.N|/|q|^3` on the scale of `rho` itself:
/// `3 + ceil(2k + 20 rho)` nodes a side hold the patch's integral within
/// 1e-11 of the lobe's `2 pi/(s+1)` (tested against adaptive quadrature,
/// measured 3.1e-13; 2.8e-11 with one node fewer;
/// docs/math.md section 14.1).
pub fn reference_gauss_nodes(c: &[DVec3; 4], n: DVec3, r: DVec3, s: u32) -> Option<usize> {
    if c.iter().any(|q| n.dot(*q) <= 0.0 || r.dot(*q) <= 0.0) {
        return None;
    }
    let (centre, rho) = patch_cone(c);
    let cos_t = r.dot(centre).clamp(-1.0, 1.0);
    let tan_t = (1.0 - cos_t * cos_t).max(0.0).sqrt() / cos_t.max(1e-300);
    let s = s as f64;
    let k = 2.0 * rho * (s.sqrt() + s * tan_t);
    let q = 3.0 + (2.0 * k + 20.0 * rho).ceil();
    (q <= REFERENCE_MAX_GAUSS as f64).then_some(q as usize)
}

/// `integral_patch max(0, R.w)^s dw` of a planar patch with corners `c`
/// (in order) seen from the origin, by the `q x q` Gauss-Legendre rule on
/// the patch (`dw = |q.N| dA / |q|^3`); no horizon clip (the caller has
/// checked that none cuts it, [`reference_gauss_nodes`]).
pub fn patch_lobe_gauss(c: &[DVec3; 4], r: DVec3, s: u32, q: usize) -> f64 {
    let (e1, e2) = (c[1] - c[0], c[3] - c[0]);
    let cross = e1.cross(e2);
    let area = cross.length();
    let normal = cross / area;
    static RULES: std::sync::OnceLock<Vec<Vec<(f64, f64)>>> = std::sync::OnceLock::new();
    let rules = RULES.get_or_init(|| (0..=REFERENCE_MAX_GAUSS).map(gauss_legendre).collect());
    let made;
    let rule = match rules.get(q) {
        Some(r) => r,
        None => {
            made = gauss_legendre(q);
            &made
        }
    };
    let mut sum = 0.0;
    for &(x, wx) in rule {
        for &(y, wy) in rule {
            let p = c[0] + e1 * (0.5 * (x + 1.0)) + e2 * (0.5 * (y + 1.0));
            let len = p.length();
            let cos = (r.dot(p) / len).max(0.0);
            sum += wx * wy * cos.powi(s as i32) * p.dot(normal).abs() / (len * len * len);
        }
    }
    sum * 0.25 * area
}

/// The corners of the patch `[s0, s1] x [t0, t1]` of face `face`.
pub fn patch_corners(face: usize, s0: f64, s1: f64, t0: f64, t1: f64) -> [DVec3; 4] {
    [
        face_point(face, s0, t0),
        face_point(face, s1, t0),
        face_point(face, s1, t1),
        face_point(face, s0, t1),
    ]
}

/// `sum_patches L_p S_p` over an `k`-sized cube of constant patches
/// (`radiance`, `6 k k` RGB, index `(face k + row) k + col`), the patches
/// beyond the reach of `tau` skipped; `polar`: narrow-lobe patches by
/// [`patch_lobe_polar`] (as the shader), else all by the recurrence.
fn patch_sum(
    radiance: &[[f64; 3]],
    k: usize,
    (n, r, s): (DVec3, DVec3, u32),
    tau: f64,
    polar: bool,
) -> [f64; 3] {
    let reach = lobe_reach_cos(s, tau);
    let mut out = [0.0; 3];
    for face in 0..6 {
        // A whole face beyond both bounds is skipped at once.
        let whole = patch_corners(face, -1.0, 1.0, -1.0, 1.0);
        if !patch_reaches(&whole, n, r, reach) {
            continue;
        }
        for row in 0..k {
            let (t0, t1) = (texel_edge(row, k), texel_edge(row + 1, k));
            for col in 0..k {
                let (s0, s1) = (texel_edge(col, k), texel_edge(col + 1, k));
                let c = patch_corners(face, s0, s1, t0, t1);
                if !patch_reaches(&c, n, r, reach) {
                    continue;
                }
                let l = radiance[(face * k + row) * k + col];
                let (centre, rho) = patch_cone(&c);
                let w = if !polar {
                    patch_lobe_reference(&c, n, r, s)
                } else if use_polar(centre, rho, r, s) {
                    patch_lobe_polar(&c, n, r, s)
                } else {
                    patch_lobe(&c, n, r, s)
                };
                for ch in 0..3 {
                    out[ch] += l[ch] * w;
                }
            }
        }
    }
    out
}

/// `env-phong-reference`: the exact `S_env` of the piecewise-constant cube,
/// every texel's lobe integral with both clips by Gauss-Legendre where no
/// clip cuts it (within 1e-11 of the lobe's `2 pi/(s+1)`), by the exact
/// closed form where its running bound trusts it and by the polar rule
/// elsewhere (within 1e-6, measured 1.4e-7) ([`patch_lobe_reference`]);
/// texels beyond the reach of
/// [`REFERENCE_SKIP`] are left out, which drops at most
/// `REFERENCE_SKIP/(s+1)` times the map's `sum L_t Omega_t`.
pub fn env_phong_reference(n: DVec3, r: DVec3, s: u32, cube: &Cubemap) -> [f64; 3] {
    patch_sum(&cube.texels, cube.size, (n, r, s), REFERENCE_SKIP, false)
}

/// The block means of `env-phong-blocks:K`: each face as `K x K` blocks of
/// `M/K x M/K` texels, each block's radiance the solid-angle-weighted mean
/// of its texels (so that `sum L_b Omega_b` is the map's). `K` must divide `M`.
pub fn block_means(cube: &Cubemap, k: usize) -> Result<Vec<[f64; 3]>, String> {
    let m = cube.size;
    if k == 0 || !m.is_multiple_of(k) {
        return Err(format!(
            "env-phong-blocks:{k}: K must divide the cube face size {m}"
        ));
    }
    Ok((0..6 * k * k)
        .map(|r| block_mean(cube, r / (k * k), (r / k) % k, r % k, k))
        .collect())
}

/// One block's mean (twin of `block_mean` in `shaders/block_means.comp`):
/// block `(row, col)` of face `face` in a `k x k` grid, its texels read
/// row by row.
pub fn block_mean(cube: &Cubemap, face: usize, row: usize, col: usize, k: usize) -> [f64; 3] {
    let b = cube.size / k;
    let (mut sum, mut w) = ([0.0; 3], 0.0);
    for tr in row * b..(row + 1) * b {
        for tc in col * b..(col + 1) * b {
            let i = cube.index(face, tc, tr);
            for ch in 0..3 {
                sum[ch] += cube.texels[i][ch] * cube.solid_angle[i];
            }
            w += cube.solid_angle[i];
        }
    }
    sum.map(|x| x / w)
}

/// `env-phong-blocks:K` (twin of `env_phong_blocks` in
/// `shaders/inc/env_phong.glsl`): the faces as `K x K` constant rectangles,
/// each by the exact closed form with both clips (by
/// [`patch_lobe_polar`] where the lobe is narrow for it), blocks beyond the
/// reach of [`METHOD_SKIP`] skipped.
pub fn env_phong_blocks(n: DVec3, r: DVec3, s: u32, blocks: &[[f64; 3]], k: usize) -> [f64; 3] {
    patch_sum(blocks, k, (n, r, s), METHOD_SKIP, true)
}

/// The prefiltered cubes' exponents: level `j` holds `s_j = 2^j`.
pub const PREFILTER_LEVELS: usize = 15;

/// The face size of prefiltered level `j` for `env-phong-prefiltered:R`:
/// `R`, or less where the lobe is wide (about 16 texels per `1/sqrt(s)`
/// of lobe width, at least 8), as engines' mip chains shrink with
/// roughness.
pub fn prefilter_level_size(r: usize, j: usize) -> usize {
    let want = (16.0 * ((1u64 << j) as f64).sqrt()).ceil() as usize;
    r.min(want.max(8))
}

/// Where level `j` starts in the prefiltered data (vec4s).
pub fn prefilter_level_offset(r: usize, j: usize) -> usize {
    (0..j).map(|i| 6 * prefilter_level_size(r, i).pow(2)).sum()
}

/// `env-phong-prefiltered:R` (twin of `env_phong_prefiltered` in
/// `shaders/inc/env_phong.glsl`): the two levels about `log2 s` read
/// bilinearly along `R`, blended linearly in `log2 s` (normalised values,
/// which vary slowly with `s`), times `2 pi/(s+1)`. `s < 1` reads level 0
/// (`s = 1`); `n` is not used: the horizon clip is what prefiltering leaves out.
pub fn env_phong_prefiltered(r: DVec3, s: u32, data: &[[f64; 3]], size: usize) -> [f64; 3] {
    let t = (s.max(1) as f64).log2().min((PREFILTER_LEVELS - 1) as f64);
    let j0 = t.floor() as usize;
    let j1 = (j0 + 1).min(PREFILTER_LEVELS - 1);
    let f = t - j0 as f64;
    let level = |j: usize| {
        let m = prefilter_level_size(size, j);
        let o = prefilter_level_offset(size, j);
        let ([a, b, c, e], w) = cube_bilinear_taps(r, m);
        bilinear_mix(data[o + a], data[o + b], data[o + c], data[o + e], w)
    };
    let (v0, v1) = (level(j0), level(j1));
    let scale = 2.0 * PI / (s as f64 + 1.0);
    std::array::from_fn(|ch| ((1.0 - f) * v0[ch] + f * v1[ch]) * scale)
}

/// The Phong lobe's zonal factors `kappa_l = 2 pi integral_0^1 t^s P_l(t) dt`
/// for `l = 0..=order` (Funk-Hecke: the lobe without the horizon clip
/// multiplies `L_lm` by `kappa_l`): `I_0 = 1/(s+1)`, `I_1 = 1/(s+2)`,
/// `I_(l+2) = (s - l)/(s + l + 3) I_l` (from the Gamma-function form of the
/// integral, docs/math.md section 14.4).
pub fn phong_zonal(s: f64, order: usize) -> Vec<f64> {
    let mut i = vec![0.0; order + 1];
    i[0] = 1.0 / (s + 1.0);
    if order >= 1 {
        i[1] = 1.0 / (s + 2.0);
    }
    for l in 2..=order {
        let k = (l - 2) as f64;
        i[l] = (s - k) / (s + k + 3.0) * i[l - 2];
    }
    i.iter().map(|x| 2.0 * PI * x).collect()
}

/// `env-phong-sh:L` (twin of `env_phong_sh`): `sum_lm kappa_l(s) L_lm
/// Y_lm(R)` with the map's SH coefficients `sh` (order [`SH_MAX_ORDER`]).
/// The lobe is unclipped by the horizon, as in the frequency-space analysis
/// (Ramamoorthi and Hanrahan 2002).
pub fn env_phong_sh(r: DVec3, s: u32, sh: &[[f64; 3]], order: usize) -> [f64; 3] {
    let order = order.min(SH_MAX_ORDER);
    let kappa = phong_zonal(s as f64, order);
    let y = sh_basis(order, r);
    let mut out = [0.0; 3];
    for l in 0..=order {
        for idx in l * l..(l + 1) * (l + 1) {
            for ch in 0..3 {
                out[ch] += kappa[l] * sh[idx][ch] * y[idx];
            }
        }
    }
    debug_assert_eq!(sh_count(order), (order + 1) * (order + 1));
    out
}

/// `env-phong-mc:N`: `N` directions drawn from the normalised lobe
/// `(s+1)/(2 pi) (R.w)^s` (`cos theta = u^(1/(s+1))` about `R`), each
/// worth `2 pi/(s+1) L(w) [n.w >= 0]`, `L` the texel `w` falls in (so it is
/// unbiased for [`env_phong_reference`]). Per channel mean and standard error.
pub fn env_phong_mc(
    n: DVec3,
    r: DVec3,
    s: u32,
    cube: &Cubemap,
    count: usize,
    seed: u64,
) -> [McEstimate; 3] {
    let mut rng = Rng::new(seed);
    let (t, b) = r.any_orthonormal_pair();
    let weight = 2.0 * PI / (s as f64 + 1.0);
    let (mut sum, mut sum_sq) = ([0.0; 3], [0.0; 3]);
    for _ in 0..count {
        let z = rng.uniform().powf(1.0 / (s as f64 + 1.0));
        let phi = 2.0 * PI * rng.uniform();
        let rad = (1.0 - z * z).max(0.0).sqrt();
        let w = rad * phi.cos() * t + rad * phi.sin() * b + z * r;
        if n.dot(w) < 0.0 {
            continue;
        }
        let l = cube.sample_nearest(w);
        for ch in 0..3 {
            let f = weight * l[ch];
            sum[ch] += f;
            sum_sq[ch] += f * f;
        }
    }
    std::array::from_fn(|ch| McEstimate::from_sums(sum[ch], sum_sq[ch], count))
}

#[cfg(test)]
mod tests;
