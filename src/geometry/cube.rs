//! Cube geometry shared by the oracle and the environment code: the face
//! axes (Vulkan order and orientation), points and texel edges on faces,
//! exact texel solid angles and vector moments, the horizon-clipped Lambert
//! integral of a face polygon, and [`Cubemap`], a cube of RGB texels with
//! its exact texel geometry and its lookups. Building a cubemap from an
//! equirect or six images is `crate::env::cubemap`'s.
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
//! A point on face `f` of the unit cube is `q = F + s U + t V`,
//! `s, t in [-1, 1]`; texel `(col, row)` of an `M x M` face covers
//! `s in [-1 + 2 col/M, -1 + 2 (col+1)/M]` and likewise `t` with `row`
//! (docs/math.md section 0).

use super::clip::Poly;
use super::real::V3;
use glam::DVec3;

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

/// The index of the texel of an `m`-sized cubemap that `d` (non-zero)
/// falls in.
pub fn texel_of(m: usize, d: DVec3) -> usize {
    let (face, s, t) = face_of(d);
    let col = (((s + 1.0) * 0.5 * m as f64) as usize).min(m - 1);
    let row = (((t + 1.0) * 0.5 * m as f64) as usize).min(m - 1);
    (face * m + row) * m + col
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

    /// The radiance of the texel `d` falls in (the map as piecewise constant).
    pub fn sample_nearest(&self, d: DVec3) -> [f64; 3] {
        self.texels[texel_of(self.size, d)]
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

/// The index of texel `(ci, ri)` of face `face` of an `m`-sized cube,
/// where `ci` or `ri` may be one texel outside the face: such a tap is the
/// texel of the face its extended face-plane direction falls on.
pub fn cube_tap_index(face: usize, ci: i64, ri: i64, m: usize) -> usize {
    let mi = m as i64;
    if (0..mi).contains(&ci) && (0..mi).contains(&ri) {
        return (face * m + ri as usize) * m + ci as usize;
    }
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
}

/// The four bilinear taps of direction `d` on an `m`-sized cube (indices of
/// `(c0, r0)`, `(c0+1, r0)`, `(c0, r0+1)`, `(c0+1, r0+1)`) and the weights
/// `(fx, fy)`.
pub fn cube_bilinear_taps(d: DVec3, m: usize) -> ([usize; 4], (f64, f64)) {
    let (face, s, t) = face_of(d);
    let x = (s + 1.0) * 0.5 * m as f64 - 0.5;
    let y = (t + 1.0) * 0.5 * m as f64 - 0.5;
    let (x0, y0) = (x.floor(), y.floor());
    let (c0, r0) = (x0 as i64, y0 as i64);
    (
        [
            cube_tap_index(face, c0, r0, m),
            cube_tap_index(face, c0 + 1, r0, m),
            cube_tap_index(face, c0, r0 + 1, m),
            cube_tap_index(face, c0 + 1, r0 + 1, m),
        ],
        (x - x0, y - y0),
    )
}

/// Bilinear lookup of `field` (an `m`-sized cube of RGB values) in direction
/// `d`, across face seams.
pub fn sample_bilinear(m: usize, field: &[[f64; 3]], d: DVec3) -> [f64; 3] {
    let ([a, b, c, e], w) = cube_bilinear_taps(d, m);
    bilinear_mix(field[a], field[b], field[c], field[e], w)
}

/// The bilinear blend of the taps `a` (c0 r0), `b` (c0+1 r0), `c` (c0
/// r0+1), `e` (c0+1 r0+1) with weights `(fx, fy)`.
pub fn bilinear_mix(
    a: [f64; 3],
    b: [f64; 3],
    c: [f64; 3],
    e: [f64; 3],
    (fx, fy): (f64, f64),
) -> [f64; 3] {
    std::array::from_fn(|k| {
        (1.0 - fy) * ((1.0 - fx) * a[k] + fx * b[k]) + fy * ((1.0 - fx) * c[k] + fx * e[k])
    })
}

/// A cube of size `m` with random texels, `[0, 1) x [0, 2) x [0.5, 1.5)`
/// per channel (seeded): the unit tests' map.
#[cfg(test)]
pub fn random_test_cube(m: usize, seed: u64) -> Cubemap {
    let mut rng = crate::rng::Rng::new(seed);
    let texels = (0..6 * m * m)
        .map(|_| [rng.uniform(), 2.0 * rng.uniform(), 0.5 + rng.uniform()])
        .collect();
    Cubemap::from_texels(m, texels)
}
