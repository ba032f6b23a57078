//! The glossy prefilter bake (docs/math.md section 14): the data of
//! `env-phong-prefiltered:R`, made once per map and size beside the map's
//! other precomputes. The layout it fills and the twin that reads it,
//! `env_phong_prefiltered`, are [`crate::shading::env_phong`]'s.

use crate::geometry::cube::{Cubemap, face_point, texel_edge};
use crate::parallel::parallel_map;
use crate::shading::env_phong::*;
use crate::shading::quadrature::gauss_legendre;
use glam::DVec3;
use std::f64::consts::PI;

/// The source of one prefilter level: the map merged 2x2 down to the
/// coarsest size whose texels the lobe sees as points (see
/// [`prefilter_level`]), with each merged texel's cone, grouped in tiles
/// of up to 8 x 8 with their own cones (a lobe's reach rejects a tile with
/// one dot product); black texels are in no tile.
struct Merged {
    /// `sum L_t Omega_t` per merged texel.
    power: Vec<[f64; 3]>,
    /// The unit direction of `sum m_t` (the texels' vector moments).
    direction: Vec<DVec3>,
    /// The largest angle from `direction` to the merged texel's corners.
    radius: Vec<f64>,
    /// Per tile: its unit centre direction, angular radius, and texels.
    tiles: Vec<(DVec3, f64, Vec<usize>)>,
}

fn cone_of(c: &[DVec3; 4], centre: DVec3) -> f64 {
    c.iter()
        .map(|q| centre.dot(q.normalize()).clamp(-1.0, 1.0).acos())
        .fold(0.0, f64::max)
}

fn merged(cube: &Cubemap, size: usize) -> Merged {
    let m = cube.size;
    let b = m / size;
    let n = 6 * size * size;
    let (mut power, mut direction, mut radius) =
        (vec![[0.0; 3]; n], vec![DVec3::ZERO; n], vec![0.0; n]);
    for face in 0..6 {
        for row in 0..size {
            for col in 0..size {
                let o = (face * size + row) * size + col;
                let mut moment = DVec3::ZERO;
                for tr in row * b..(row + 1) * b {
                    for tc in col * b..(col + 1) * b {
                        let i = cube.index(face, tc, tr);
                        for ch in 0..3 {
                            power[o][ch] += cube.texels[i][ch] * cube.solid_angle[i];
                        }
                        moment += cube.moment[i];
                    }
                }
                direction[o] = moment.normalize();
                let (s0, s1) = (texel_edge(col, size), texel_edge(col + 1, size));
                let (t0, t1) = (texel_edge(row, size), texel_edge(row + 1, size));
                radius[o] = cone_of(&patch_corners(face, s0, s1, t0, t1), direction[o]);
            }
        }
    }
    let tile = size.min(8);
    let per = size.div_ceil(tile);
    let mut tiles = Vec::new();
    for face in 0..6 {
        for tr in 0..per {
            for tc in 0..per {
                let (r0, r1) = (tr * tile, ((tr + 1) * tile).min(size));
                let (c0, c1) = (tc * tile, ((tc + 1) * tile).min(size));
                // Black texels add nothing (radiance is never negative):
                // left out, a sun on a black map costs its own texels.
                let texels: Vec<usize> = (r0..r1)
                    .flat_map(|row| (c0..c1).map(move |col| (face * size + row) * size + col))
                    .filter(|&o| power[o] != [0.0; 3])
                    .collect();
                if texels.is_empty() {
                    continue;
                }
                let (s0, s1) = (texel_edge(c0, size), texel_edge(c1, size));
                let (t0, t1) = (texel_edge(r0, size), texel_edge(r1, size));
                let c = patch_corners(face, s0, s1, t0, t1);
                let centre = ((c[0] + c[1] + c[2] + c[3]) * 0.25).normalize();
                tiles.push((centre, cone_of(&c, centre), texels));
            }
        }
    }
    Merged {
        power,
        direction,
        radius,
        tiles,
    }
}

/// The `q x q` Gauss-Legendre nodes of every full-resolution texel on its
/// face-plane square (`dw = dA / |x|^3` on the plane at distance 1): per
/// node its unit direction and `L` times its weight, so that
/// `integral_texel L max(0, d.w)^s dw ~ sum_k max(0, d.w_k)^s W_k`.
fn texel_nodes(cube: &Cubemap, q: usize) -> Vec<(DVec3, [f64; 3])> {
    let nodes = gauss_legendre(q);
    let m = cube.size;
    let mut out = Vec::with_capacity(cube.texels.len() * q * q);
    for i in 0..cube.texels.len() {
        let (face, rest) = (i / (m * m), i % (m * m));
        let (row, col) = (rest / m, rest % m);
        let (s0, s1) = (texel_edge(col, m), texel_edge(col + 1, m));
        let (t0, t1) = (texel_edge(row, m), texel_edge(row + 1, m));
        let (hs, ht) = (0.5 * (s1 - s0), 0.5 * (t1 - t0));
        for &(x, wx) in &nodes {
            for &(y, wy) in &nodes {
                let p = face_point(face, s0 + hs * (x + 1.0), t0 + ht * (y + 1.0));
                let len = p.length();
                let w = wx * wy * hs * ht / (len * len * len);
                out.push((p / len, cube.texels[i].map(|l| l * w)));
            }
        }
    }
    out
}

/// `x^(2^j)` by `j` squarings: bit for bit `x.powi(2^j)` (binary
/// exponentiation of a power of two squares `j` times and multiplies by
/// one once), without its library call in the bake's innermost loops.
#[inline]
fn pow_two_power(x: f64, j: u32) -> f64 {
    let mut w = x;
    for _ in 0..j {
        w *= w;
    }
    w
}

/// `integral_texel L max(0, d.w)^s dw` over full-resolution texel `i` by the
/// `q x q` Gauss-Legendre rule `rule` on its face-plane square, the nodes
/// made here ([`texel_nodes`] keeps them for small `q`).
fn texel_gauss(cube: &Cubemap, i: usize, d: DVec3, s: i32, rule: &[(f64, f64)]) -> [f64; 3] {
    let m = cube.size;
    let (face, rest) = (i / (m * m), i % (m * m));
    let (row, col) = (rest / m, rest % m);
    let (s0, s1) = (texel_edge(col, m), texel_edge(col + 1, m));
    let (t0, t1) = (texel_edge(row, m), texel_edge(row + 1, m));
    let (hs, ht) = (0.5 * (s1 - s0), 0.5 * (t1 - t0));
    let mut w = 0.0;
    for &(x, wx) in rule {
        for &(y, wy) in rule {
            let p = face_point(face, s0 + hs * (x + 1.0), t0 + ht * (y + 1.0));
            let len = p.length();
            let c = (d.dot(p) / len).max(0.0);
            // s = 2^j (every level's exponent).
            w += wx * wy * pow_two_power(c, s.trailing_zeros()) / (len * len * len);
        }
    }
    cube.texels[i].map(|l| l * w * hs * ht)
}

/// The most Gauss-Legendre nodes a side the prefilter gives a texel before
/// it takes the polar rule.
pub const MAX_GAUSS: usize = 16;

/// The lobe's largest second-order variation over a texel of angular
/// radius `rho` that a point rule may ignore: `s rho^2 <= POINT_RULE`.
pub const POINT_RULE: f64 = 0.01;

/// The same for a Gauss-Legendre rule of `q` nodes a side:
/// `s (rho/q)^2 <= GAUSS_RULE`. 0.04, not `POINT_RULE`: on a random map of
/// faces 64 the levels it sets (with `q` halved) hold the 0.01 rule's to
/// 6.8e-6 of their largest texel (`prefilter_plan`'s test), at a quarter
/// of the nodes.
pub const GAUSS_RULE: f64 = 0.04;

/// Past [`NARROW_FROM`] nodes a side, the Gauss rule's bound is
/// `NARROW_RULE`: a Gauss rule of `q` is exact to degree `2q - 1`, so many
/// nodes need less margin than a few. Measured on a random map of faces
/// 64, 0.16 at every level held the 0.04 rule's levels of 4 nodes and
/// more to 2.5e-5 of their largest texel, but not those it left with 1 or
/// 2 (3.1e-3): hence the two bounds (docs/math.md section 14.2).
pub const NARROW_RULE: f64 = 0.16;
/// See [`NARROW_RULE`].
pub const NARROW_FROM: usize = 4;

/// Gauss-Legendre nodes a side for the lobe `s` over full-size texels of
/// angular half-diagonal `rho`: the least `q` with `s (rho/q)^2 <=
/// GAUSS_RULE`, or, where that is over [`NARROW_FROM`], the least with
/// `NARROW_RULE`, at least `NARROW_FROM`. The polar rule's test is the
/// first (`q` over [`MAX_GAUSS`]).
pub fn gauss_nodes(s: f64, rho: f64) -> usize {
    let q = |rule: f64| (s * rho * rho / rule).sqrt().ceil() as usize;
    let wide = q(GAUSS_RULE);
    if wide <= NARROW_FROM {
        wide
    } else {
        q(NARROW_RULE).max(NARROW_FROM)
    }
}

/// `cos(min(pi, a + b))`: the cosine a direction must reach to be within
/// angle `b` of a cone of half-angle `a`.
fn cos_sum(a: f64, b: f64) -> f64 {
    (a + b).min(PI).cos()
}

/// One prefilter level: for each texel centre `d` of an `R_j`-sized cube,
/// `(s_j+1)/(2 pi) integral L(w) max(0, d.w)^(s_j) dw` (the lobe without
/// the horizon clip, which prefiltering cannot know: `n` is not `R`).
/// Where the lobe is wide the map merged 2x2 (while its size stays even)
/// is summed as points, at the coarsest merge whose texels keep
/// `s rho^2 <= 0.01`; where it is narrow, each texel within reach by a
/// `q x q` Gauss-Legendre rule, `q` growing with `s rho^2` (up to 16), and
/// narrower still by [`patch_lobe_polar`].
/// Texels beyond the reach of [`METHOD_SKIP`] are skipped, by tile first.
fn prefilter_level(cube: &Cubemap, r: usize, j: usize) -> Vec<[f64; 3]> {
    let s = 1i32 << j;
    let size = prefilter_level_size(r, j);
    let reach = lobe_reach_cos(s as u32, METHOD_SKIP)
        .clamp(-1.0, 1.0)
        .acos();
    let mut src = cube.size;
    while src.is_multiple_of(2) && {
        let rho = std::f64::consts::SQRT_2 * 2.0 / src as f64;
        s as f64 * rho * rho <= POINT_RULE
    } {
        src /= 2;
    }
    let coarse = merged(cube, src);
    let rho_fine = std::f64::consts::SQRT_2 / cube.size as f64;
    let q_want = (s as f64 * rho_fine * rho_fine / GAUSS_RULE).sqrt().ceil() as usize;
    let q = gauss_nodes(s as f64, rho_fine).clamp(1, MAX_GAUSS);
    // Lobes too narrow for 16 x 16 nodes a texel: each texel by the polar
    // rule, exact along great semicircles (with n = d: no horizon).
    let polar = q_want > MAX_GAUSS;
    let point_rule = src < cube.size || q == 1;
    // The nodes of every texel are kept up to 8 x 8 (64 a texel); more are
    // made as needed (a 64-sized cube's 16 x 16 would take 300 MB).
    let stored = !point_rule && !polar && q <= 8;
    let nodes = if stored {
        texel_nodes(cube, q)
    } else {
        Vec::new()
    };
    let rule = gauss_legendre(q);
    let tile_cos: Vec<f64> = coarse.tiles.iter().map(|t| cos_sum(reach, t.1)).collect();
    let texel_cos: Vec<f64> = coarse
        .radius
        .iter()
        .map(|&rho| cos_sum(reach, rho))
        .collect();
    let norm = (s as f64 + 1.0) / (2.0 * PI);
    let out = |i: usize| -> [f64; 3] {
        let h = 1.0 / size as f64;
        let (face, rest) = (i / (size * size), i % (size * size));
        let (row, col) = (rest / size, rest % size);
        let d = face_point(face, texel_edge(col, size) + h, texel_edge(row, size) + h).normalize();
        let mut acc = [0.0; 3];
        for (tile, &tc) in coarse.tiles.iter().zip(&tile_cos) {
            if d.dot(tile.0) < tc {
                continue;
            }
            for &t in &tile.2 {
                let cd = d.dot(coarse.direction[t]);
                if cd < texel_cos[t] {
                    continue;
                }
                if point_rule {
                    let w = pow_two_power(cd.max(0.0), j as u32);
                    for ch in 0..3 {
                        acc[ch] += coarse.power[t][ch] * w;
                    }
                } else if polar {
                    let m = cube.size;
                    let (face, rest) = (t / (m * m), t % (m * m));
                    let c = cube.texel_corners(face, rest % m, rest / m);
                    let w = patch_lobe_polar(&c, d, d, s as u32);
                    for ch in 0..3 {
                        acc[ch] += cube.texels[t][ch] * w;
                    }
                } else if stored {
                    for (dir, wl) in &nodes[t * q * q..(t + 1) * q * q] {
                        let w = pow_two_power(d.dot(*dir).max(0.0), j as u32);
                        for ch in 0..3 {
                            acc[ch] += wl[ch] * w;
                        }
                    }
                } else {
                    let v = texel_gauss(cube, t, d, s, &rule);
                    for ch in 0..3 {
                        acc[ch] += v[ch];
                    }
                }
            }
        }
        acc.map(|x| x * norm)
    };
    parallel_map(6 * size * size, out)
}

/// The data of `env-phong-prefiltered:R`: [`PREFILTER_LEVELS`] cubes, level
/// `j` of size [`prefilter_level_size`] at [`prefilter_level_offset`],
/// each texel the normalised lobe integral `(s_j+1)/(2 pi) S` about its
/// centre with `s_j = 2^j` (what engines' `cmgen` or `ibl_sampler` bake, with
/// this lobe in place of GGX).
pub fn prefilter(cube: &Cubemap, r: usize) -> Vec<[f64; 3]> {
    (0..PREFILTER_LEVELS)
        .flat_map(|j| prefilter_level(cube, r, j))
        .collect()
}

#[cfg(test)]
mod tests {
    /// The squarings give powi's bits at every level's exponent.
    #[test]
    fn squaring_is_powi_bit_for_bit() {
        let mut rng = crate::rng::Rng::new(5);
        for _ in 0..10_000 {
            let x = rng.uniform();
            for j in 0..=14 {
                assert_eq!(
                    pow_two_power(x, j).to_bits(),
                    x.powi(1 << j).to_bits(),
                    "{x} {j}"
                );
            }
        }
    }
    use super::*;
    use crate::geometry::cube::{face_point, texel_edge};

    use crate::geometry::cube::random_test_cube as random_cube;

    /// The direction of texel `i`'s centre in a cube of faces `m`.
    fn centre(m: usize, i: usize) -> glam::DVec3 {
        let h = 1.0 / m as f64;
        let (face, rest) = (i / (m * m), i % (m * m));
        face_point(
            face,
            texel_edge(rest % m, m) + h,
            texel_edge(rest / m, m) + h,
        )
        .normalize()
    }

    fn rel(a: f64, b: f64) -> f64 {
        (a - b).abs() / b.abs().max(1e-300)
    }

    /// Each prefiltered level, read at one of its texel centres `d`, is the
    /// normalised reference with `n = R = d` (with `n = R` the horizon clip is
    /// the lobe's own, so the reference is the unclipped lobe prefiltering
    /// computes): the point and Gauss rules to 2e-3.
    #[test]
    fn prefiltered_levels_are_the_unclipped_lobe() {
        let cube = random_cube(16, 6);
        let size = 8;
        let data = prefilter(&cube, size);
        for j in [0, 3, 6, 10, 14] {
            let m = prefilter_level_size(size, j);
            let o = prefilter_level_offset(size, j);
            let s = 1u32 << j;
            for i in [0, 6 * m * m / 3, 6 * m * m - 1] {
                let d = centre(m, i);
                let want = env_phong_reference(d, d, s, &cube)[1] * (s as f64 + 1.0) / (2.0 * PI);
                assert!(
                    rel(data[o + i][1], want) < 2e-3,
                    "level {j} texel {i}: {} vs {want}",
                    data[o + i][1]
                );
                // The lookup at a texel centre of a level is that texel.
                let got =
                    env_phong_prefiltered(d, s, &data, size)[1] * (s as f64 + 1.0) / (2.0 * PI);
                assert!(rel(got, data[o + i][1]) < 1e-9);
            }
        }
    }

    /// On faces of 64 the narrow levels take the Gauss rule of
    /// [`gauss_nodes`] (8 nodes a side at most), not the polar rule:
    /// against the reference at texel centres, to 1e-4 (8e-7 measured).
    #[test]
    fn narrow_levels_on_faces_of_64_are_the_unclipped_lobe() {
        let cube = random_cube(64, 9);
        let size = 8;
        let data = prefilter(&cube, size);
        for j in [8, 11, 12, 13, 14] {
            let m = prefilter_level_size(size, j);
            let o = prefilter_level_offset(size, j);
            let s = 1u32 << j;
            for i in [5, 6 * m * m / 2 + 3, 6 * m * m - 2] {
                let d = centre(m, i);
                let want = env_phong_reference(d, d, s, &cube)[1] * (s as f64 + 1.0) / (2.0 * PI);
                let e = rel(data[o + i][1], want);
                println!("level {j} texel {i}: {e:.1e} from the reference");
                assert!(e < 1e-4, "level {j} texel {i}: {e:.2e}");
            }
        }
    }
}
