//! Exact polygon moments `tau_m = integral_A (u.w)^m dw` over the spherical
//! projection `A` of a planar polygon (Arvo 1995, "Applications of irradiance
//! tensors to the simulation of non-Lambertian phenomena", SIGGRAPH; docs/math.md
//! section 4), with a running error bound, and the exact mean kernel of a
//! light built on them (used by `lambert_exact` with `u = n, m = 1` and by
//! `phong_exact` with `u = R, m = s`).
//!
//! Recurrence (Stokes on the sphere, `div_S((w.u)^(m-1) grad_S(w.u)) =
//! (m-1)(w.u)^(m-2) - (m+1)(w.u)^m`):
//!
//! ```text
//! tau_m = [ (m-1) tau_(m-2) - sum_k (u.nu_k) E_(k, m-1) ] / (m+1),
//! E_(k,j) = integral_0^theta_k (a_k cos phi + b_k sin phi)^j dphi,
//! E_(k,j) = (j-1)/j c^2 E_(k,j-2) - [g(theta)^(j-1) g'(theta) - a^(j-1) b] / j
//! ```
//!
//! with `nu_k` the outward unit conormal of edge `k`, `a = u.w_a`, `b = u.e_a`
//! (unit tangent at the edge start), `c^2 = a^2 + b^2`, `tau_0` the solid angle
//! (Van Oosterom and Strackee 1983) and `tau_1 = -1/2 sum theta_k u.nu_k`
//! (Lambert's polygon formula).
//!
//! Stability. When the polygon is small, or far from `u` with large `m`, the
//! result is a small difference of large terms (seen elsewhere: 283% f32 error
//! at `s = 100`, 30 degrees off axis). A pure recurrence cannot fix that: the
//! lower moments it starts from are larger than the answer by `cos^-m`. So the
//! recurrence is run together with its absolute-value shadow, a forward bound
//! `B_m` on the magnitude of everything it added (both recurrences have
//! non-negative coefficients <= 1, so rounding errors propagate no faster than
//! `B`). If `(m + 8) * eps * B_m > tol * tau_m`, with `tol = sqrt(eps)/10`
//! (1.5e-9 in f64, 3.5e-5 in f32), the closed form is declared untrustworthy
//! and the exact integral is instead evaluated by adaptive Gauss quadrature
//! of the exact integrand over the clipped light in its own (u, v) parameters (a smooth
//! integrand there), to relative error `tol`.

use super::clip::{Poly, clip_relative, clip_unit_square};
use super::light::{LightGeom, LightShape};
use super::quadrature::{integrate_1d, integrate_triangles};
use super::real::{Real, V3};

/// A moment and the magnitude bound of its evaluation.
#[derive(Clone, Copy, Debug)]
pub struct Moment<T> {
    pub value: T,
    /// Sum of absolute values of every term the recurrence combined.
    pub bound: T,
}

impl<T: Real> Moment<T> {
    /// Rounding-error bound of `tau_m`: `(m + 8) eps B_m`.
    pub fn error_bound(&self, m: u32) -> T {
        (T::c(m as f64) + T::c(8.0)) * T::epsilon() * self.bound
    }
    /// Whether the closed form meets [`fallback_tolerance`] relative to its value.
    pub fn is_trusted(&self, m: u32) -> bool {
        self.value > T::zero() && self.error_bound(m) <= fallback_tolerance::<T>() * self.value
    }
}

/// Solid angle of the spherical projection of a convex polygon (vertices
/// relative to the eye), Van Oosterom-Strackee per signed fan triangle
/// from `apex` (the light's centre: unlike a vertex of a polygon that
/// spans nearly a hemisphere, it makes no nearly flat triangle). The triple
/// product is formed from edge vectors `b - a`, `c - a`, which keeps its
/// relative precision for small polygons, or from the vertices where those
/// are shorter (vertices near the eye).
pub fn solid_angle<T: Real>(poly: &Poly<V3<T>>, apex: V3<T>) -> T {
    let vs = poly.verts();
    let mut omega = T::zero();
    for k in 0..vs.len() {
        let (a, b, c) = (apex, vs[k], vs[(k + 1) % vs.len()]);
        let (la, lb, lc) = (a.length(), b.length(), c.length());
        // The same triple product from whichever vectors are shorter: the
        // edges for a small polygon far away, the vertices for two vertices
        // near the eye (1e-7 from it, the edge form lost 1e-2 of this
        // triangle: docs/math.md section 4.1).
        let (ab, ac) = (b - a, c - a);
        let num = if ab.length() * ac.length() <= lb * lc {
            a.dot(ab.cross(ac))
        } else {
            a.dot(b.cross(c))
        };
        let den = la * lb * lc + a.dot(b) * lc + a.dot(c) * lb + b.dot(c) * la;
        omega += T::c(2.0) * num.atan2(den);
    }
    omega.abs()
}

/// `tau_m` of the polygon (vertices relative to the eye, counter-clockwise
/// about the light normal as seen from the lit side) for the axis `u`;
/// `apex`: the solid angle's fan apex (see [`solid_angle`]).
pub fn polygon_moment<T: Real>(poly: &Poly<V3<T>>, u: V3<T>, m: u32, apex: V3<T>) -> Moment<T> {
    let vs = poly.verts();
    let nv = vs.len();
    let half = T::c(0.5);
    // Per-edge constants.
    let mut theta = [T::zero(); 8];
    let mut u_nu = [T::zero(); 8];
    let mut ga = [T::zero(); 8]; // g(0) = u.w_a
    let mut dga = [T::zero(); 8]; // g'(0) = u.e_a
    let mut gb = [T::zero(); 8]; // g(theta) = u.w_b
    let mut dgb = [T::zero(); 8]; // g'(theta) = u.e_b
    let mut c2 = [T::zero(); 8];
    for k in 0..nv {
        let a = vs[k];
        let b = vs[(k + 1) % nv];
        // a x b from the edge vector keeps precision for short edges.
        let cr = a.cross(b - a);
        let sin_len = cr.length();
        if sin_len == T::zero() {
            continue; // zero-length or degenerate edge: contributes nothing
        }
        let nu = cr * (T::one() / sin_len);
        let (wa, wb) = (a.normalize_or_zero(), b.normalize_or_zero());
        theta[k] = sin_len.atan2(a.dot(b));
        u_nu[k] = u.dot(nu);
        ga[k] = u.dot(wa);
        dga[k] = u.dot(nu.cross(wa));
        gb[k] = u.dot(wb);
        dgb[k] = u.dot(nu.cross(wb));
        c2[k] = ga[k] * ga[k] + dga[k] * dga[k];
    }
    let tau1: T = (0..nv).fold(T::zero(), |s, k| s - theta[k] * u_nu[k]) * half;
    let b1: T = (0..nv).fold(T::zero(), |s, k| s + (theta[k] * u_nu[k]).abs()) * half;
    if m == 1 {
        return Moment {
            value: tau1,
            bound: b1,
        };
    }
    let omega = solid_angle(poly, apex);
    if m == 0 {
        return Moment {
            value: omega,
            bound: omega,
        };
    }
    // State: tau = tau_mm, e = E_(mm+1) per edge (ready for tau_(mm+2)),
    // pa/pb = g^mm at both ends (for the next advance, j = mm + 3).
    let odd = m % 2 == 1;
    let mut e = [T::zero(); 8];
    let mut eb = [T::zero(); 8];
    let mut pa = [T::zero(); 8];
    let mut pb = [T::zero(); 8];
    for k in 0..nv {
        if odd {
            // E_2 = c^2 theta / 2 - (g(th) g'(th) - g(0) g'(0))/2.
            e[k] = (ga[k] * dga[k] - gb[k] * dgb[k]) * half + c2[k] * theta[k] * half;
            eb[k] =
                ((gb[k] * dgb[k]).abs() + (ga[k] * dga[k]).abs()) * half + c2[k] * theta[k] * half;
            pa[k] = ga[k] * ga[k] * ga[k];
            pb[k] = gb[k] * gb[k] * gb[k];
        } else {
            // E_1 = g'(0) - g'(theta).
            e[k] = dga[k] - dgb[k];
            eb[k] = dga[k].abs() + dgb[k].abs();
            pa[k] = ga[k] * ga[k];
            pb[k] = gb[k] * gb[k];
        }
    }
    let (mut tau, mut bound, mut mm) = if odd {
        (tau1, b1, 1)
    } else {
        (omega, omega, 0)
    };
    while mm < m {
        // tau_(mm+2) = [(mm+1) tau_mm - sum u.nu E_(mm+1)] / (mm+3).
        let a1 = T::c((mm + 1) as f64);
        let a3 = T::c((mm + 3) as f64);
        let mut s = T::zero();
        let mut sb = T::zero();
        for k in 0..nv {
            s += u_nu[k] * e[k];
            sb += (u_nu[k] * eb[k]).abs();
        }
        tau = (a1 * tau - s) / a3;
        bound = (a1 * bound + sb) / a3;
        mm += 2;
        if mm >= m {
            break;
        }
        // E_j from E_(j-2), j = mm + 1, using g^(j-1) = g^mm.
        let j = T::c((mm + 1) as f64);
        for k in 0..nv {
            let term = pa[k] * dga[k] - pb[k] * dgb[k];
            let term_b = (pb[k] * dgb[k]).abs() + (pa[k] * dga[k]).abs();
            let w = (j - T::one()) / j * c2[k];
            e[k] = term / j + w * e[k];
            eb[k] = term_b / j + w * eb[k];
            pa[k] = pa[k] * ga[k] * ga[k];
            pb[k] = pb[k] * gb[k] * gb[k];
        }
    }
    Moment { value: tau, bound }
}

/// Tolerance for the closed form's running bound and for the quadrature fallback.
pub fn fallback_tolerance<T: Real>() -> T {
    T::epsilon().sqrt() * T::c(0.1)
}

/// Exact mean kernel `(1/A) integral_light max(0,u.w)^m [n.w >= 0] h/r^3 dA`
/// (so `E = I * g` for `u = n, m = 1` and `S = I * g` for `u = R, m = s`).
/// Point lights evaluate the kernel at the point; line lights integrate it
/// along the segment (adaptive Gauss-Kronrod, relative error `tol`).
pub fn exact_mean_kernel<T: Real>(g: &LightGeom<T>, p: V3<T>, n: V3<T>, u: V3<T>, m: u32) -> T {
    let zero = T::zero();
    let h = g.height(p);
    if !(h > zero) {
        return zero;
    }
    let mt = T::c(m as f64);
    // Kernel in area measure at x = q - p (inside the clip region).
    let kernel = |x: V3<T>| -> T {
        let r2 = x.length_squared();
        let r = r2.sqrt();
        let hx = -g.normal.dot(x);
        let c = (u.dot(x) / r).max(zero);
        if n.dot(x) < zero || hx <= zero {
            return zero;
        }
        let lobe = if m == 0 { T::one() } else { c.powf(mt) };
        lobe * hx / (r2 * r)
    };
    let tol = fallback_tolerance::<T>();
    let rel = g.corner - p;
    match g.shape {
        LightShape::Point => {
            if u.dot(rel) < zero {
                zero
            } else {
                kernel(rel)
            }
        }
        LightShape::Line => {
            // Clip t in [0, 1] to n.x(t) >= 0 and u.x(t) >= 0.
            let (mut t0, mut t1) = (zero, T::one());
            for pl in [n, u] {
                let (c0, c1) = (pl.dot(rel), pl.dot(g.edge1));
                if c1 == zero {
                    if c0 < zero {
                        return zero;
                    }
                } else {
                    let t = -c0 / c1;
                    if c1 > zero {
                        t0 = t0.max(t);
                    } else {
                        t1 = t1.min(t);
                    }
                }
            }
            if !(t1 > t0) {
                return zero;
            }
            let f = |t: T| kernel(rel + g.edge1 * t);
            let coarse = integrate_1d(&f, t0, t1, T::infinity(), 0);
            integrate_1d(&f, t0, t1, coarse.abs() * tol, 30)
        }
        LightShape::Area => {
            let planes_nu = [n, u];
            let planes: &[V3<T>] = if u == n { &planes_nu[..1] } else { &planes_nu };
            let poly = clip_relative(&g.corners(), p, planes);
            if poly.is_empty() {
                return zero;
            }
            let mo = polygon_moment(&poly, u, m, g.centre() - p);
            if mo.is_trusted(m) {
                return mo.value / g.area;
            }
            // Quadrature in the light's own (u, v) parameters: the clipped
            // region and its area carry no rounding from `corner - p` (which,
            // for a light of size 1e-9 at distance 3, would distort its shape
            // by 1e-7), and since dA = A du dv the integral over (u, v) is
            // already the mean kernel.
            let lin = |m: V3<T>| [m.dot(rel), m.dot(g.edge1), m.dot(g.edge2)];
            let uv = clip_unit_square([lin(n), lin(u)]);
            let tris: Vec<[V3<T>; 3]> = uv
                .fan()
                .map(|t| t.map(|q| V3::new(q.u, q.v, zero)))
                .collect();
            let kernel_uv = |q: V3<T>| kernel(rel + g.edge1 * q.x + g.edge2 * q.y);
            integrate_triangles(&kernel_uv, &tris, tol)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::shading::Emitter;
    use glam::DVec3;

    /// The regime the running bound exists for: a 0.05 x 0.05 light at height
    /// 2, 30 degrees off the lobe axis, s = 100. Measured: tau_100 = 3.8e-10
    /// from terms whose magnitudes sum to B = 5.4e-3. In f32 the recurrence is
    /// off by 50%, and the bound flags it; in f64 it is right to 3e-9 and
    /// within the bound's 108 eps B (which, being 100x pessimistic here,
    /// also sends f64 to quadrature).
    #[test]
    fn running_bound_flags_the_cancelling_recurrence() {
        let l = Emitter::new(
            DVec3::new(-0.025, -0.025, 2.0),
            DVec3::new(0.0, 0.05, 0.0),
            DVec3::new(0.05, 0.0, 0.0),
            [1.0; 3],
        )
        .unwrap();
        let r = DVec3::new(0.5, 0.0, 0.75f64.sqrt());
        fn moment<T: Real>(l: &Emitter, r: DVec3) -> Moment<T> {
            let g = l.geom::<T>();
            let planes = [V3::from_d(DVec3::Z), V3::from_d(r)];
            let poly = clip_relative(&g.corners(), V3::zero(), &planes);
            polygon_moment(&poly, V3::from_d(r), 100, g.centre())
        }
        let (m64, m32) = (moment::<f64>(&l, r), moment::<f32>(&l, r));
        let (v64, v32) = (m64.value, m32.value as f64);
        let exact = exact_mean_kernel(
            &l.geom::<f64>(),
            V3::zero(),
            V3::from_d(DVec3::Z),
            V3::from_d(r),
            100,
        ) * l.area();
        // In f64 the recurrence is still within the bound's promise of the answer.
        assert!(
            (v64 - exact).abs() <= m64.error_bound(100),
            "{v64} vs {exact}"
        );
        // The f32 closed form is off by 50% (measured), and the bound knows it.
        assert!(
            (v32 - exact).abs() > 0.2 * exact,
            "f32 recurrence {v32} vs {exact}"
        );
        assert!(!m32.is_trusted(100));
    }
}
