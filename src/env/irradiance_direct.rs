//! The irradiance cube by direct sum, the GPU's route (`shaders/
//! irradiance_map.comp`; docs/math.md section 5.7): each output texel's
//! irradiance at its centre's direction `d` is `sum_t L_t max(0, d.m_t)`
//! over the source texels, `m_t` a texel's exact vector moment. Exact for
//! a texel wholly above `d`'s horizon; for the few the horizon cuts it
//! takes `max(0, d.m_t)` for the clipped integral, which it never exceeds
//! (`tests/env_compute.rs` measures the difference from the exact
//! `Environment::reference`). These are the shader's f64 twins (same
//! names) and the host's split of the sum into dispatches.

use super::cubemap::Cubemap;
use glam::DVec3;

/// The most source texels one dispatch sums: lavapipe ends an
/// invocation's loops after 65535 iterations, counting about three an
/// iteration (docs/math.md section 14.2.1).
pub const IRRADIANCE_CHUNK: usize = 8192;

/// The source texels `t0..t1`'s part of the irradiance at `d`.
pub fn irradiance_texel(d: DVec3, cube: &Cubemap, t0: usize, t1: usize) -> [f64; 3] {
    let mut e = [0.0; 3];
    for t in t0..t1 {
        let w = d.dot(cube.moment[t]).max(0.0);
        for (c, l) in e.iter_mut().zip(cube.texels[t]) {
            *c += l * w;
        }
    }
    e
}

/// The dispatches' ranges of source texels for a cube of `m` a side.
pub fn irradiance_chunks(m: usize) -> Vec<(usize, usize)> {
    let n = 6 * m * m;
    (0..n.div_ceil(IRRADIANCE_CHUNK))
        .map(|k| (k * IRRADIANCE_CHUNK, ((k + 1) * IRRADIANCE_CHUNK).min(n)))
        .collect()
}

/// The `r`-sized irradiance cube of `cube` by the GPU's route, in f64.
pub fn irradiance_twin(cube: &Cubemap, r: usize) -> Vec<[f64; 3]> {
    let grid = Cubemap::uniform(r, [0.0; 3]);
    let n = cube.texels.len();
    (0..6 * r * r)
        .map(|i| irradiance_texel(grid.texel_direction(i), cube, 0, n))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_chunks_cover_every_texel_once_within_the_loop_limit() {
        for m in [1, 16, 37, 64, 128] {
            let c = irradiance_chunks(m);
            assert_eq!(c[0].0, 0);
            assert_eq!(c.last().unwrap().1, 6 * m * m);
            assert!(c.windows(2).all(|w| w[0].1 == w[1].0));
            assert!(c.iter().all(|(a, b)| b > a && b - a <= IRRADIANCE_CHUNK));
        }
    }
}
