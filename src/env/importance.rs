//! Importance sampling of an environment cube for its shadow rays
//! (docs/math.md section 12.3): texel `t` is drawn with probability
//! `P_t` proportional to its mean radiance times its solid angle, by
//! Walker's alias method (Vose's construction, "A linear algorithm for
//! generating random numbers with a given distribution", 1991: a uniform
//! bucket, then a second uniform keeps it or takes its alias), then a
//! point uniform in its face-plane square. The density of a direction `w`
//! in texel `t` is `P_t |q|^3 / h^2` (`q` its face-plane point, `h = 2/M`
//! the texel's side: `dw = ds dt / |q|^3`). The GPU's copy is
//! [`EnvSampler::gpu_data`]; `env_visibility` in
//! `shaders/inc/visibility.glsl` samples it as [`EnvSampler::sample`] does.
//! The GPU's compute passes build the same distribution by the sweep
//! ([`super::alias`], docs/math.md section 12.3.1), in the same layout.

use crate::geometry::cube::{Cubemap, face_of, face_point};
use glam::DVec3;

/// vec4s per texel in [`EnvSampler::gpu_data`].
pub const SAMPLER_VEC4S: usize = 2;

#[derive(Debug)]
pub struct EnvSampler {
    pub size: usize,
    /// Each texel's radiance and probability.
    pub radiance: Vec<[f64; 3]>,
    pub prob: Vec<f64>,
    /// The alias table: bucket `k` keeps `k` if the draw's fraction is
    /// below `threshold[k]`, else gives `alias[k]`.
    pub threshold: Vec<f64>,
    pub alias: Vec<u32>,
}

/// A drawn direction: unit `w`, its texel, and its density.
#[derive(Clone, Copy, Debug)]
pub struct EnvSample {
    pub w: DVec3,
    pub texel: usize,
    pub pdf: f64,
}

/// Each texel's weight: its mean radiance times its solid angle, negative
/// (or NaN) radiance counting as none, as on the GPU; a black cube's are
/// the solid angles.
pub fn texel_weights(cube: &Cubemap) -> Vec<f64> {
    let weight = |i: usize| {
        let l = cube.texels[i];
        ((l[0] + l[1] + l[2]) / 3.0 * cube.solid_angle[i]).max(0.0)
    };
    let w: Vec<f64> = (0..cube.texels.len()).map(weight).collect();
    if w.iter().sum::<f64>() > 0.0 {
        w
    } else {
        cube.solid_angle.clone()
    }
}

impl EnvSampler {
    /// The sampler of `cube`; a black cube is sampled by solid angle.
    pub fn new(cube: &Cubemap) -> EnvSampler {
        let n = cube.texels.len();
        let w = texel_weights(cube);
        let total: f64 = w.iter().sum();
        let prob: Vec<f64> = w.iter().map(|x| x / total).collect();
        // Vose: scaled probabilities split into small (< 1) and large.
        let mut scaled: Vec<f64> = prob.iter().map(|p| p * n as f64).collect();
        let mut threshold = vec![1.0; n];
        let mut alias: Vec<u32> = (0..n as u32).collect();
        let (mut small, mut large): (Vec<usize>, Vec<usize>) =
            (0..n).partition(|&i| scaled[i] < 1.0);
        while let (Some(&s), Some(&l)) = (small.last(), large.last()) {
            small.pop();
            threshold[s] = scaled[s];
            alias[s] = l as u32;
            scaled[l] -= 1.0 - scaled[s];
            if scaled[l] < 1.0 {
                large.pop();
                small.push(l);
            }
        }
        // What is left is 1 up to rounding: it keeps itself.
        for i in small.into_iter().chain(large) {
            threshold[i] = 1.0;
        }
        EnvSampler {
            size: cube.size,
            radiance: cube.texels.clone(),
            prob,
            threshold,
            alias,
        }
    }

    /// Per texel `(radiance, P_t), (threshold, alias, 0, 0)`.
    pub fn gpu_data(&self) -> Vec<[f32; 4]> {
        let mut out = Vec::with_capacity(self.prob.len() * SAMPLER_VEC4S);
        for i in 0..self.prob.len() {
            let l = self.radiance[i];
            out.push([l[0] as f32, l[1] as f32, l[2] as f32, self.prob[i] as f32]);
            out.push([self.threshold[i] as f32, self.alias[i] as f32, 0.0, 0.0]);
        }
        out
    }

    /// The direction for uniform `u` in `[0, 1)^3` and `keep` in `[0, 1)`:
    /// `u.x` picks the bucket, `keep` its texel or its alias, `(u.y, u.z)`
    /// the point in the texel's square.
    pub fn sample(&self, u: DVec3, keep: f64) -> EnvSample {
        let n = self.prob.len();
        let k = ((u.x * n as f64) as usize).min(n - 1);
        let t = if keep < self.threshold[k] {
            k
        } else {
            self.alias[k] as usize
        };
        let m = self.size;
        let (face, rc) = (t / (m * m), t % (m * m));
        let (row, col) = (rc / m, rc % m);
        let h = 2.0 / m as f64;
        let q = face_point(
            face,
            -1.0 + (col as f64 + u.y) * h,
            -1.0 + (row as f64 + u.z) * h,
        );
        let len = q.length();
        EnvSample {
            w: q / len,
            texel: t,
            pdf: self.prob[t] * len.powi(3) / (h * h),
        }
    }

    /// The texel direction `w` falls in.
    pub fn texel_of(&self, w: DVec3) -> usize {
        let (face, s, t) = face_of(w);
        let m = self.size;
        let col = (((s + 1.0) * 0.5 * m as f64) as usize).min(m - 1);
        let row = (((t + 1.0) * 0.5 * m as f64) as usize).min(m - 1);
        (face * m + row) * m + col
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::Rng;

    fn cube() -> Cubemap {
        let mut rng = Rng::new(9);
        let m = 6;
        let texels = (0..6 * m * m)
            .map(|i| {
                if i % 7 == 0 {
                    [0.0; 3]
                } else {
                    [
                        rng.range(0.0, 2.0),
                        rng.range(0.0, 1.0),
                        rng.range(0.0, 40.0 * (i == 17) as u8 as f64 + 0.5),
                    ]
                }
            })
            .collect();
        Cubemap::from_texels(m, texels)
    }

    /// The alias table draws each texel with its probability: the share of
    /// the fraction line each texel owns, summed over buckets, is `P_t`
    /// (to 1e-12), so the sampling is exactly the stated density.
    #[test]
    fn the_alias_table_draws_each_texel_with_its_probability() {
        let s = EnvSampler::new(&cube());
        let n = s.prob.len();
        let mut owned = vec![0.0; n];
        for k in 0..n {
            owned[k] += s.threshold[k] / n as f64;
            owned[s.alias[k] as usize] += (1.0 - s.threshold[k]) / n as f64;
        }
        for t in 0..n {
            assert!(
                (owned[t] - s.prob[t]).abs() < 1e-12,
                "texel {t}: {} vs {}",
                owned[t],
                s.prob[t]
            );
        }
        assert!(
            s.prob
                .iter()
                .enumerate()
                .all(|(i, &p)| (i % 7 == 0) == (p == 0.0))
        );
    }

    /// Importance sampling integrates: the mean of `L(w) max(0, n.w) /
    /// pdf(w)` over 200k draws is the cube's exact irradiance (each
    /// texel's radiance times its clipped cosine integral), within 1% (the
    /// estimator's standard error here is about 0.2%) for three normals,
    /// and each draw lands in the texel it names.
    #[test]
    fn importance_sampling_integrates_the_cube() {
        let c = cube();
        let s = EnvSampler::new(&c);
        let mut rng = Rng::new(4);
        for n in [DVec3::Y, DVec3::new(0.3, -0.5, 0.8).normalize(), DVec3::X] {
            let exact: f64 = (0..c.texels.len())
                .map(|i| {
                    let (face, rc) = (i / 36, i % 36);
                    let corners = c.texel_corners(face, rc % 6, rc / 6);
                    c.texels[i][0] * crate::geometry::cube::clipped_cosine_integral(&corners, n)
                })
                .sum();
            let draws = 200_000;
            let mean: f64 = (0..draws)
                .map(|_| {
                    let x = s.sample(
                        DVec3::new(rng.uniform(), rng.uniform(), rng.uniform()),
                        rng.uniform(),
                    );
                    assert_eq!(s.texel_of(x.w), x.texel);
                    s.radiance[x.texel][0] * x.w.dot(n).max(0.0) / x.pdf
                })
                .sum::<f64>()
                / draws as f64;
            assert!(
                (mean - exact).abs() < 0.01 * exact,
                "n {n}: {mean} vs {exact}"
            );
        }
    }
}
