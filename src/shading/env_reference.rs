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

/// The exact irradiance of the piecewise-constant cubemap at normal `n`
/// (unit). `face_moment` is [`face_moments`] of the same cubemap.
pub fn env_reference(n: DVec3, cube: &Cubemap, face_moment: &[[DVec3; 3]; 6]) -> [f64; 3] {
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
            for col in 0..m {
                let (s0, s1) = (texel_edge(col, m), texel_edge(col + 1, m));
                let c = [
                    nf + s0 * nu + t0 * nv,
                    nf + s1 * nu + t0 * nv,
                    nf + s1 * nu + t1 * nv,
                    nf + s0 * nu + t1 * nv,
                ];
                let i = cube.index(face, col, row);
                let l = cube.texels[i];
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
                    e[ch] += l[ch] * w;
                }
            }
        }
    }
    e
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
