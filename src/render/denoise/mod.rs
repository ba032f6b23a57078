//! The ratio's denoiser (`--denoise`; docs/math.md section 12.4): with
//! ray-traced shadows the lighting pass also writes the radiance of the
//! stochastically shadowed terms with their visibility ratios and without
//! them; an edge-avoiding a-trous filter guided by noise-free values (the
//! G-buffer, the unshadowed closed form) filters both with the same weights, and the frame's image takes the
//! unshadowed closed form times the filtered ratio in place of the
//! pixel's own (Heitz, Hill and McGuire 2018's structure). Fully lit and
//! fully shadowed neighbourhoods keep their pixels bit for bit.
//!
//! The setting is [`Denoise`] (`crate::technique::shadows::denoise`, with
//! the ray-traced mode it filters). This file holds the f64 twins of `shaders/denoise.frag`
//! (same names), with [`denoise_reference`], the whole filter on the CPU;
//! [`gpu`] holds the pass's pipelines, images and sets.

pub(super) mod gpu;

pub use crate::technique::shadows::denoise::Denoise;
use glam::{DMat4, DVec3, DVec4};

/// `DENOISE_SHARP_LOBE` of the lighting pass: specular terms of this
/// shininess or more keep their own ratio (their lobe's rays agree; a
/// neighbour's ratio would blur the reflected occluder's edge).
pub const DENOISE_SHARP_LOBE: f64 = 1000.0;

/// `DENOISE_PLANE_SIGMA` of the shader: a tangent-plane distance of this
/// many pixel footprints per pixel of offset weighs a tap by `1/e`.
pub const DENOISE_PLANE_SIGMA: f64 = 1.0;
/// `DENOISE_NORMAL_POWER`: shading normals agree as `max(0, n_p . n_q)^32`.
pub const DENOISE_NORMAL_POWER: f64 = 32.0;

/// The unshadowed radiances' agreement: `(min / max)^2` of the two
/// luminances (1 when both are 0), so that a neighbour `n` times brighter
/// weighs on the ratio as `1/n` of the pixel itself.
pub fn radiance_weight(lu_p: f64, lu_q: f64) -> f64 {
    let hi = lu_p.max(lu_q);
    if hi > 0.0 {
        let r = lu_p.min(lu_q) / hi;
        r * r
    } else {
        1.0
    }
}

/// Rec. 709 luminance.
pub fn denoise_luminance(c: [f64; 3]) -> f64 {
    0.2126 * c[0] + 0.7152 * c[1] + 0.0722 * c[2]
}

/// The B3 spline's tap `k` in `-2..=2`.
pub fn atrous_tap(k: i32) -> f64 {
    match k.abs() {
        0 => 0.375,
        1 => 0.25,
        _ => 0.0625,
    }
}

/// The guides' weight of tap `q` for the centre `p`, `dist` pixels apart:
/// `exp(-|ng_p . (q - p)| / (sigma footprint dist)) max(0, ns_p . ns_q)^32`.
pub fn guide_weight(
    pp: DVec3,
    ng_p: DVec3,
    ns_p: DVec3,
    footprint: f64,
    pq: DVec3,
    ns_q: DVec3,
    dist: f64,
) -> f64 {
    let plane = ng_p.dot(pq - pp).abs() / (DENOISE_PLANE_SIGMA * footprint * dist);
    (-plane).exp() * ns_p.dot(ns_q).max(0.0).powf(DENOISE_NORMAL_POWER)
}

/// The point at `pixel` (pixel units, centres at + 0.5) and clip depth
/// `depth` of an image `size` pixels, through `clip_to_world`.
fn unproject(clip_to_world: DMat4, pixel: [f64; 2], size: [f64; 2], depth: f64) -> DVec3 {
    let ndc = [
        pixel[0] / size[0] * 2.0 - 1.0,
        pixel[1] / size[1] * 2.0 - 1.0,
    ];
    let h = clip_to_world * DVec4::new(ndc[0], ndc[1], depth, 1.0);
    h.truncate() / h.w
}

/// One pixel's world-space width at clip depth `depth` through pixel
/// centre `pixel`.
pub fn pixel_footprint(clip_to_world: DMat4, pixel: [f64; 2], size: [f64; 2], depth: f64) -> f64 {
    let right = [pixel[0] + 1.0, pixel[1]];
    (unproject(clip_to_world, right, size, depth) - unproject(clip_to_world, pixel, size, depth))
        .length()
}

/// `DENOISE_EDGE`: a tangent-plane weight (the plane term alone: a
/// silhouette is a step in depth, a curved surface is not) below which a
/// neighbour one pixel away is another surface.
pub const DENOISE_EDGE: f64 = 0.5;

/// Whether pixel `i`'s footprint may straddle a silhouette: a neighbour one
/// pixel away is background or off its tangent plane ([`guide_weight`]'s
/// plane term; its
/// accumulated samples then mix surfaces; it keeps its own ratio).
pub fn straddles_edge(inp: &DenoiseInputs, footprint: &[f64], i: usize) -> bool {
    let (w, h) = (inp.width as i64, inp.height as i64);
    let (x, y) = ((i % inp.width) as i64, (i / inp.width) as i64);
    let Some(pp) = inp.position[i] else {
        return false;
    };
    for j in -1..=1i64 {
        for k in -1..=1i64 {
            let (qx, qy) = (x + k, y + j);
            if (k == 0 && j == 0) || qx < 0 || qy < 0 || qx >= w || qy >= h {
                continue;
            }
            let q = (qy * w + qx) as usize;
            let Some(pq) = inp.position[q] else {
                return true;
            };
            let dist = ((k * k + j * j) as f64).sqrt();
            let weight = guide_weight(
                pp,
                inp.geometric_normal[i],
                inp.shading_normal[i],
                footprint[i],
                pq,
                inp.shading_normal[i],
                dist,
            );
            if weight < DENOISE_EDGE {
                return true;
            }
        }
    }
    false
}

/// The filtered ratio of one channel: 1 where the filtered pair agrees
/// exactly, 0 where nothing unshadowed reaches the neighbourhood.
pub fn filtered_ratio(fs: f64, fu: f64) -> f64 {
    if fs == fu {
        1.0
    } else if fu > 0.0 {
        fs / fu
    } else {
        0.0
    }
}

/// The frame's pixel from its unfiltered value `lit`, its own pair
/// `(s0, u0)` and the filtered pair `(fs, fu)`:
/// `lit + u0 fs / fu - s0` per channel.
pub fn ratio_combine(
    lit: [f64; 3],
    s0: [f64; 3],
    u0: [f64; 3],
    fs: [f64; 3],
    fu: [f64; 3],
) -> [f64; 3] {
    std::array::from_fn(|c| lit[c] + (u0[c] * filtered_ratio(fs[c], fu[c]) - s0[c]))
}

/// What the denoiser reads, per pixel (index `y width + x`): the
/// G-buffer's world position (`None`: background), geometric and shading
/// normals, the lighting pass's pair and its image.
pub struct DenoiseInputs {
    pub width: usize,
    pub height: usize,
    /// The frame's world-to-clip matrix (its jitter included).
    pub world_to_clip: DMat4,
    pub position: Vec<Option<DVec3>>,
    pub geometric_normal: Vec<DVec3>,
    pub shading_normal: Vec<DVec3>,
    pub shadowed: Vec<[f64; 3]>,
    pub unshadowed: Vec<[f64; 3]>,
    pub lit: Vec<[f64; 3]>,
    /// The pair averages jittered samples: pixels that [`straddles_edge`]
    /// keep `lit`.
    pub mixed: bool,
}

/// The whole filter in f64: `levels` a-trous levels of the pair, then
/// [`ratio_combine`]; background pixels keep `lit`.
pub fn denoise_reference(inp: &DenoiseInputs, levels: u32) -> Vec<[f64; 3]> {
    let (w, h) = (inp.width, inp.height);
    let size = [w as f64, h as f64];
    let clip_to_world = inp.world_to_clip.inverse();
    let depth: Vec<f64> = inp
        .position
        .iter()
        .map(|p| {
            p.map_or(0.0, |p| {
                let c = inp.world_to_clip * p.extend(1.0);
                c.z / c.w
            })
        })
        .collect();
    let footprint: Vec<f64> = (0..w * h)
        .map(|i| {
            let centre = [(i % w) as f64 + 0.5, (i / w) as f64 + 0.5];
            pixel_footprint(clip_to_world, centre, size, depth[i])
        })
        .collect();
    let lu: Vec<f64> = inp
        .unshadowed
        .iter()
        .map(|&u| denoise_luminance(u))
        .collect();
    let mut pair = (inp.shadowed.clone(), inp.unshadowed.clone());
    for level in 0..levels {
        let step = 1i64 << level;
        let mut next = (vec![[0.0; 3]; w * h], vec![[0.0; 3]; w * h]);
        for i in 0..w * h {
            let Some(pp) = inp.position[i] else { continue };
            let (x, y) = ((i % w) as i64, (i / w) as i64);
            let mut sum = ([0.0; 3], [0.0; 3]);
            let mut weights = 0.0;
            for j in -2..=2i32 {
                for k in -2..=2i32 {
                    let (qx, qy) = (x + k as i64 * step, y + j as i64 * step);
                    if qx < 0 || qy < 0 || qx >= w as i64 || qy >= h as i64 {
                        continue;
                    }
                    let q = qy as usize * w + qx as usize;
                    let Some(pq) = inp.position[q] else { continue };
                    let mut wt = atrous_tap(k) * atrous_tap(j);
                    if k != 0 || j != 0 {
                        let dist = ((k * k + j * j) as f64).sqrt() * step as f64;
                        wt *= guide_weight(
                            pp,
                            inp.geometric_normal[i],
                            inp.shading_normal[i],
                            footprint[i],
                            pq,
                            inp.shading_normal[q],
                            dist,
                        ) * radiance_weight(lu[i], lu[q]);
                    }
                    for c in 0..3 {
                        sum.0[c] += wt * pair.0[q][c];
                        sum.1[c] += wt * pair.1[q][c];
                    }
                    weights += wt;
                }
            }
            next.0[i] = sum.0.map(|v| v / weights);
            next.1[i] = sum.1.map(|v| v / weights);
        }
        pair = next;
    }
    (0..w * h)
        .map(|i| match inp.position[i] {
            None => inp.lit[i],
            Some(_) if levels == 0 => inp.lit[i],
            Some(_) if inp.mixed && straddles_edge(inp, &footprint, i) => inp.lit[i],
            Some(_) => ratio_combine(
                inp.lit[i],
                inp.shadowed[i],
                inp.unshadowed[i],
                pair.0[i],
                pair.1[i],
            ),
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_taps_are_the_b3_spline_and_sum_to_one() {
        // 1/16 (1, 4, 6, 4, 1): a partition of unity over 5 taps.
        let taps: Vec<f64> = (-2..=2).map(atrous_tap).collect();
        assert_eq!(taps, [1.0, 4.0, 6.0, 4.0, 1.0].map(|t| t / 16.0));
        assert_eq!(taps.iter().sum::<f64>(), 1.0);
    }

    #[test]
    fn the_guides_keep_a_plane_and_stop_at_a_step_and_a_crease() {
        let n = DVec3::Z;
        let p = DVec3::ZERO;
        // On the tangent plane with the same normal: weight 1 exactly.
        assert_eq!(
            guide_weight(p, n, n, 0.01, DVec3::new(0.02, 0.0, 0.0), n, 2.0),
            1.0
        );
        // One footprint per pixel of offset off the plane: 1/e.
        let w = guide_weight(p, n, n, 0.01, DVec3::new(0.02, 0.0, 0.02), n, 2.0);
        assert!((w - (-1.0f64).exp()).abs() < 1e-15, "{w}");
        // A step ten footprints per pixel high: below 1e-4.
        assert!(guide_weight(p, n, n, 0.01, DVec3::new(0.01, 0.0, 0.1), n, 1.0) < 1e-4);
        // A crease of 90 degrees: 0; of 12 degrees: cos^32, about one half.
        assert_eq!(
            guide_weight(p, n, n, 0.01, DVec3::X * 0.01, DVec3::X, 1.0),
            0.0
        );
        let tilted = DVec3::new(12f64.to_radians().sin(), 0.0, 12f64.to_radians().cos());
        let w = guide_weight(p, n, n, 0.01, DVec3::X * 0.01, tilted, 1.0);
        assert!(
            (w - 12f64.to_radians().cos().powi(32)).abs() < 1e-12 && (w - 0.4931).abs() < 1e-4,
            "{w}"
        );
    }

    #[test]
    fn a_brighter_neighbour_weighs_as_its_inverse() {
        assert_eq!(radiance_weight(0.0, 0.0), 1.0);
        assert_eq!(radiance_weight(0.3, 0.3), 1.0);
        assert_eq!(radiance_weight(0.0, 0.5), 0.0);
        // Ten times brighter: weight 1/100, so weight times radiance 1/10.
        assert!((radiance_weight(0.1, 1.0) - 0.01).abs() < 1e-15);
        assert_eq!(radiance_weight(1.0, 0.1), radiance_weight(0.1, 1.0));
        assert!((denoise_luminance([1.0; 3]) - 1.0).abs() < 1e-15);
    }

    #[test]
    fn the_combine_keeps_lit_and_shadowed_pixels_and_takes_the_filtered_ratio() {
        let lit = [0.7, 0.5, 0.3];
        // Filtered pair equal: the pixel is lit as it was, whatever its own pair.
        assert_eq!(
            ratio_combine(lit, [0.2; 3], [0.2; 3], [0.4; 3], [0.4; 3]),
            lit
        );
        // In umbra among umbra: the filtered ratio is 0, and so was its own.
        assert_eq!(
            ratio_combine(lit, [0.0; 3], [0.5; 3], [0.0; 3], [0.3; 3]),
            lit
        );
        // Lit itself among shadowed neighbours: a fifth of its 0.5.
        let got = ratio_combine(lit, [0.5; 3], [0.5; 3], [0.1; 3], [0.5; 3]);
        assert!(
            got.iter()
                .zip(lit)
                .all(|(g, l)| (g - (l - 0.4)).abs() < 1e-15),
            "{got:?}"
        );
        // Half the filtered ratio: u0/2 in place of s0.
        let got = ratio_combine([1.0; 3], [0.1; 3], [0.8; 3], [0.25; 3], [0.5; 3]);
        assert!(got.iter().all(|&v| (v - 1.3).abs() < 1e-15), "{got:?}");
    }

    /// A 17x9 plane facing the camera whose left half is in umbra and right
    /// half lit, one penumbra column of noisy ratios between: the filter
    /// leaves pixels whose neighbourhood is all lit or all dark as they
    /// were, bit for bit, and smooths the column.
    #[test]
    fn a_flat_edge_keeps_its_umbra_and_its_lit_side() {
        let (w, h) = (17usize, 9usize);
        let camera = crate::scene::camera::Camera {
            position: DVec3::new(0.0, 0.0, 5.0),
            target: DVec3::ZERO,
            up: DVec3::Y,
            projection: crate::scene::camera::Projection::Orthographic { height: 2.0 },
        };
        let world_to_clip =
            camera.world_to_clip_jittered((w as u32, h as u32), (1.0, 10.0), [0.0; 2]);
        let clip_to_world = world_to_clip.inverse();
        let mut inp = DenoiseInputs {
            width: w,
            height: h,
            world_to_clip,
            position: Vec::new(),
            geometric_normal: vec![DVec3::Z; w * h],
            shading_normal: vec![DVec3::Z; w * h],
            shadowed: Vec::new(),
            unshadowed: vec![[0.5; 3]; w * h],
            lit: Vec::new(),
            mixed: false,
        };
        for i in 0..w * h {
            let (x, y) = (i % w, i / w);
            // The plane z = 0: its clip depth from the camera 5 away.
            let c = world_to_clip * DVec4::new(0.0, 0.0, 0.0, 1.0);
            let p = unproject(
                clip_to_world,
                [x as f64 + 0.5, y as f64 + 0.5],
                [w as f64, h as f64],
                c.z / c.w,
            );
            inp.position.push(Some(p));
            let v = match x {
                0..8 => 0.0,
                8 => [0.1, 0.4][y % 2],
                _ => 0.5,
            };
            inp.shadowed.push([v; 3]);
            inp.lit.push([v + 0.05; 3]);
        }
        let out = denoise_reference(&inp, 1);
        for i in 0..w * h {
            let x = i % w;
            if !(6..=10).contains(&x) {
                assert_eq!(out[i], inp.lit[i], "pixel {x}, {}", i / w);
            }
        }
        // The column's alternating 0.1, 0.4 is pulled toward its mean.
        let column: Vec<f64> = (1..h - 1).map(|y| out[y * w + 8][0]).collect();
        let spread = column.iter().cloned().fold(f64::MIN, f64::max)
            - column.iter().cloned().fold(f64::MAX, f64::min);
        assert!(spread < 0.1, "{column:?}");
    }
}
