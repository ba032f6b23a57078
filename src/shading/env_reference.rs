//! Ground truth and Monte Carlo for environment irradiance (docs/math.md sections 7 and 6).
//!
//! The cubemap is taken as what it is: piecewise-constant radiance over
//! texels whose edges are great arcs. Its irradiance is then exactly
//! `E(n) = sum_t L_t integral_texel max(0, n.w) dw`. A texel wholly above the
//! horizon contributes `L_t n . m_t` with the exact vector moment
//! `m_t = integral_texel w dw`; a texel the horizon cuts is clipped by the
//! plane `n.q = 0` on the face and integrated by Lambert's polygon formula,
//! so no subdivision is needed near the horizon (the exact clip replaces
//! it). Faces wholly above the horizon use the per-face sums of `L_t m_t`.

use crate::geometry::cube::{Cubemap, FACE_AXES, clipped_cosine_integral, face_point, texel_edge};
use crate::rng::Rng;
use crate::shading::monte_carlo::McEstimate;
use glam::DVec3;
use std::f64::consts::PI;

/// `sum_t L_t m_t` per face and channel (the faces' exact vector moments).
pub fn face_moments(cube: &Cubemap) -> [[DVec3; 3]; 6] {
    let m2 = cube.size * cube.size;
    std::array::from_fn(|face| {
        std::array::from_fn(|ch| {
            (face * m2..(face + 1) * m2)
                .map(|i| cube.texels[i][ch] * cube.moment[i])
                .sum()
        })
    })
}

/// Per face and row, the running sums over the row's columns of `L_t m_t`
/// per channel: entry `(face M + row)(M + 1) + col` is the sum over the
/// row's first `col` texels (what [`env_reference`] takes for the texels
/// wholly above the horizon, a run of each row).
pub fn row_moment_sums(cube: &Cubemap) -> Vec<[DVec3; 3]> {
    let m = cube.size;
    let mut out = Vec::with_capacity(6 * m * (m + 1));
    for face in 0..6 {
        for row in 0..m {
            let mut acc = [DVec3::ZERO; 3];
            out.push(acc);
            for col in 0..m {
                let i = cube.index(face, col, row);
                for ch in 0..3 {
                    acc[ch] += cube.texels[i][ch] * cube.moment[i];
                }
                out.push(acc);
            }
        }
    }
    out
}

/// The exact irradiance of the piecewise-constant cubemap at normal `n`
/// (unit). `face_moment` is [`face_moments`] and `rows`
/// [`row_moment_sums`] of the same cubemap.
///
/// On a face the horizon cuts, `n.q` is linear, so along a row of texels it
/// changes monotonically (with `n.u`'s sign): the texels wholly above the
/// horizon are one run at one end of the row, found by binary search on the
/// same corner values a texel-by-texel test computes, and add `n` dotted
/// with their running sum; those wholly below are a run at the other end;
/// only the few the horizon cuts between them are clipped and integrated.
/// The cost per normal is `O(M log M)` per cut face, not `O(M^2)`.
pub fn env_reference(
    n: DVec3,
    cube: &Cubemap,
    face_moment: &[[DVec3; 3]; 6],
    rows: &[[DVec3; 3]],
) -> [f64; 3] {
    let m = cube.size;
    let mut e = [0.0; 3];
    for face in 0..6 {
        let [f, u, v] = FACE_AXES[face];
        let (nf, nu, nv) = (n.dot(f), n.dot(u), n.dot(v));
        // n.q is linear on the face: its extremes are at the corners.
        let lo = nf - nu.abs() - nv.abs();
        let hi = nf + nu.abs() + nv.abs();
        if hi <= 0.0 {
            continue;
        }
        if lo > 0.0 {
            for ch in 0..3 {
                e[ch] += n.dot(face_moment[face][ch]);
            }
            continue;
        }
        for row in 0..m {
            let (t0, t1) = (texel_edge(row, m), texel_edge(row + 1, m));
            let corners = |col: usize| {
                let (s0, s1) = (texel_edge(col, m), texel_edge(col + 1, m));
                [
                    nf + s0 * nu + t0 * nv,
                    nf + s1 * nu + t0 * nv,
                    nf + s1 * nu + t1 * nv,
                    nf + s0 * nu + t1 * nv,
                ]
            };
            let above = |col: usize| corners(col).iter().all(|&x| x > 0.0);
            let below = |col: usize| corners(col).iter().all(|&x| x <= 0.0);
            let (lit, cut) = if nu >= 0.0 {
                let first_above = partition_point(m, |c| !above(c));
                let first_not_below = partition_point(m, below);
                (first_above..m, first_not_below..first_above)
            } else {
                let first_not_above = partition_point(m, above);
                let first_below = partition_point(m, |c| !below(c));
                (0..first_not_above, first_not_above..first_below)
            };
            if !lit.is_empty() {
                let base = (face * m + row) * (m + 1);
                for ch in 0..3 {
                    e[ch] += n.dot(rows[base + lit.end][ch] - rows[base + lit.start][ch]);
                }
            }
            for col in cut {
                // A black texel adds nothing: no clip (a sun on a black
                // map costs its own texels, not the horizon's).
                let l = cube.texels[cube.index(face, col, row)];
                if l == [0.0; 3] {
                    continue;
                }
                let (s0, s1) = (texel_edge(col, m), texel_edge(col + 1, m));
                let w = clipped_cosine_integral(
                    &[
                        face_point(face, s0, t0),
                        face_point(face, s1, t0),
                        face_point(face, s1, t1),
                        face_point(face, s0, t1),
                    ],
                    n,
                );
                for ch in 0..3 {
                    e[ch] += l[ch] * w;
                }
            }
        }
    }
    e
}

/// The first `i < m` where `pred` turns false (`pred` true on a prefix of
/// `0..m`), by bisection.
fn partition_point(m: usize, pred: impl Fn(usize) -> bool) -> usize {
    let (mut lo, mut hi) = (0, m);
    while lo < hi {
        let mid = lo + (hi - lo) / 2;
        if pred(mid) {
            lo = mid + 1;
        } else {
            hi = mid;
        }
    }
    lo
}

/// Monte Carlo with `count` cosine-weighted directions about `n`:
/// `E ~= pi/N sum L(w_k)`, `L` read from the texel `w_k` falls in (so the
/// estimator is unbiased for [`env_reference`]). Per channel mean and
/// standard error.
pub fn mc_env_cosine(n: DVec3, cube: &Cubemap, count: usize, seed: u64) -> [McEstimate; 3] {
    let mut rng = Rng::new(seed);
    let (t, b) = n.any_orthonormal_pair();
    let mut sum = [0.0; 3];
    let mut sum_sq = [0.0; 3];
    for _ in 0..count {
        // Malley: uniform on the unit disc, lifted to the hemisphere.
        let r = rng.uniform().sqrt();
        let phi = 2.0 * PI * rng.uniform();
        let (x, y) = (r * phi.cos(), r * phi.sin());
        let z = (1.0 - x * x - y * y).max(0.0).sqrt();
        let w = x * t + y * b + z * n;
        let l = cube.sample_nearest(w);
        for ch in 0..3 {
            let f = PI * l[ch];
            sum[ch] += f;
            sum_sq[ch] += f * f;
        }
    }
    std::array::from_fn(|ch| McEstimate::from_sums(sum[ch], sum_sq[ch], count))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// [`env_reference`] texel by texel, as it was first written: every texel
    /// of a cut face tested and summed on its own. The independent check of
    /// the run-and-running-sum form (its unit tests).
    fn env_reference_texelwise(n: DVec3, cube: &Cubemap) -> [f64; 3] {
        let m = cube.size;
        let mut e = [0.0; 3];
        for face in 0..6 {
            let [f, u, v] = FACE_AXES[face];
            let (nf, nu, nv) = (n.dot(f), n.dot(u), n.dot(v));
            for row in 0..m {
                let (t0, t1) = (texel_edge(row, m), texel_edge(row + 1, m));
                for col in 0..m {
                    let (s0, s1) = (texel_edge(col, m), texel_edge(col + 1, m));
                    let c = [
                        nf + s0 * nu + t0 * nv,
                        nf + s1 * nu + t0 * nv,
                        nf + s1 * nu + t1 * nv,
                        nf + s0 * nu + t1 * nv,
                    ];
                    let i = cube.index(face, col, row);
                    let w = if c.iter().all(|&x| x > 0.0) {
                        n.dot(cube.moment[i])
                    } else if c.iter().all(|&x| x <= 0.0) {
                        continue;
                    } else {
                        clipped_cosine_integral(
                            &[
                                face_point(face, s0, t0),
                                face_point(face, s1, t0),
                                face_point(face, s1, t1),
                                face_point(face, s0, t1),
                            ],
                            n,
                        )
                    };
                    for ch in 0..3 {
                        e[ch] += cube.texels[i][ch] * w;
                    }
                }
            }
        }
        e
    }

    /// The run-and-running-sum form against the texel-by-texel sum on a
    /// noisy cube and on a sun (one texel 1e5 times the rest, the case
    /// where a running sum's difference loses most), at random normals and
    /// normals along the faces' axes and diagonals (where a row's runs are
    /// empty or whole): within 1e-12 of the value, or of 1e-12 of the map's
    /// peak irradiance where the value is far below it.
    #[test]
    fn runs_and_running_sums_match_the_texelwise_sum() {
        let mut rng = Rng::new(7);
        let m = 24;
        let noisy = Cubemap::from_texels(
            m,
            (0..6 * m * m)
                .map(|_| [rng.uniform(), 2.0 * rng.uniform(), 0.1 + rng.uniform()])
                .collect(),
        );
        let mut sun = Cubemap::uniform(m, [0.05, 0.04, 0.03]);
        sun.texels[(2 * m + 7) * m + 11] = [5e3, 4e3, 3e3];
        let mut normals: Vec<DVec3> = (0..400).map(|_| rng.unit_vector()).collect();
        for x in [-1.0, 0.0, 1.0] {
            for y in [-1.0, 0.0, 1.0] {
                for z in [-1.0, 0.0, 1.0] {
                    let d = DVec3::new(x, y, z);
                    if d != DVec3::ZERO {
                        normals.push(d.normalize());
                    }
                }
            }
        }
        for cube in [noisy, sun] {
            let (faces, rows) = (face_moments(&cube), row_moment_sums(&cube));
            let peak = normals
                .iter()
                .map(|&n| env_reference_texelwise(n, &cube)[0])
                .fold(0.0, f64::max);
            for &n in &normals {
                let got = env_reference(n, &cube, &faces, &rows);
                let want = env_reference_texelwise(n, &cube);
                for ch in 0..3 {
                    let err = (got[ch] - want[ch]).abs() / want[ch].abs().max(1e-12 * peak);
                    assert!(err < 1e-12, "n = {n}: {} vs {}", got[ch], want[ch]);
                }
            }
        }
    }
}
