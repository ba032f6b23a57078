//! The closed-form cube-face integral of the DCT environment model (math.md
//! section 5): `J_ij = integral_Q cos(pi i x) cos(pi j y) l(x, y) dx dy`, with
//! `l` linear and `Q` the part of the unit square where `l >= 0` (the face
//! clipped by the surface's horizon).
//!
//! Route (math.md 5): `cos A cos B = (cos(A+B) + cos(A-B))/2` turns `J_ij`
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
//! This module is the start of the environment core; the cubemap, the DCT
//! coefficients and `E(n)` are not built yet.

use super::clip::{clip_unit_square, uv_double_area};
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
    let eit = C::cis(t);
    // (e^{it} - 1)/(it) = (e^{it} - 1) * (-i/t)
    let e0 = C(eit.0 - 1.0, eit.1).mul(C(0.0, -1.0 / t));
    let e1 = eit.mul(C(1.0, -t)).add(C(-1.0, 0.0)).scale(1.0 / (t * t));
    (e0, e1)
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
mod tests {
    use super::*;
    use crate::rng::Rng;
    use crate::shading::quadrature::integrate_unit_square;

    fn reference(i: u32, j: u32, c: [f64; 3]) -> f64 {
        let f = |x: f64, y: f64| {
            let l = c[0] + c[1] * x + c[2] * y;
            if l < 0.0 {
                0.0
            } else {
                (PI * i as f64 * x).cos() * (PI * j as f64 * y).cos() * l
            }
        };
        integrate_unit_square(&f, &[c], 1e-13, 1e-15)
    }

    fn check(i: u32, j: u32, c: [f64; 3]) {
        let got = face_integral(i, j, c[0], c[1], c[2]);
        let want = reference(i, j, c);
        // 1e-9 relative of the scale of l over the square (J can be ~0 by symmetry).
        let scale = c[0].abs() + c[1].abs() + c[2].abs();
        assert!(
            (got - want).abs() <= 1e-9 * scale,
            "i={i} j={j} c={c:?}: {got:e} vs {want:e}"
        );
    }

    #[test]
    fn face_integral_matches_quadrature_for_random_horizons() {
        // l(x,y) = n.F + n.U (2x-1) + n.V (2y-1) for random unit n: c0 = n.F - n.U - n.V.
        let mut rng = Rng::new(7);
        for _ in 0..20 {
            let n = rng.unit_vector();
            let c = [n.z - n.x - n.y, 2.0 * n.x, 2.0 * n.y];
            for i in 0..16 {
                for j in 0..16 {
                    check(i, j, c);
                }
            }
        }
    }

    #[test]
    fn face_integral_stiff_horizons() {
        let cases = [
            [1.0, 0.0, 0.0],    // normal along the face axis: unclipped
            [0.0, 2.0, 0.0],    // horizon along the edge x = 0
            [-1.0, 2.0, 0.0],   // horizon parallel to a face edge (x = 1/2)
            [-1.0, 1.0, 1.0],   // horizon through two face corners (the diagonal)
            [0.0, 1.0, -1.0],   // horizon through the corner (0, 0)
            [-0.5, 1.0, 1e-13], // nearly parallel to the wave fronts
        ];
        for c in cases {
            for i in 0..16 {
                for j in 0..16 {
                    check(i, j, c);
                }
            }
        }
    }
}
