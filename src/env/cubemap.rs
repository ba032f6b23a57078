//! Cubemaps: face axes, resampling from an equirect (or from six faces),
//! exact per-texel solid angles and vector moments, lookups.
//!
//! # Face axes
//!
//! Faces are stored in the Vulkan/OpenGL order `+X, -X, +Y, -Y, +Z, -Z` with
//! that API's orientation, so the same texels can be uploaded as a GPU cube
//! image unchanged. A point on face `f` of the unit cube is
//! `q = F + s U + t V`, `s, t in [-1, 1]`; texel `(col, row)` of an `M x M`
//! face covers `s in [-1 + 2 col/M, -1 + 2 (col+1)/M]` and likewise `t` with
//! `row`. Face-local DCT coordinates are `x = (s+1)/2`, `y = (t+1)/2`.
//!
//! | face | F  | U (col +) | V (row +) |
//! |------|----|-----------|-----------|
//! | 0    | +X | -Z        | -Y        |
//! | 1    | -X | +Z        | -Y        |
//! | 2    | +Y | +X        | +Z        |
//! | 3    | -Y | +X        | -Z        |
//! | 4    | +Z | +X        | -Y        |
//! | 5    | -Z | -X        | -Y        |
//!
//! # Equirect convention
//!
//! Mitsuba 3's `envmap`: direction `d` (unit, +Y up) reads the equirect at
//! `u = atan2(d.x, -d.z) / (2 pi)` wrapped to `[0, 1)` (columns, left to
//! right) and `v = acos(d.y) / pi` (rows, top = `+Y`).
//!
//! # Resampling
//!
//! Each cube texel is the solid-angle-weighted mean of `n x n` bilinear
//! samples of the source (a box filter over the texel's footprint; `n` is
//! chosen so the samples are no sparser than the source's texels). Bilinear
//! equirect samples wrap in `u` and clamp in `v`; cube-source samples cross
//! face seams (see [`sample_bilinear`]).

use super::load::HdrImage;
use crate::shading::clip::Poly;
use crate::shading::real::V3;
use glam::DVec3;
use std::f64::consts::PI;

/// `(F, U, V)` per face, see the module docs.
pub const FACE_AXES: [[DVec3; 3]; 6] = [
    [DVec3::X, DVec3::NEG_Z, DVec3::NEG_Y],
    [DVec3::NEG_X, DVec3::Z, DVec3::NEG_Y],
    [DVec3::Y, DVec3::X, DVec3::Z],
    [DVec3::NEG_Y, DVec3::X, DVec3::NEG_Z],
    [DVec3::Z, DVec3::X, DVec3::NEG_Y],
    [DVec3::NEG_Z, DVec3::NEG_X, DVec3::NEG_Y],
];

/// The point `F + s U + t V` on the unit cube.
pub fn face_point(face: usize, s: f64, t: f64) -> DVec3 {
    let [f, u, v] = FACE_AXES[face];
    f + s * u + t * v
}

/// The face a direction falls on and its face-plane coordinates `(s, t)`.
/// Ties go to the lower face index. `d` must be non-zero.
pub fn face_of(d: DVec3) -> (usize, f64, f64) {
    let a = d.abs();
    let face = if a.x >= a.y && a.x >= a.z {
        if d.x >= 0.0 { 0 } else { 1 }
    } else if a.y >= a.z {
        if d.y >= 0.0 { 2 } else { 3 }
    } else if d.z >= 0.0 {
        4
    } else {
        5
    };
    let [f, u, v] = FACE_AXES[face];
    let ma = d.dot(f);
    (face, d.dot(u) / ma, d.dot(v) / ma)
}

/// Solid angle of the face-plane rectangle `[s0, s1] x [t0, t1]` (exact:
/// `integral ds dt / |q|^3` by its antiderivative `atan2(s t, |q|)`).
pub fn rect_solid_angle(s0: f64, s1: f64, t0: f64, t1: f64) -> f64 {
    let a = |s: f64, t: f64| (s * t).atan2((s * s + t * t + 1.0).sqrt());
    a(s1, t1) - a(s0, t1) - a(s1, t0) + a(s0, t0)
}

/// `integral_P w dw` over the spherical polygon whose vertices are the
/// directions of `verts` (any non-zero length; edges are great arcs):
/// Lambert's formula `1/2 sum_e theta_e unit(a x b)`, oriented so the result
/// points toward the polygon. Polygons smaller than a hemisphere only.
pub fn lambert_vector(verts: &[DVec3]) -> DVec3 {
    let mut sum = DVec3::ZERO;
    let mut centre = DVec3::ZERO;
    for (i, &a) in verts.iter().enumerate() {
        let b = verts[(i + 1) % verts.len()];
        let c = a.cross(b);
        let len = c.length();
        centre += a.normalize();
        if len > 0.0 {
            sum += c * (len.atan2(a.dot(b)) / len);
        }
    }
    let v = 0.5 * sum;
    if v.dot(centre) < 0.0 { -v } else { v }
}

/// `integral max(0, n.w) dw` over the face-plane polygon `verts` (on the
/// cube's surface), clipped to the hemisphere of `n`: the exact
/// horizon-clipped Lambert integral.
pub fn clipped_cosine_integral(verts: &[DVec3], n: DVec3) -> f64 {
    let poly: Poly<V3<f64>> =
        Poly::from_slice(&verts.iter().map(|&v| V3::from_d(v)).collect::<Vec<_>>());
    let clipped = poly.clip(|q| q.to_d().dot(n), |q| q);
    if clipped.len() < 3 {
        return 0.0;
    }
    let pts: Vec<DVec3> = clipped.verts().iter().map(|q| q.to_d()).collect();
    n.dot(lambert_vector(&pts)).max(0.0)
}

/// A cubemap of linear RGB radiance with its exact texel geometry.
#[derive(Clone, Debug)]
pub struct Cubemap {
    /// Texels per face side `M`.
    pub size: usize,
    /// `6 M M` texels, index `face M^2 + row M + col`.
    pub texels: Vec<[f64; 3]>,
    /// Exact solid angle of each texel (sums to 4 pi).
    pub solid_angle: Vec<f64>,
    /// Exact `integral_texel w dw` of each texel.
    pub moment: Vec<DVec3>,
}

/// Face-plane coordinate of texel edge `i` of `m`.
pub fn texel_edge(i: usize, m: usize) -> f64 {
    -1.0 + 2.0 * i as f64 / m as f64
}

impl Cubemap {
    /// A cubemap of size `m` whose texels are given (length `6 m m`);
    /// computes the exact solid angles and moments.
    pub fn from_texels(m: usize, texels: Vec<[f64; 3]>) -> Self {
        assert_eq!(texels.len(), 6 * m * m, "texel count");
        let mut solid_angle = Vec::with_capacity(6 * m * m);
        let mut moment = Vec::with_capacity(6 * m * m);
        for face in 0..6 {
            for row in 0..m {
                let (t0, t1) = (texel_edge(row, m), texel_edge(row + 1, m));
                for col in 0..m {
                    let (s0, s1) = (texel_edge(col, m), texel_edge(col + 1, m));
                    solid_angle.push(rect_solid_angle(s0, s1, t0, t1));
                    moment.push(lambert_vector(&[
                        face_point(face, s0, t0),
                        face_point(face, s1, t0),
                        face_point(face, s1, t1),
                        face_point(face, s0, t1),
                    ]));
                }
            }
        }
        Cubemap {
            size: m,
            texels,
            solid_angle,
            moment,
        }
    }

    /// A constant cubemap (for tests: a white furnace).
    pub fn uniform(m: usize, rgb: [f64; 3]) -> Self {
        Self::from_texels(m, vec![rgb; 6 * m * m])
    }

    /// The texel index of `(face, col, row)`.
    pub fn index(&self, face: usize, col: usize, row: usize) -> usize {
        (face * self.size + row) * self.size + col
    }

    /// The corners of texel `(face, col, row)` on the cube, in order.
    pub fn texel_corners(&self, face: usize, col: usize, row: usize) -> [DVec3; 4] {
        let m = self.size;
        let (s0, s1) = (texel_edge(col, m), texel_edge(col + 1, m));
        let (t0, t1) = (texel_edge(row, m), texel_edge(row + 1, m));
        [
            face_point(face, s0, t0),
            face_point(face, s1, t0),
            face_point(face, s1, t1),
            face_point(face, s0, t1),
        ]
    }

    /// Unit direction through the centre of texel `i`.
    pub fn texel_direction(&self, i: usize) -> DVec3 {
        let m = self.size;
        let (face, rest) = (i / (m * m), i % (m * m));
        let (row, col) = (rest / m, rest % m);
        let h = 1.0 / m as f64;
        face_point(face, texel_edge(col, m) + h, texel_edge(row, m) + h).normalize()
    }

    /// Resamples an equirect (Mitsuba convention) to faces of `m` texels.
    pub fn from_equirect(img: &HdrImage, m: usize) -> Self {
        let n = img.width.div_ceil(4 * m).clamp(1, 16);
        Self::from_texels(m, box_filter(m, n, |d| sample_equirect(img, d)))
    }

    /// Resamples six square faces (order and orientation as in the module
    /// docs, all of one size) to faces of `m` texels.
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

    /// The radiance of the texel `d` falls in (the map as piecewise constant).
    pub fn sample_nearest(&self, d: DVec3) -> [f64; 3] {
        let (face, s, t) = face_of(d);
        let m = self.size;
        let col = (((s + 1.0) * 0.5 * m as f64) as usize).min(m - 1);
        let row = (((t + 1.0) * 0.5 * m as f64) as usize).min(m - 1);
        self.texels[self.index(face, col, row)]
    }

    /// Solid-angle-weighted mean radiance of one face.
    pub fn face_mean(&self, face: usize) -> [f64; 3] {
        let m2 = self.size * self.size;
        let mut sum = [0.0; 3];
        let mut w = 0.0;
        for i in face * m2..(face + 1) * m2 {
            for c in 0..3 {
                sum[c] += self.texels[i][c] * self.solid_angle[i];
            }
            w += self.solid_angle[i];
        }
        sum.map(|x| x / w)
    }
}

/// For every texel of an `m`-sized cubemap, the solid-angle-weighted mean of
/// `n x n` samples of `f` at sub-texel directions.
fn box_filter(m: usize, n: usize, f: impl Fn(DVec3) -> [f64; 3]) -> Vec<[f64; 3]> {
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

/// Bilinear equirect lookup: wraps in `u`, clamps in `v`.
pub fn sample_equirect(img: &HdrImage, d: DVec3) -> [f64; 3] {
    let (u, v) = equirect_uv(d);
    let x = u * img.width as f64 - 0.5;
    let y = (v * img.height as f64 - 0.5).clamp(0.0, (img.height - 1) as f64);
    let (x0, y0) = (x.floor(), y.floor());
    let (fx, fy) = (x - x0, y - y0);
    let w = img.width as i64;
    let xa = (x0 as i64).rem_euclid(w) as usize;
    let xb = (x0 as i64 + 1).rem_euclid(w) as usize;
    let ya = y0 as usize;
    let yb = (ya + 1).min(img.height - 1);
    let mut out = [0.0; 3];
    for c in 0..3 {
        let p = |x: usize, y: usize| f64::from(img.at(x, y)[c]);
        out[c] = (1.0 - fy) * ((1.0 - fx) * p(xa, ya) + fx * p(xb, ya))
            + fy * ((1.0 - fx) * p(xa, yb) + fx * p(xb, yb));
    }
    out
}

/// Bilinear lookup in a cube field of `m x m` values per face (indexed like
/// [`Cubemap::texels`]) that crosses face seams: a tap that falls outside
/// the face is replaced by the texel of the neighbouring face that contains
/// the tap's (extended face-plane) direction, so the filter is continuous
/// across edges and corners.
pub fn sample_bilinear(m: usize, field: &[[f64; 3]], d: DVec3) -> [f64; 3] {
    let (face, s, t) = face_of(d);
    let x = (s + 1.0) * 0.5 * m as f64 - 0.5;
    let y = (t + 1.0) * 0.5 * m as f64 - 0.5;
    let (x0, y0) = (x.floor(), y.floor());
    let (fx, fy) = (x - x0, y - y0);
    let tap = |ci: i64, ri: i64| -> [f64; 3] {
        let mi = m as i64;
        let index = if (0..mi).contains(&ci) && (0..mi).contains(&ri) {
            (face * m + ri as usize) * m + ci as usize
        } else {
            let h = 1.0 / m as f64;
            let q = face_point(
                face,
                -1.0 + 2.0 * ci as f64 * h + h,
                -1.0 + 2.0 * ri as f64 * h + h,
            );
            let (f2, s2, t2) = face_of(q);
            let c2 = (((s2 + 1.0) * 0.5 * m as f64) as i64).clamp(0, mi - 1) as usize;
            let r2 = (((t2 + 1.0) * 0.5 * m as f64) as i64).clamp(0, mi - 1) as usize;
            (f2 * m + r2) * m + c2
        };
        field[index]
    };
    let (c0, r0) = (x0 as i64, y0 as i64);
    let (a, b, c, e) = (
        tap(c0, r0),
        tap(c0 + 1, r0),
        tap(c0, r0 + 1),
        tap(c0 + 1, r0 + 1),
    );
    let mut out = [0.0; 3];
    for k in 0..3 {
        out[k] =
            (1.0 - fy) * ((1.0 - fx) * a[k] + fx * b[k]) + fy * ((1.0 - fx) * c[k] + fx * e[k]);
    }
    out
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
