//! The glossy prefilter on the GPU (docs/math.md section 14.2.1):
//! `shaders/prefilter.comp` makes `env-phong-prefiltered:R`'s levels for a
//! new map, and this module makes what it reads (per level its plan, the
//! map's 2 x 2 mips and their tiles) and holds its f64 twins (same
//! names). Each level's texel is `(s+1)/(2 pi) sum_t L_t integral_t
//! max(0, d.w)^s dw`, as [`super::prefilter`] (the CPU's bake, the
//! oracle), by one rule on every texel: the map merged while its texels
//! stay points to the lobe, else a `q x q` Gauss-Legendre rule on each
//! full-size texel, `q` up to [`MAX_GPU_GAUSS`] (the CPU's polar rule for
//! the narrowest lobes is not ported). The lobe is `exp(s ln(1 - x))`
//! with `x = |d - w|^2 / 2`, not `c^s`: near the lobe's axis `c` is 1 to
//! f32's spacing, and raising it to `s = 16384` would multiply that error.

use crate::geometry::cube::{Cubemap, face_point, texel_edge};
use crate::shading::env_phong::{
    METHOD_SKIP, PREFILTER_LEVELS, lobe_reach_cos, prefilter_level_offset, prefilter_level_size,
};
use crate::shading::quadrature::gauss_legendre;
use glam::DVec3;
use std::f64::consts::PI;

pub use super::prefilter::{GAUSS_RULE, POINT_RULE as RULE};
/// The most Gauss-Legendre nodes a side a texel takes: the CPU's
/// `MAX_GAUSS`, 16. One tile's loops at 12 and more (8 x 8 texels of
/// `q + q^2` node iterations) are over [`LOOP_BUDGET`], so such a level
/// goes a tile a dispatch (17481 at 16, under the 20000 where levels were
/// seen to go wrong); on faces of 64 the narrowest level takes 8 (4681).
pub const MAX_GPU_GAUSS: usize = super::prefilter::MAX_GAUSS;
/// The loop iterations one invocation may run, as [`tile_chunks`] counts
/// them: lavapipe ends an invocation's loops silently after 65535 in all
/// (llvmpipe's `LP_MAX_TGSI_LOOP_ITERATIONS`, one count shared by every
/// loop of the shader). Measured here: levels go wrong past 20000 to 24000
/// of these iterations (the limiter counts about three for each of ours),
/// so a level is dispatched in chunks of tiles whose worst case (every
/// texel of every tile reached) stays within half that.
pub const LOOP_BUDGET: usize = 10000;
/// Texels a side of a tile (`PREFILTER_TILE` of `shaders/layout.txt`).
pub const TILE: usize = 8;
const _: () = assert!(crate::layout::PREFILTER_TILE as usize == TILE);

/// One level of the GPU's bake.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LevelPlan {
    /// `s = 2^j`.
    pub j: usize,
    /// The level's face size.
    pub size: usize,
    /// The face size of the mip it sums (the map's, or merged).
    pub src: usize,
    /// Gauss-Legendre nodes a side (1: the texel's centre).
    pub q: usize,
    /// The cosine of the lobe's reach (`lobe_reach_cos` at `METHOD_SKIP`).
    pub reach_cos: f64,
}

/// The nodes a side the CPU's bake takes on full-size texels of faces `m`
/// at `s` (`super::prefilter::gauss_nodes`, `rho = sqrt 2/m`).
fn wanted_q(m: usize, s: f64) -> usize {
    super::prefilter::gauss_nodes(s, std::f64::consts::SQRT_2 / m as f64)
}

/// Whether the GPU's rule holds on faces of `m`: the CPU's bake takes no
/// polar rule there (its narrowest level wants at most [`MAX_GPU_GAUSS`]
/// nodes a side by `GAUSS_RULE`). Faces of 57 and more qualify; smaller
/// ones are baked on the CPU, whose polar rule integrates lobes much
/// narrower than a texel.
pub fn gpu_rule_holds(m: usize) -> bool {
    let rho = std::f64::consts::SQRT_2 / m as f64;
    let s = (1u64 << (PREFILTER_LEVELS - 1)) as f64;
    (s * rho * rho / GAUSS_RULE).sqrt().ceil() as usize <= MAX_GPU_GAUSS
}

/// The plan of `env-phong-prefiltered:R` on a map of faces `m`: per level,
/// the mip merged while the next coarser texel's half-diagonal `rho =
/// sqrt 2/src` keeps `s rho^2 <= RULE` (the CPU's merge), then
/// [`wanted_q`] nodes a side on the full-size texels (the CPU's `q`), at
/// most [`MAX_GPU_GAUSS`].
pub fn level_plans(m: usize, r: usize) -> Vec<LevelPlan> {
    (0..PREFILTER_LEVELS)
        .map(|j| {
            let s = (1u64 << j) as f64;
            let rho = |src: usize| std::f64::consts::SQRT_2 / src as f64;
            let mut src = m;
            while src.is_multiple_of(2) && src > 1 && s * rho(src / 2).powi(2) <= RULE {
                src /= 2;
            }
            let q = if src < m {
                1
            } else {
                wanted_q(m, s).clamp(1, MAX_GPU_GAUSS)
            };
            LevelPlan {
                j,
                size: prefilter_level_size(r, j),
                src,
                q,
                reach_cos: lobe_reach_cos(1 << j, METHOD_SKIP),
            }
        })
        .collect()
}

/// The ranges of tiles a level is dispatched in: consecutive tiles while
/// the shader's loop iterations over them, every texel reached, stay
/// within [`LOOP_BUDGET`]: one a tile, a row and a texel, and a texel's
/// `q + q^2` of its two node loops (none at `q = 1`).
pub fn tile_chunks(plan: &LevelPlan) -> Vec<(usize, usize)> {
    let tile = plan.src.min(TILE);
    let per = plan.src.div_ceil(tile);
    let nodes = if plan.q == 1 {
        0
    } else {
        plan.q + plan.q * plan.q
    };
    let cost = 1 + tile + tile * tile * (1 + nodes);
    let step = (LOOP_BUDGET / cost).max(1);
    let n = 6 * per * per;
    (0..n)
        .step_by(step)
        .map(|k| (k, (k + step).min(n)))
        .collect()
}

/// The map merged `2^k x 2^k` for each size in `sizes` (each dividing
/// `m`): the mean radiance over each merged texel's solid angle, one
/// array per size.
pub fn mips(cube: &Cubemap, sizes: &[usize]) -> Vec<Vec<[f64; 3]>> {
    let m = cube.size;
    sizes
        .iter()
        .map(|&size| {
            let b = m / size;
            (0..6 * size * size)
                .map(|o| {
                    let (face, rest) = (o / (size * size), o % (size * size));
                    let (row, col) = (rest / size, rest % size);
                    let (mut p, mut a) = ([0.0; 3], 0.0);
                    for tr in row * b..(row + 1) * b {
                        for tc in col * b..(col + 1) * b {
                            let i = cube.index(face, tc, tr);
                            for c in 0..3 {
                                p[c] += cube.texels[i][c] * cube.solid_angle[i];
                            }
                            a += cube.solid_angle[i];
                        }
                    }
                    p.map(|x| x / a)
                })
                .collect()
        })
        .collect()
}

fn angle_to(centre: DVec3, q: DVec3) -> f64 {
    centre.dot(q.normalize()).clamp(-1.0, 1.0).acos()
}

/// The tiles of a cube of faces `src` for a lobe of reach `reach_cos`:
/// per tile of [`TILE`] x [`TILE`] texels (fewer at a small face), two
/// vec4s, `(centre, cos of the reach plus its cone)` and `(cos of the
/// reach plus its largest texel's cone, 0, 0, 0)`: a direction `d` below
/// the first skips the tile, below the second a texel (by its centre).
pub fn tiles(src: usize, reach_cos: f64) -> Vec<[f64; 4]> {
    let tile = src.min(TILE);
    let per = src.div_ceil(tile);
    let reach = reach_cos.clamp(-1.0, 1.0).acos();
    let cut = |a: f64| (reach + a).min(PI).cos();
    let mut out = Vec::with_capacity(12 * per * per);
    for face in 0..6 {
        for tr in 0..per {
            for tc in 0..per {
                let (r0, r1) = (tr * tile, ((tr + 1) * tile).min(src));
                let (c0, c1) = (tc * tile, ((tc + 1) * tile).min(src));
                let corners = |s0, s1, t0, t1| {
                    [(s0, t0), (s1, t0), (s0, t1), (s1, t1)].map(|(s, t)| face_point(face, s, t))
                };
                let (s0, s1) = (texel_edge(c0, src), texel_edge(c1, src));
                let (t0, t1) = (texel_edge(r0, src), texel_edge(r1, src));
                let centre = face_point(face, 0.5 * (s0 + s1), 0.5 * (t0 + t1)).normalize();
                let cone = corners(s0, s1, t0, t1)
                    .iter()
                    .map(|&q| angle_to(centre, q))
                    .fold(0.0, f64::max);
                let mut texel_cone: f64 = 0.0;
                for row in r0..r1 {
                    for col in c0..c1 {
                        let (a0, a1) = (texel_edge(col, src), texel_edge(col + 1, src));
                        let (b0, b1) = (texel_edge(row, src), texel_edge(row + 1, src));
                        let c = face_point(face, 0.5 * (a0 + a1), 0.5 * (b0 + b1)).normalize();
                        for q in corners(a0, a1, b0, b1) {
                            texel_cone = texel_cone.max(angle_to(c, q));
                        }
                    }
                }
                out.push([centre.x, centre.y, centre.z, cut(cone)]);
                out.push([cut(texel_cone), 0.0, 0.0, 0.0]);
            }
        }
    }
    out
}

/// `max(0, c)^s` for `c = 1 - x`, `x = |d - w|^2 / 2` (twin of
/// `lobe_power`): `exp(s ln(1 - x))`, the logarithm by its series where
/// `x < 0.05` (to `x^4/4`: the next term is below 2e-8 of it there).
pub fn lobe_power(x: f64, s: f64) -> f64 {
    if x >= 1.0 {
        return 0.0;
    }
    let ln = if x < 0.05 {
        -x * (1.0 + x * (0.5 + x * (1.0 / 3.0 + 0.25 * x)))
    } else {
        (1.0 - x).ln()
    };
    (s * ln).exp()
}

/// The `q x q` rule `rule` of the lobe about `d` over the full-size
/// texel centred at `(sc, tc)` of face `tf`, half-width `half`, without the
/// texel's area (twin of `texel_lobe`).
pub fn texel_lobe(
    d: DVec3,
    tf: usize,
    sc: f64,
    tc: f64,
    half: f64,
    s: f64,
    rule: &[(f64, f64)],
) -> f64 {
    let mut w = 0.0;
    for &(x, wx) in rule {
        for &(y, wy) in rule {
            let p = face_point(tf, sc + half * x, tc + half * y);
            let len = p.length();
            let u = d - p / len;
            w += wx * wy * lobe_power(0.5 * u.dot(u), s) / (len * len * len);
        }
    }
    w
}

/// Level `plan`'s texel `i` (twin of `prefilter_texel` in
/// `shaders/prefilter.comp`): the sum over the tiles of `mip` (faces
/// `plan.src`) that `d` reaches, of each reached texel's radiance times
/// its `q x q` Gauss rule of the lobe, normalised by `(s+1)/(2 pi)`.
pub fn prefilter_texel(
    plan: &LevelPlan,
    mip: &[[f64; 3]],
    tiles: &[[f64; 4]],
    rule: &[(f64, f64)],
    i: usize,
) -> [f64; 3] {
    let (size, src) = (plan.size, plan.src);
    let s = (1u64 << plan.j) as f64;
    let (face, rest) = (i / (size * size), i % (size * size));
    let h = 1.0 / size as f64;
    let d = face_point(
        face,
        texel_edge(rest % size, size) + h,
        texel_edge(rest / size, size) + h,
    )
    .normalize();
    let tile = src.min(TILE);
    let per = src.div_ceil(tile);
    let half = 1.0 / src as f64;
    let mut acc = [0.0; 3];
    for k in 0..6 * per * per {
        let (t0, t1) = (tiles[2 * k], tiles[2 * k + 1]);
        if d.dot(DVec3::new(t0[0], t0[1], t0[2])) < t0[3] {
            continue;
        }
        let tf = k / (per * per);
        let (tr, tc) = ((k % (per * per)) / per, k % per);
        for row in tr * tile..((tr + 1) * tile).min(src) {
            for col in tc * tile..((tc + 1) * tile).min(src) {
                let l = mip[(tf * src + row) * src + col];
                if l == [0.0; 3] {
                    continue;
                }
                let (sc, tcn) = (texel_edge(col, src) + half, texel_edge(row, src) + half);
                if d.dot(face_point(tf, sc, tcn).normalize()) < t1[0] {
                    continue;
                }
                let w = texel_lobe(d, tf, sc, tcn, half, s, rule);
                for c in 0..3 {
                    acc[c] += l[c] * w * half * half;
                }
            }
        }
    }
    let norm = (s + 1.0) / (2.0 * PI);
    acc.map(|x| x * norm)
}

/// The whole of `env-phong-prefiltered:R` by [`prefilter_texel`] (the
/// layout of [`super::prefilter::prefilter`]), in f64 on the CPU.
pub fn prefilter_twin(cube: &Cubemap, r: usize) -> Vec<[f64; 3]> {
    let plans = level_plans(cube.size, r);
    let mut out = Vec::with_capacity(prefilter_level_offset(r, PREFILTER_LEVELS));
    for plan in &plans {
        let mip = &mips(cube, &[plan.src])[0];
        let tiles = tiles(plan.src, plan.reach_cos);
        let rule = gauss_legendre(plan.q);
        out.extend(crate::parallel::parallel_map(
            6 * plan.size * plan.size,
            |i| prefilter_texel(plan, mip, &tiles, &rule, i),
        ));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::cube::random_test_cube;

    /// The twin's rule against the CPU's bake (which merges by moment
    /// directions and keeps its nodes) on a random map of faces 64, the
    /// smallest the rule holds on: each level's worst texel.
    #[test]
    fn the_gpu_rule_is_the_cpu_bake() {
        assert!(gpu_rule_holds(64) && !gpu_rule_holds(32));
        let cube = random_test_cube(64, 6);
        let r = 8;
        let (ours, cpu) = (
            prefilter_twin(&cube, r),
            super::super::prefilter::prefilter(&cube, r),
        );
        let mut bad = false;
        for j in 0..PREFILTER_LEVELS {
            let (o, n) = (
                prefilter_level_offset(r, j),
                6 * prefilter_level_size(r, j).pow(2),
            );
            let worst = (o..o + n)
                .map(|i| (ours[i][1] - cpu[i][1]).abs() / cpu[i][1])
                .fold(0.0, f64::max);
            println!("level {j}: {worst:.2e}");
            bad |= worst >= 2e-3;
        }
        assert!(!bad);
    }
}
