//! The closed-form cube-face integral of the DCT environment model (docs/math.md
//! section 5.1): `J_ij = integral_Q cos(pi i x) cos(pi j y) l(x, y) dx dy`, with
//! `l` linear and `Q` the part of the unit square where `l >= 0` (the face
//! clipped by the surface's horizon).
//!
//! Route (docs/math.md section 5.1): `cos A cos B = (cos(A+B) + cos(A-B))/2` turns `J_ij`
//! into real parts of plane-wave integrals `integral_Q l exp(i k.x)` with
//! `k = pi (i, +-j)`; the divergence theorem turns each into a sum over the
//! edges of the convex polygon `Q`:
//!
//! ```text
//! sum_e exp(i k.a) [ (-i/|k|^2)(k.m)(l(a) E0(t) + (g.d) E1(t)) + (g.m)/|k|^2 E0(t) ],
//! d = b - a, m = (d.y, -d.x), t = k.d,
//! E0(t) = (exp(it) - 1)/(it),  E1(t) = (exp(it)(1 - it) - 1)/t^2
//! ```
//!
//! `E0`, `E1` cancel as `t -> 0` (an edge parallel to the wave fronts), so
//! for `|t| < 1` their Taylor series `sum (it)^n/(n+1)!` and
//! `sum (it)^n/(n! (n+2))` are used; `k = 0` is `area(Q) l(centroid)`.
//!
//! That route is [`face_integral`], the independent check. The sums the
//! methods evaluate, [`face_dct_sum`], take docs/math.md section 5.4's
//! cheaper route: Green's theorem with antiderivatives along one axis makes
//! the square's sides O(K) column sums of precomputed tables ([`DctFace`])
//! and leaves one O(K^2) sum, over the horizon chord, of real terms.
//!
//! On top of `J_ij`, the irradiance `E(n)` of a cubemap from its per-face DCT
//! coefficients (built by `crate::env::dct`), three ways:
//!
//! - [`env_dct_paper`]: the paper's model, `sum_f 4/d^4 sum c_ij(L_f) J_ij`
//!   with a constant distance `d` (face centre `d = 1`, or the mean
//!   `d^2 = 5/3`).
//! - [`env_dct_plain`]: docs/math.md section 5.2, the Jacobian folded into the
//!   image (`W_f = L_f/|q|^4`) and truncated: `sum_f 4 sum c_ij(W_f) J_ij`.
//! - [`env_dct`]: the folded model with the parts that need no truncation
//!   done exactly. A face wholly above the horizon contributes
//!   `n . sum_t L_t integral_texel w dw` (linear in `n`, three moments per
//!   face and channel); a face the horizon cuts contributes its mean radiance
//!   `Lbar_f` times the exact clipped-face cosine integral (Lambert's polygon
//!   formula), plus the truncated folded DCT of the residual
//!   `(L_f - Lbar_f)/|q|^4`. Its error is truncation of the residual on cut
//!   faces only: a constant environment is exact at every `K`.

use super::clip::{clip_unit_square, uv_double_area};
use crate::geometry::cube::{FACE_AXES, clipped_cosine_integral};
use glam::DVec3;
use std::f64::consts::PI;

/// A complex number as `(re, im)`.
#[derive(Clone, Copy, Debug, PartialEq)]
struct C(f64, f64);

impl C {
    fn mul(self, o: C) -> C {
        C(self.0 * o.0 - self.1 * o.1, self.0 * o.1 + self.1 * o.0)
    }
    fn add(self, o: C) -> C {
        C(self.0 + o.0, self.1 + o.1)
    }
    fn scale(self, k: f64) -> C {
        C(self.0 * k, self.1 * k)
    }
    fn cis(t: f64) -> C {
        let (s, c) = t.sin_cos();
        C(c, s)
    }
}

/// Below this `|t|` the series replace the closed forms of `E0`, `E1`: the
/// closed forms lose `log10(1/t^2)` digits, the series converge like `1/n!`.
const SERIES_BELOW: f64 = 1.0;

/// `E0(t) = (exp(it) - 1)/(it)` and `E1(t) = integral_0^1 tau exp(i t tau) dtau`.
fn e0_e1(t: f64) -> (C, C) {
    if t.abs() < SERIES_BELOW {
        // (it)^n / (n+1)!  and  (it)^n / (n! (n+2))
        let mut e0 = C(0.0, 0.0);
        let mut e1 = C(0.0, 0.0);
        let mut pow = C(1.0, 0.0); // (it)^n / n!
        for n in 0..24 {
            let nf = n as f64;
            e0 = e0.add(pow.scale(1.0 / (nf + 1.0)));
            e1 = e1.add(pow.scale(1.0 / (nf + 2.0)));
            pow = pow.mul(C(0.0, t)).scale(1.0 / (nf + 1.0));
        }
        return (e0, e1);
    }
    e0_e1_cis(t, C::cis(t))
}

/// `integral_Q l(x) exp(i k.x) dA` for the polygon `Q` (counter-clockwise
/// `(x, y)` vertices with `l` values), `l = c0 + g.x`, `k != 0`.
fn plane_wave_integral(verts: &[(f64, f64, f64)], g: (f64, f64), k: (f64, f64)) -> C {
    let k2 = k.0 * k.0 + k.1 * k.1;
    let mut sum = C(0.0, 0.0);
    for idx in 0..verts.len() {
        let a = verts[idx];
        let b = verts[(idx + 1) % verts.len()];
        let d = (b.0 - a.0, b.1 - a.1);
        let m = (d.1, -d.0);
        let t = k.0 * d.0 + k.1 * d.1;
        let (e0, e1) = e0_e1(t);
        let km = k.0 * m.0 + k.1 * m.1;
        let gd = g.0 * d.0 + g.1 * d.1;
        let gm = g.0 * m.0 + g.1 * m.1;
        let first = e0.scale(a.2).add(e1.scale(gd)).mul(C(0.0, -km / k2));
        let term = first.add(e0.scale(gm / k2));
        sum = sum.add(C::cis(k.0 * a.0 + k.1 * a.1).mul(term));
    }
    sum
}

/// `e0_e1` given `cis(t) = exp(i t)` already (from per-vertex tables).
fn e0_e1_cis(t: f64, eit: C) -> (C, C) {
    if t.abs() < SERIES_BELOW {
        return e0_e1(t);
    }
    // (e^{it} - 1)/(it) = (e^{it} - 1) * (-i/t)
    let e0 = C(eit.0 - 1.0, eit.1).mul(C(0.0, -1.0 / t));
    let e1 = eit.mul(C(1.0, -t)).add(C(-1.0, 0.0)).scale(1.0 / (t * t));
    (e0, e1)
}

/// The linear factor `l = c0 + c1 x + c2 y` of face `face` for normal `n`:
/// `l = n.F + n.U (2x - 1) + n.V (2y - 1)`.
pub fn face_linear_factor(face: usize, n: DVec3) -> [f64; 3] {
    let [f, u, v] = FACE_AXES[face];
    let (nf, nu, nv) = (n.dot(f), n.dot(u), n.dot(v));
    [nf - nu - nv, 2.0 * nu, 2.0 * nv]
}

/// `sin(x)/x` given `s = sin x` (from a recurrence): its Taylor series below
/// `|x| = 1/2`, `s/x` above. The GLSL twin stops at `x^6` (truncation below
/// `x^8/9! < 1.1e-8`, under f32 rounding); here the series runs to `x^16`
/// (truncation below `1e-22`).
pub fn sinc_from(s: f64, x: f64) -> f64 {
    if x.abs() < 0.5 {
        let x2 = x * x;
        let mut term = 1.0;
        let mut sum = 1.0;
        for n in 1..=8 {
            term *= -x2 / ((2 * n) as f64 * (2 * n + 1) as f64);
            sum += term;
        }
        sum
    } else {
        s / x
    }
}

/// One face's DCT coefficients rearranged for the side-factorised edge sum
/// of docs/math.md section 5.4: prescaled coefficients `w` and the sums
/// that make the square's sides O(K).
#[derive(Clone, Debug)]
pub struct DctFace {
    pub k: usize,
    /// Index `j k + i`: `c_00` at 0, `c_ij/(pi i)^2` for `i >= 1`,
    /// `c_0j/(pi j)^2` for `i = 0, j >= 1`.
    pub w: Vec<[f64; 3]>,
    /// `U0_j = sum_(i>=1) c_ij/(pi i)^2`: the side `x = 0`.
    pub u0: Vec<[f64; 3]>,
    /// `U1_j = sum_(i>=1) (-1)^i c_ij/(pi i)^2`: the side `x = 1`.
    pub u1: Vec<[f64; 3]>,
    /// `T0 = sum_(j>=1) c_0j/(pi j)^2`: the side `y = 0`.
    pub t0: [f64; 3],
    /// `T1 = sum_(j>=1) (-1)^j c_0j/(pi j)^2`: the side `y = 1`.
    pub t1: [f64; 3],
}

impl DctFace {
    /// The tables of the first `k x k` of `coeffs` (index `j m + i`, `m x m`,
    /// `k <= m`).
    pub fn new(coeffs: &[[f64; 3]], m: usize, k: usize) -> DctFace {
        let mut face = DctFace {
            k,
            w: vec![[0.0; 3]; k * k],
            u0: vec![[0.0; 3]; k],
            u1: vec![[0.0; 3]; k],
            t0: [0.0; 3],
            t1: [0.0; 3],
        };
        for j in 0..k {
            for i in 0..k {
                let c = coeffs[j * m + i];
                let s = match (i, j) {
                    (0, 0) => 1.0,
                    (0, j) => 1.0 / (PI * j as f64).powi(2),
                    (i, _) => 1.0 / (PI * i as f64).powi(2),
                };
                let w = c.map(|v| v * s);
                face.w[j * k + i] = w;
                for ch in 0..3 {
                    if i >= 1 {
                        face.u0[j][ch] += w[ch];
                        face.u1[j][ch] += if i % 2 == 0 { w[ch] } else { -w[ch] };
                    } else if j >= 1 {
                        face.t0[ch] += w[ch];
                        face.t1[ch] += if j % 2 == 0 { w[ch] } else { -w[ch] };
                    }
                }
            }
        }
        face
    }

    /// The GLSL layout (`shaders/inc/env_dct.glsl`): `w` (`k^2`), `U0`,
    /// `U1` (`k` each), `T0`, `T1`.
    pub fn gpu_block(&self) -> Vec<[f32; 4]> {
        let v = |c: &[f64; 3]| [c[0] as f32, c[1] as f32, c[2] as f32, 0.0];
        let mut out: Vec<[f32; 4]> = self.w.iter().map(v).collect();
        out.extend(self.u0.iter().map(v));
        out.extend(self.u1.iter().map(v));
        out.push(v(&self.t0));
        out.push(v(&self.t1));
        out
    }
}

/// The six faces' [`DctFace`] tables of one coefficient set.
#[derive(Clone, Debug)]
pub struct DctTables {
    pub k: usize,
    pub faces: Vec<DctFace>,
}

impl DctTables {
    /// `env-dct-auto`'s tables: face `f` truncated to `ks[f] x ks[f]`
    /// (each `<= c.k`).
    pub fn per_face(c: &FaceCoefficients, ks: [usize; 6]) -> DctTables {
        DctTables {
            k: ks.iter().copied().max().unwrap_or(0),
            faces: (0..6)
                .map(|f| DctFace::new(c.face(f), c.k, ks[f].min(c.k)))
                .collect(),
        }
    }

    /// The GLSL layout of `env-dct-auto` (`shaders/inc/env_dct.glsl`): 6
    /// face headers `(offset, K_f, 0, 0)`, then `exact`'s 6 means and 18
    /// moments, then each face's [`DctFace::gpu_block`] at its offset.
    pub fn gpu_data_per_face(&self, exact: &FaceExactParts) -> Vec<[f32; 4]> {
        let v = |c: &[f64; 3]| [c[0] as f32, c[1] as f32, c[2] as f32, 0.0];
        let mut out: Vec<[f32; 4]> = Vec::new();
        let mut at = 6 + 6 + 18;
        for face in &self.faces {
            out.push([at as f32, face.k as f32, 0.0, 0.0]);
            at += face.k * face.k + 2 * face.k + 2;
        }
        out.extend(exact.mean.iter().map(v));
        for f in 0..6 {
            for ch in 0..3 {
                let m = exact.moment[f][ch];
                out.push([m.x as f32, m.y as f32, m.z as f32, 0.0]);
            }
        }
        for face in &self.faces {
            out.extend(face.gpu_block());
        }
        out
    }

    pub fn new(c: &FaceCoefficients) -> DctTables {
        DctTables {
            k: c.k,
            faces: (0..6).map(|f| DctFace::new(c.face(f), c.k, c.k)).collect(),
        }
    }

    /// The GLSL layout of all six faces, face after face.
    pub fn gpu_data(&self) -> Vec<[f32; 4]> {
        self.faces.iter().flat_map(|f| f.gpu_block()).collect()
    }
}

/// `sum_j tab_j integral_ya^yb cos(pi j y) dy`: a side of the square, where
/// the other coordinate is 0 or 1 and the double sum is the column sums
/// `tab` times a 1-D sum. A whole side is `+-tab_0` (the integral of
/// `cos(pi j y)` over `[0, 1]` is `[j = 0]`).
pub fn dct_side(ya: f64, yb: f64, tab: &[[f64; 3]]) -> [f64; 3] {
    let dy = yb - ya;
    if dy.abs() == 1.0 {
        return tab[0].map(|v| v * dy);
    }
    let ym = 0.5 * (ya + yb);
    let (cm, ch) = (C::cis(PI * ym), C::cis(0.5 * PI * dy));
    let (mut cj, mut hj) = (C(1.0, 0.0), C(1.0, 0.0));
    let mut s = [0.0; 3];
    for (j, t) in tab.iter().enumerate() {
        let f = cj.0 * sinc_from(hj.1, 0.5 * PI * j as f64 * dy);
        for ch in 0..3 {
            s[ch] += t[ch] * f;
        }
        cj = cj.mul(cm);
        hj = hj.mul(ch);
    }
    s.map(|v| v * dy)
}

/// The horizon chord `a -> b` (where `l = 0`) of a cut face: the only edge
/// that needs the double sum. With `d = b - a` and midpoint `(xm, ym)`:
/// `g0 d.y sum_(i>=1, j) w_ij (1/2) sum_(+-) cos(pi(i xm +- j ym)) S(pi(i d.x +- j d.y)/2)
///  - g1 d.x sum_(j>=1) w_0j cos(pi j ym) S(pi j d.y/2)`, `S(x) = sin(x)/x`.
pub fn dct_chord(a: (f64, f64), b: (f64, f64), g0: f64, g1: f64, face: &DctFace) -> [f64; 3] {
    let k = face.k;
    let d = (b.0 - a.0, b.1 - a.1);
    let mid = (0.5 * (a.0 + b.0), 0.5 * (a.1 + b.1));
    let (cmx, cmy) = (C::cis(PI * mid.0), C::cis(PI * mid.1));
    let (chx, chy) = (C::cis(0.5 * PI * d.0), C::cis(0.5 * PI * d.1));
    let mut col = [0.0; 3];
    let mut rest = [0.0; 3];
    let (mut ymj, mut yhj) = (C(1.0, 0.0), C(1.0, 0.0));
    for j in 0..k {
        let yb = 0.5 * PI * j as f64 * d.1;
        if j > 0 {
            let f = ymj.0 * sinc_from(yhj.1, yb);
            for ch in 0..3 {
                col[ch] += face.w[j * k][ch] * f;
            }
        }
        let (mut xmi, mut xhi) = (cmx, chx);
        for i in 1..k {
            let xa = 0.5 * PI * i as f64 * d.0;
            let p = xmi.0 * ymj.0;
            let q = xmi.1 * ymj.1;
            let sp = xhi.1 * yhj.0 + xhi.0 * yhj.1;
            let sm = xhi.1 * yhj.0 - xhi.0 * yhj.1;
            let t = 0.5 * ((p - q) * sinc_from(sp, xa + yb) + (p + q) * sinc_from(sm, xa - yb));
            for ch in 0..3 {
                rest[ch] += face.w[j * k + i][ch] * t;
            }
            xmi = xmi.mul(cmx);
            xhi = xhi.mul(chx);
        }
        ymj = ymj.mul(cmy);
        yhj = yhj.mul(chy);
    }
    std::array::from_fn(|ch| g0 * d.1 * rest[ch] - g1 * d.0 * col[ch])
}

/// `sum_(i,j<K) c_ij J_ij` for one face (docs/math.md sections 5.1 and
/// 5.4), `J_ij` the integral over the horizon-clipped unit square of
/// `cos(pi i x) cos(pi j y) l(x, y)`. Green's theorem with antiderivatives
/// in `x` (for `i >= 1`) and in `y` (for `i = 0`) leaves: the sides `x = 0`,
/// `x = 1` as O(K) column sums, the sides `y = 0`, `y = 1` as two
/// constants, the horizon chord as the one double sum, and `c_00` times the
/// integral of `l` (fan triangles).
pub fn face_dct_sum(l: [f64; 3], face: &DctFace) -> [f64; 3] {
    let mut out = [0.0; 3];
    // l is linear: its extremes over the square are at the corners.
    let lo = l[0] + l[1].min(0.0) + l[2].min(0.0);
    let hi = l[0] + l[1].max(0.0) + l[2].max(0.0);
    if hi <= 0.0 || face.k == 0 {
        return out;
    }
    if lo >= 0.0 {
        // Unclipped: whole sides only (dct_side of a whole side is +-tab_0),
        // and the integral of l is l(1/2, 1/2).
        let lc = l[0] + 0.5 * (l[1] + l[2]);
        return std::array::from_fn(|ch| {
            face.w[0][ch] * lc
                + l[1] * (face.u1[0][ch] - face.u0[0][ch])
                + l[2] * (face.t1[ch] - face.t0[ch])
        });
    }
    let poly = clip_unit_square([l]);
    if poly.is_empty() {
        return out;
    }
    let (g0, g1) = (l[1], l[2]);
    let j00: f64 = poly
        .fan()
        .map(|t| uv_double_area(&t) / 6.0 * (t[0].vals[0] + t[1].vals[0] + t[2].vals[0]))
        .sum();
    let verts = poly.verts();
    let add = |out: &mut [f64; 3], v: [f64; 3], s: f64| {
        for ch in 0..3 {
            out[ch] += s * v[ch];
        }
    };
    for e in 0..verts.len() {
        let (a, b) = (verts[e], verts[(e + 1) % verts.len()]);
        if a.u == 0.0 && b.u == 0.0 {
            add(&mut out, dct_side(a.v, b.v, &face.u0), g0);
        } else if a.u == 1.0 && b.u == 1.0 {
            add(&mut out, dct_side(a.v, b.v, &face.u1), g0);
        } else if a.v == 0.0 && b.v == 0.0 {
            add(&mut out, face.t0, -g1 * (b.u - a.u));
        } else if a.v == 1.0 && b.v == 1.0 {
            add(&mut out, face.t1, -g1 * (b.u - a.u));
        } else {
            add(
                &mut out,
                dct_chord((a.u, a.v), (b.u, b.v), g0, g1, face),
                1.0,
            );
        }
    }
    add(&mut out, face.w[0], j00);
    out
}

/// Per-face DCT coefficients of one image, truncated to `k x k`: index
/// `(face k + j) k + i`, `i` along the face's `x` (columns), `j` along `y`.
#[derive(Clone, Debug)]
pub struct FaceCoefficients {
    pub k: usize,
    pub c: Vec<[f64; 3]>,
}

impl FaceCoefficients {
    pub fn face(&self, face: usize) -> &[[f64; 3]] {
        let kk = self.k * self.k;
        &self.c[face * kk..(face + 1) * kk]
    }
}

/// What [`env_dct`] needs besides the residual's coefficients.
#[derive(Clone, Debug)]
pub struct FaceExactParts {
    /// Solid-angle-weighted mean radiance per face.
    pub mean: [[f64; 3]; 6],
    /// `sum_t L_t integral_texel w dw` per face and channel.
    pub moment: [[DVec3; 3]; 6],
}

/// The paper's DCT model: `sum_f 4/d^4 sum_(i,j<K) c_ij(L_f) J_ij`, with
/// `d^2` the squared distance the model assumes (1: face centre, 5/3: mean).
pub fn env_dct_paper(n: DVec3, radiance: &DctTables, d_sq: f64) -> [f64; 3] {
    let mut e = [0.0; 3];
    for face in 0..6 {
        let s = face_dct_sum(face_linear_factor(face, n), &radiance.faces[face]);
        for ch in 0..3 {
            e[ch] += 4.0 / (d_sq * d_sq) * s[ch];
        }
    }
    e
}

/// Folded DCT on every face, truncated (docs/math.md section 5.2):
/// `sum_f 4 sum c_ij(L_f/|q|^4) J_ij`.
pub fn env_dct_plain(n: DVec3, folded: &DctTables) -> [f64; 3] {
    let mut e = [0.0; 3];
    for face in 0..6 {
        let s = face_dct_sum(face_linear_factor(face, n), &folded.faces[face]);
        for ch in 0..3 {
            e[ch] += 4.0 * s[ch];
        }
    }
    e
}

/// Face `face`'s part of [`env_dct`] at `n` that needs no truncation, and
/// whether the horizon cuts the face (then the truncated residual adds
/// `4 face_dct_sum`): nothing below the horizon, `n . moment` wholly above
/// it, `Lbar_f` times the exact clipped-face cosine integral when cut.
pub fn face_exact_part(n: DVec3, face: usize, exact: &FaceExactParts) -> ([f64; 3], bool) {
    let [f, u, v] = FACE_AXES[face];
    let corners = [f - u - v, f + u - v, f + u + v, f - u + v];
    match corners.iter().filter(|q| n.dot(**q) > 0.0).count() {
        0 => ([0.0; 3], false),
        4 => (
            std::array::from_fn(|ch| n.dot(exact.moment[face][ch])),
            false,
        ),
        _ => {
            let omega = clipped_cosine_integral(&corners, n);
            (exact.mean[face].map(|m| m * omega), true)
        }
    }
}

/// Folded DCT with the untruncated parts exact (see the module docs):
/// `residual` holds the coefficients of `(L_f - Lbar_f)/|q|^4`.
pub fn env_dct(n: DVec3, residual: &DctTables, exact: &FaceExactParts) -> [f64; 3] {
    let mut e = [0.0; 3];
    for face in 0..6 {
        let (part, cut) = face_exact_part(n, face, exact);
        let s = if cut {
            face_dct_sum(face_linear_factor(face, n), &residual.faces[face])
        } else {
            [0.0; 3]
        };
        for ch in 0..3 {
            e[ch] += part[ch] + 4.0 * s[ch];
        }
    }
    e
}

/// `J_ij` for the face-local linear factor `l(x, y) = c0 + c1 x + c2 y` on
/// the unit square, clipped to `l >= 0`.
pub fn face_integral(i: u32, j: u32, c0: f64, c1: f64, c2: f64) -> f64 {
    let poly = clip_unit_square([[c0, c1, c2]]);
    if poly.is_empty() {
        return 0.0;
    }
    if i == 0 && j == 0 {
        // k = 0: integral of l = sum over fan triangles of area * vertex mean.
        return poly
            .fan()
            .map(|t| uv_double_area(&t) / 6.0 * (t[0].vals[0] + t[1].vals[0] + t[2].vals[0]))
            .sum();
    }
    let verts: Vec<(f64, f64, f64)> = poly.verts().iter().map(|q| (q.u, q.v, q.vals[0])).collect();
    let (ki, kj) = (PI * i as f64, PI * j as f64);
    let plus = plane_wave_integral(&verts, (c1, c2), (ki, kj));
    let minus = plane_wave_integral(&verts, (c1, c2), (ki, -kj));
    0.5 * (plus.0 + minus.0)
}

#[cfg(test)]
mod tests;
