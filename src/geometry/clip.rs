//! Convex polygon clipping against half-spaces `f(x) >= 0` (Sutherland-Hodgman),
//! one general clip that replaces the paper's 16-case Table I.
//!
//! A convex polygon clipped by `k` half-planes gains at most `k` vertices; the
//! largest case here is a quadrilateral clipped twice (6 vertices), so a fixed
//! capacity of 8 never overflows and nothing allocates.
//!
//! Stiff spot (docs/math.md section 1): the crossing parameter `t = fa/(fa - fb)`
//! is only formed when `fa` and `fb` have strictly opposite signs, so the
//! denominator is never zero and `t` lies in `(0, 1)`; a vertex exactly on
//! the boundary (`f = 0`) is kept once and creates no new vertex, so no
//! zero-length edges appear.

use super::real::{Real, V3};

/// Maximum vertex count of a clipped polygon.
pub const MAX_VERTS: usize = 8;

/// A vertex that can be interpolated along an edge.
pub trait Lerp: Copy {
    type R: Real;
    fn lerp(self, o: Self, t: Self::R) -> Self;
}

impl<T: Real> Lerp for V3<T> {
    type R = T;
    #[inline]
    fn lerp(self, o: Self, t: T) -> Self {
        self + (o - self) * t
    }
}

/// A point of the light's unit square `(u, v)` carrying the values of linear
/// functions `vals` (e.g. `n.(q - p)` and `R.(q - p)`); interpolation is exact.
#[derive(Clone, Copy, Debug)]
pub struct UvPoint<T, const K: usize> {
    pub u: T,
    pub v: T,
    pub vals: [T; K],
}

impl<T: Real, const K: usize> Lerp for UvPoint<T, K> {
    type R = T;
    #[inline]
    fn lerp(self, o: Self, t: T) -> Self {
        let mut vals = self.vals;
        for (a, b) in vals.iter_mut().zip(o.vals) {
            *a = *a + (b - *a) * t;
        }
        UvPoint {
            u: self.u + (o.u - self.u) * t,
            v: self.v + (o.v - self.v) * t,
            vals,
        }
    }
}

/// A convex polygon of at most [`MAX_VERTS`] vertices.
#[derive(Clone, Copy, Debug)]
pub struct Poly<P> {
    verts: [P; MAX_VERTS],
    len: usize,
}

impl<P: Lerp> Poly<P> {
    pub fn from_slice(v: &[P]) -> Self {
        assert!(!v.is_empty() && v.len() <= MAX_VERTS);
        let mut verts = [v[0]; MAX_VERTS];
        verts[..v.len()].copy_from_slice(v);
        Poly {
            verts,
            len: v.len(),
        }
    }
    pub fn len(&self) -> usize {
        self.len
    }
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }
    pub fn verts(&self) -> &[P] {
        &self.verts[..self.len]
    }

    /// Keeps the part where `f >= 0`. `f` must be affine along edges (it is
    /// evaluated at the vertices only), and `on_boundary` pins the value of a
    /// new vertex that lies on the boundary (e.g. sets its `f` value to exactly 0).
    pub fn clip(&self, f: impl Fn(&P) -> P::R, on_boundary: impl Fn(P) -> P) -> Self {
        let zero = <P::R as num_traits::Zero>::zero();
        let mut out = Poly {
            verts: self.verts,
            len: 0,
        };
        if self.len == 0 {
            return out;
        }
        let vals: [P::R; MAX_VERTS] = std::array::from_fn(|i| {
            if i < self.len {
                f(&self.verts[i])
            } else {
                zero
            }
        });
        for i in 0..self.len {
            let j = (i + 1) % self.len;
            let (a, b) = (self.verts[i], self.verts[j]);
            let (fa, fb) = (vals[i], vals[j]);
            if fa >= zero {
                out.verts[out.len] = a;
                out.len += 1;
            }
            if (fa > zero && fb < zero) || (fa < zero && fb > zero) {
                let t = fa / (fa - fb);
                out.verts[out.len] = on_boundary(a.lerp(b, t));
                out.len += 1;
            }
        }
        if out.len < 3 {
            out.len = 0;
        }
        out
    }

    /// Fan triangles `(v0, vi, vi+1)`.
    pub fn fan(&self) -> impl Iterator<Item = [P; 3]> + '_ {
        (1..self.len.saturating_sub(1))
            .map(move |i| [self.verts[0], self.verts[i], self.verts[i + 1]])
    }
}

/// The unit square `(0,0), (1,0), (1,1), (0,1)` with linear functions
/// `z_k(u, v) = c[k][0] + c[k][1] u + c[k][2] v` attached, clipped to `z_k >= 0`
/// for every `k`.
pub fn clip_unit_square<T: Real, const K: usize>(c: [[T; 3]; K]) -> Poly<UvPoint<T, K>> {
    let (o, l) = (T::zero(), T::one());
    let pt = |u: T, v: T| UvPoint {
        u,
        v,
        vals: c.map(|ck| {
            // Exact corner values: z0, z0+z1, z0+z1+z2, z0+z2.
            let mut z = ck[0];
            if u == l {
                z += ck[1];
            }
            if v == l {
                z += ck[2];
            }
            z
        }),
    };
    let mut poly = Poly::from_slice(&[pt(o, o), pt(l, o), pt(l, l), pt(o, l)]);
    for k in 0..K {
        poly = poly.clip(
            |q| q.vals[k],
            |mut q| {
                q.vals[k] = o;
                q
            },
        );
    }
    poly
}

/// Twice the signed area of the `(u, v)` triangle.
#[inline]
pub fn uv_double_area<T: Real, const K: usize>(t: &[UvPoint<T, K>; 3]) -> T {
    (t[1].u - t[0].u) * (t[2].v - t[0].v) - (t[2].u - t[0].u) * (t[1].v - t[0].v)
}

/// The light's corners relative to `p`, clipped to each plane `m.x >= 0` through `p`.
pub fn clip_relative<T: Real>(corners: &[V3<T>], p: V3<T>, planes: &[V3<T>]) -> Poly<V3<T>> {
    let rel: [V3<T>; 4] = std::array::from_fn(|i| corners[i % corners.len()] - p);
    let mut poly = Poly::from_slice(&rel[..corners.len()]);
    for &m in planes {
        poly = poly.clip(|x| m.dot(*x), |x| x);
    }
    poly
}

#[cfg(test)]
mod tests {
    use super::*;

    fn area(p: &Poly<UvPoint<f64, 1>>) -> f64 {
        p.fan().map(|t| uv_double_area(&t) * 0.5).sum()
    }

    #[test]
    fn square_clip_areas_match_geometry() {
        // Half-plane u + v >= 1: area 1/2 (z = -1 + u + v).
        assert!((area(&clip_unit_square([[-1.0, 1.0, 1.0]])) - 0.5).abs() < 1e-15);
        // u >= 0.25: area 0.75.
        assert!((area(&clip_unit_square([[-0.25, 1.0, 0.0]])) - 0.75).abs() < 1e-15);
        // Everything inside, everything outside.
        assert!((area(&clip_unit_square([[1.0, 1.0, 1.0]])) - 1.0).abs() < 1e-15);
        assert!(clip_unit_square([[-1.0, 0.5, 0.4]]).is_empty());
        // Boundary through a corner only: z = -u - v is zero at (0,0), else negative.
        assert!(clip_unit_square([[0.0, -1.0, -1.0]]).is_empty());
        // Edge exactly on the boundary (z = u): the whole square, no duplicate vertices.
        let p = clip_unit_square([[0.0, 1.0, 0.0]]);
        assert_eq!(p.len(), 4);
        assert!((area(&p) - 1.0).abs() < 1e-15);
    }

    #[test]
    fn clip_never_exceeds_capacity() {
        let p = clip_unit_square([[-0.5, 1.0, 0.3], [0.9, -1.0, -0.2]]);
        assert!(p.len() <= MAX_VERTS);
    }
}
