//! Cubemaps from an equirect or six face images: resampling, and the
//! equirect convention. The cube geometry itself is in [`crate::geometry::cube`].
//!
//! # Face axes
//!
//! Faces, texel edges and the exact texel geometry are in
//! [`crate::geometry::cube`] (re-exported here): Vulkan order and
//! orientation, so the same texels can be uploaded as a GPU cube image.
//!
//! # Equirect convention
//!
//! Mitsuba 3's `envmap`: direction `d` (unit, +Y up) reads the equirect at
//! `u = atan2(d.x, -d.z) / (2 pi)` wrapped to `[0, 1)` (columns, left to
//! right) and `v = acos(d.y) / pi` (rows, top = `+Y`).
//!
//! # Resampling
//!
//! An equirect is resampled flux-exactly ([`super::source`]): every source
//! texel's flux goes to the cube texels its footprint covers. Six-face and
//! cube sources: each cube texel is the solid-angle-weighted mean of `n x n`
//! bilinear samples of the source (a box filter over the texel's footprint;
//! `n` is chosen so the samples are no sparser than the source's texels),
//! crossing face seams (see [`sample_bilinear`]).

use super::load::HdrImage;
pub use crate::geometry::cube::*;
use glam::DVec3;
use std::f64::consts::PI;

impl Cubemap {
    /// Resamples an equirect (Mitsuba convention) to faces of `m` texels,
    /// flux-exactly: each cube texel's value times its solid angle is the
    /// source's integral over its footprint, the source piecewise constant
    /// over its texels (see [`super::source::flux_exact_cube`]).
    pub fn from_equirect(img: &HdrImage, m: usize) -> Self {
        super::source::flux_exact_cube(img, m)
    }

    /// Resamples six square faces (order and orientation as in the module
    /// docs, all of one size) to faces of `m` texels.
    /// This cube box-filtered to faces of `m` texels (bilinear samples
    /// across seams, as for six-face input).
    pub fn resampled(&self, m: usize) -> Self {
        let n = self.size.div_ceil(m).clamp(1, 16);
        Self::from_texels(
            m,
            box_filter(m, n, |d| sample_bilinear(self.size, &self.texels, d)),
        )
    }

    pub fn from_faces(faces: &[HdrImage; 6], m: usize) -> Self {
        let src = faces[0].width;
        let mut texels = Vec::with_capacity(6 * src * src);
        for f in faces {
            texels.extend(f.texels.iter().map(|p| p.map(f64::from)));
        }
        if src == m {
            return Self::from_texels(m, texels);
        }
        let n = src.div_ceil(m).clamp(1, 16);
        Self::from_texels(m, box_filter(m, n, |d| sample_bilinear(src, &texels, d)))
    }
}

/// For every texel of an `m`-sized cubemap, the solid-angle-weighted mean of
/// `n x n` samples of `f` at sub-texel directions.
pub(super) fn box_filter(m: usize, n: usize, f: impl Fn(DVec3) -> [f64; 3]) -> Vec<[f64; 3]> {
    let mut out = Vec::with_capacity(6 * m * m);
    let step = 2.0 / (m * n) as f64;
    for face in 0..6 {
        for row in 0..m {
            for col in 0..m {
                let mut sum = [0.0; 3];
                let mut wsum = 0.0;
                for b in 0..n {
                    let t = texel_edge(row, m) + (b as f64 + 0.5) * step;
                    for a in 0..n {
                        let s = texel_edge(col, m) + (a as f64 + 0.5) * step;
                        let q = face_point(face, s, t);
                        let w = q.length_squared().powf(-1.5);
                        let v = f(q.normalize());
                        for c in 0..3 {
                            sum[c] += w * v[c];
                        }
                        wsum += w;
                    }
                }
                out.push(sum.map(|x| x / wsum));
            }
        }
    }
    out
}

/// Equirect coordinates `(u, v)` in `[0, 1)` x `[0, 1]` of a unit direction.
pub fn equirect_uv(d: DVec3) -> (f64, f64) {
    let mut u = d.x.atan2(-d.z) / (2.0 * PI);
    if u < 0.0 {
        u += 1.0;
    }
    if u >= 1.0 {
        u -= 1.0;
    }
    (u, d.y.clamp(-1.0, 1.0).acos() / PI)
}

/// The unit direction of equirect coordinates `(u, v)` (inverse of [`equirect_uv`]).
pub fn equirect_direction(u: f64, v: f64) -> DVec3 {
    let (phi, theta) = (2.0 * PI * u, PI * v);
    DVec3::new(
        theta.sin() * phi.sin(),
        theta.cos(),
        -theta.sin() * phi.cos(),
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::Rng;

    #[test]
    fn face_axes_round_trip_and_solid_angles_sum_to_4pi() {
        let mut rng = Rng::new(3);
        for _ in 0..1000 {
            let d = rng.unit_vector();
            let (f, s, t) = face_of(d);
            assert!(s.abs() <= 1.0 + 1e-15 && t.abs() <= 1.0 + 1e-15);
            assert!((face_point(f, s, t).normalize() - d).length() < 1e-14);
        }
        for m in [1, 7, 64] {
            let c = Cubemap::uniform(m, [1.0; 3]);
            let total: f64 = c.solid_angle.iter().sum();
            assert!((total - 4.0 * PI).abs() < 1e-12, "m={m}: {total}");
            // The vector moments of a closed surface sum to zero, and each
            // has length at most its solid angle.
            let m_sum: DVec3 = c.moment.iter().sum();
            assert!(m_sum.length() < 1e-12);
            for (mo, om) in c.moment.iter().zip(&c.solid_angle) {
                assert!(mo.length() <= om * (1.0 + 1e-12));
            }
        }
    }

    #[test]
    fn equirect_convention_matches_mitsuba() {
        // Mitsuba 3 envmap: u = atan2(d.x, -d.z)/(2 pi), v = acos(d.y)/pi.
        let (u, v) = equirect_uv(DVec3::NEG_Z);
        assert!(u.abs() < 1e-15 && (v - 0.5).abs() < 1e-15);
        let (u, _) = equirect_uv(DVec3::X);
        assert!((u - 0.25).abs() < 1e-15);
        let (u, _) = equirect_uv(DVec3::Z);
        assert!((u - 0.5).abs() < 1e-15);
        let (_, v) = equirect_uv(DVec3::Y);
        assert!(v.abs() < 1e-15);
        let mut rng = Rng::new(5);
        for _ in 0..100 {
            let d = rng.unit_vector();
            let (u, v) = equirect_uv(d);
            assert!((equirect_direction(u, v) - d).length() < 1e-12);
        }
    }

    #[test]
    fn bilinear_is_continuous_across_seams() {
        // A smooth field sampled at texel centres, read back across a seam:
        // steps of 1e-9 over an edge may not jump.
        let m = 8;
        let c = Cubemap::uniform(m, [0.0; 3]);
        let field: Vec<[f64; 3]> = (0..6 * m * m)
            .map(|i| {
                let d = c.texel_direction(i);
                [d.x, d.y, d.z]
            })
            .collect();
        let mut rng = Rng::new(9);
        for _ in 0..200 {
            // A point on a random face edge and its neighbour across it.
            let d = rng.unit_vector();
            let (f, s, t) = face_of(d);
            let edge = face_point(f, 1.0, t.clamp(-0.999, 0.999));
            let tangent = FACE_AXES[f][1];
            let a = sample_bilinear(m, &field, edge - 1e-9 * tangent);
            let b = sample_bilinear(m, &field, edge + 1e-9 * tangent);
            for k in 0..3 {
                assert!(
                    (a[k] - b[k]).abs() < 0.05,
                    "jump at face {f} s={s} t={t}: {a:?} vs {b:?}"
                );
            }
        }
    }
}
