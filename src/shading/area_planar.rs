//! Lambert's polygon formula in the light's own plane, for a point close to
//! that plane (docs/math.md section 2.1): a light seen edge-on, or one that
//! nearly touches the point. There the spherical polygon is a sliver or
//! nearly a hemisphere, and the plain edge sum loses `eps |q - p| / h`
//! relative (`h` the height over the plane), 14% at `h = 1e-6`.
//!
//! Every edge term is written in the quantities that stay well-conditioned
//! there: the height `h` and each edge line's signed distance `delta` from
//! the point's foot, both by double-float triple products
//! ([`crate::geometry::double_float`]), and the along-line coordinates of
//! the edge's ends. The component of the sum along the light's normal,
//! `Z = sum theta_k delta_k / D_k` (`D = sqrt(delta^2 + h^2)`), which cancels
//! to `O(h^2)` when the foot lies outside the polygon, is then taken as
//! `-sum G_k`, `G_k` the edge's integral of `h^2 / (h^2 + rho^2)` over the
//! planar angle it subtends at the foot, in closed form and cancellation-free
//! (the planar angles sum to zero outside the polygon). Twin of the
//! shader's `lambert_planar` (`shaders/inc/area_lambert.glsl`), which
//! `lambert_exact` calls there.

use super::area_lambert::quad_tau1_centred_axis;
use super::light::{LightGeom, LightShape};
use super::real::{Real, V3, atan_pos, atan2_};
use crate::geometry::double_float::{
    DfV3, df_cross, df_cross_f, df_dot, df_vec_add, df_vec_mul_add, df_vec_sum,
};

/// The per-edge sums of [`lambert_planar`].
#[derive(Clone, Copy, Debug)]
pub struct PlanarSum<T> {
    /// `sum theta_k h (n.m_k) / D_k`, `m_k` the edge's in-plane left normal.
    pub y: T,
    /// `sum theta_k delta_k / D_k`, the plain form of `Z`.
    pub z_plain: T,
    /// `sum G_k`, so that `Z = -sum G_k` outside the polygon.
    pub g: T,
    pub abs_plain: T,
    pub abs_g: T,
    /// `sum (dphi_k - S_k)`, the solid angle as a plain sum, and `sum S_k`
    /// (`S_k` the edge's integral of `h / sqrt(h^2 + rho^2)` over its planar
    /// angle), so that the solid angle is `-sum S_k` outside the polygon.
    pub omega_plain: T,
    pub s: T,
    pub abs_omega_plain: T,
    pub abs_s: T,
}

impl<T: Real> PlanarSum<T> {
    pub fn new() -> Self {
        let z = T::zero();
        PlanarSum {
            y: z,
            z_plain: z,
            g: z,
            abs_plain: z,
            abs_g: z,
            omega_plain: z,
            s: z,
            abs_omega_plain: z,
            abs_s: z,
        }
    }
}

impl<T: Real> Default for PlanarSum<T> {
    fn default() -> Self {
        Self::new()
    }
}

/// Adds the edge on the line at signed distance `delta` from the foot
/// (positive: the foot on its left), from along-line coordinate `ta` to
/// `tb`, at height `h`; `nm` is `n.m` for the line's left normal `m`.
/// Returns the edge's angle `theta` as seen from `p`. Twin of the shader's
/// `planar_edge`.
pub fn planar_edge<T: Real>(acc: &mut PlanarSum<T>, delta: T, ta: T, tb: T, h: T, nm: T) -> T {
    let l = tb - ta;
    if !(l > T::zero()) {
        return T::zero();
    }
    let d2 = delta * delta + h * h;
    let dd = d2.sqrt();
    if !(dd > T::zero()) {
        return T::zero();
    }
    let theta = atan_pos(l * dd, d2 + ta * tb);
    acc.y += theta * h * nm / dd;
    let zp = theta * delta / dd;
    acc.z_plain += zp;
    acc.abs_plain += zp.abs();
    // G = (1 - q) dphi + q [atan X(tb) - atan X(ta)], q = |delta|/D,
    // X(t) = (1 - q) |delta| t / (delta^2 + q t^2), the difference of the
    // arctangents in one atan2 (docs/math.md section 2.1).
    let ad = delta.abs();
    let q = ad / dd;
    let omq = h * h / (dd * (dd + ad));
    let dl2 = delta * delta;
    let dphi = atan_pos(ad * l, dl2 + ta * tb);
    let num = omq * ad * l * (dl2 - q * ta * tb);
    let den = (dl2 + q * ta * ta) * (dl2 + q * tb * tb) + omq * omq * dl2 * ta * tb;
    let g = omq * dphi + q * atan2_(num, den);
    let g = if delta < T::zero() { -g } else { g };
    acc.g += g;
    acc.abs_g += g.abs();
    // S = asin(h tb / (D rho_b)) - asin(h ta / (D rho_a)), each asin an
    // atan2(h t, |delta| L), L = sqrt(t^2 + D^2) the end's distance from p,
    // and their difference one atan2 whose numerator t_b L_a - t_a L_b is
    // formed without cancellation (docs/math.md section 4.1).
    let (la, lb) = ((ta * ta + d2).sqrt(), (tb * tb + d2).sqrt());
    let k = if ta * tb >= T::zero() {
        d2 * l * (ta + tb) / (tb * la + ta * lb)
    } else {
        tb * la - ta * lb
    };
    let k = if k.is_finite() { k } else { T::zero() };
    let sk = atan2_(h * ad * k, dl2 * la * lb + h * h * ta * tb);
    let (sk, dphi) = if delta < T::zero() {
        (-sk, -dphi)
    } else {
        (sk, dphi)
    };
    acc.omega_plain += dphi - sk;
    acc.abs_omega_plain += (dphi - sk).abs();
    acc.s += sk;
    acc.abs_s += sk.abs();
    theta
}

/// A line in the light's plane: unit direction `d` and the foot's signed
/// distance `delta` from it (positive on its left): `x cross d = delta` on it.
pub type Line2<T> = ([T; 2], T);

/// `q`'s coordinate along the unit direction `d` (a line's along-line
/// coordinate of a point on it): GLSL's `dot(q, d)`.
pub fn planar_along<T: Real>(d: [T; 2], q: [T; 2]) -> T {
    q[0] * d[0] + q[1] * d[1]
}

/// Where two lines meet (`det = a cross b`, nonzero): accurate to the
/// working precision of the larger distance, however near the foot.
/// Twin of the shader's `planar_meet`.
pub fn planar_meet<T: Real>(a: Line2<T>, b: Line2<T>) -> [T; 2] {
    let det = a.0[0] * b.0[1] - a.0[1] * b.0[0];
    [
        (a.0[0] * b.1 - b.0[0] * a.1) / det,
        (a.0[1] * b.1 - b.0[1] * a.1) / det,
    ]
}

/// Where edge `a -> b` (on line `edge`, horizon function `fa`, `fb` of
/// strictly different signs at its ends) crosses the horizon's line: where
/// the lines meet, to the precision of its own distance from the foot even
/// for nearly parallel lines; interpolated from the nearer end only if that
/// point falls off the edge (parallel in f32). Twin of the shader's
/// `planar_cross`.
pub fn planar_cross<T: Real>(
    a: [T; 2],
    b: [T; 2],
    edge: Line2<T>,
    horizon: Line2<T>,
    fa: T,
    fb: T,
) -> [T; 2] {
    let along = |q: [T; 2]| planar_along(edge.0, q);
    let q = planar_meet(edge, horizon);
    let (lo, hi, t) = (along(a), along(b), along(q));
    // From end p toward end q, where the function (fp, fq at them) is 0.
    let from = |p: [T; 2], q: [T; 2], fp: T, fq: T| {
        let k = fp / (fp - fq);
        [p[0] + (q[0] - p[0]) * k, p[1] + (q[1] - p[1]) * k]
    };
    if t >= lo && t <= hi {
        q
    } else if fa.abs() <= fb.abs() {
        from(a, b, fa, fb)
    } else {
        from(b, a, fb, fa)
    }
}

/// Edge `a -> b` of the light in its plane (2D points relative to the
/// point's foot) on line `edge`, with `fa`, `fb` the horizon function at
/// its ends and `horizon` the horizon's line: the coordinates along `edge`
/// of the part where the function is `>= 0`, or `None`; records where the
/// boundary leaves and re-enters as clip_edge3 does. A crossing is where
/// the two lines meet, not an interpolation between the ends, which near
/// the foot loses everything (1e-8 of a light's size placed from an end a
/// size away).
/// Twin of the shader's `planar_clip`.
#[allow(clippy::too_many_arguments)]
pub fn planar_clip<T: Real>(
    a: [T; 2],
    b: [T; 2],
    edge: Line2<T>,
    horizon: Line2<T>,
    fa: T,
    fb: T,
    exit: &mut Option<[T; 2]>,
    entry: &mut Option<[T; 2]>,
) -> Option<(T, T)> {
    let zero = T::zero();
    let along = |q: [T; 2]| planar_along(edge.0, q);
    if fa >= zero && fb >= zero {
        return Some((along(a), along(b)));
    }
    let cross = || planar_cross(a, b, edge, horizon, fa, fb);
    if fa >= zero {
        let q = if fa > zero { cross() } else { a };
        *exit = Some(q);
        return Some((along(a), along(q)));
    }
    if fb >= zero {
        let q = if fb > zero { cross() } else { b };
        *entry = Some(q);
        return Some((along(q), along(b)));
    }
    None
}

/// Side `a -> b` of the light on line `edge`, clipped to the horizon
/// (`f`: its function at the ends, `n12`: the normal's in-plane
/// coordinates), into the sums. Twin of the shader's `planar_side`.
#[allow(clippy::too_many_arguments)]
pub fn planar_side<T: Real>(
    acc: &mut PlanarSum<T>,
    a: [T; 2],
    b: [T; 2],
    edge: Line2<T>,
    horizon: Line2<T>,
    f: [T; 2],
    n12: [T; 2],
    h: T,
    exit: &mut Option<[T; 2]>,
    entry: &mut Option<[T; 2]>,
) {
    if let Some((ta, tb)) = planar_clip(a, b, edge, horizon, f[0], f[1], exit, entry) {
        let d = edge.0;
        planar_edge(acc, edge.1, ta, tb, h, n12[1] * d[0] - n12[0] * d[1]);
    }
}

/// `lambert_exact` takes this path where `|h|` is below this fraction of
/// the distance to the light's centre (where the plain sum's `eps |c| / h`
/// passes 1e-6) ...
pub const LAMBERT_PLANAR_H: f64 = 0.05;
/// ... and the light is wider than this fraction of that distance (below,
/// the centred form alone).
pub const LAMBERT_PLANAR_ALPHA: f64 = 0.01;

/// Below this angular size (the light's longer diagonal over its centre's
/// distance) the in-plane part of the sum is taken in centred form.
pub const PLANAR_CENTRED_ALPHA: f64 = 0.5;

/// Below this `|h| / |p - corner|` the height is taken by the double-float
/// triple product ([`light_height`]).
pub const LIGHT_HEIGHT_SURE: f64 = 0.01;

/// The height of `p` over the light's plane, `nl.(p - corner)`: in the
/// working precision where that is sure of its digits (`|h|` above
/// [`LIGHT_HEIGHT_SURE`] of the distance to the corner, relative error below
/// about `3e-5` in f32), else by the double-float triple product. Every
/// GPU method's side test and height (docs/math.md section 2.1). Twin of
/// the shader's `light_height`.
pub fn light_height<T: Real>(g: &LightGeom<T>, p: V3<T>) -> T {
    if g.shape != LightShape::Area {
        // A point or a segment: no plane of its own, only its normal.
        return g.height(p);
    }
    let rel = p - g.corner;
    let d = g.edge1.cross(g.edge2);
    let h = d.dot(rel) / d.length();
    if h.abs() > T::c(LIGHT_HEIGHT_SURE) * rel.length() {
        return h;
    }
    let dxe = df_cross(g.edge1, g.edge2);
    -df_dot(df_vec_sum(g.corner, -p), dxe).value() / dxe.hi.length()
}

/// The light in its own plane: height `h` of `p` over it, and each edge
/// line's signed distance from the foot (positive: the foot on its left),
/// both by double-float triple products; `e1 x e2`'s length and direction.
/// `h <= 0`: `p` is behind the light.
/// The light's corner `v0` relative to `p` is a double-float (a texture
/// block's keeps the light's plane exactly); its edges `e1`, `e2`. Twin
/// of the shader's `planar_frame_df`.
pub fn planar_frame_df<T: Real>(v0: DfV3<T>, e1: V3<T>, e2: V3<T>) -> (T, [T; 4], T, V3<T>) {
    let dxe = df_cross(e1, e2);
    let area = dxe.hi.length();
    let nl = dxe.hi * (T::one() / area);
    let v1 = df_vec_add(v0, e1);
    let v2 = df_vec_add(v1, e2);
    let v3 = df_vec_add(v0, e2);
    let h = -df_dot(v0, dxe).value() / area;
    // D x e (D = e1 x e2) is area |e| times the edge's left normal.
    let m1 = df_cross_f(dxe, e1);
    let m2 = df_cross_f(dxe, e2);
    let (a1, a2) = (area * e1.length(), area * e2.length());
    let delta = [
        -df_dot(v0, m1).value() / a1,
        -df_dot(v1, m2).value() / a2,
        df_dot(v2, m1).value() / a1,
        df_dot(v3, m2).value() / a2,
    ];
    (h, delta, area, nl)
}

/// The light in its own frame, lengths in units of its size (which keeps
/// `t^4` in range): `t1` along `e1`, `t2 = nl x t1`; the scaled height
/// `hs`; the edge lines at their double-float distances and the corners
/// where they meet (so the lines sit exactly where they are, whatever the
/// rounding of the corners). Twin of the shader's `PlanarLight`.
#[derive(Clone, Copy, Debug)]
pub struct PlanarLight<T> {
    pub hs: T,
    pub lines: [Line2<T>; 4],
    pub pts: [[T; 2]; 4],
    pub t1: V3<T>,
    pub t2: V3<T>,
    pub nl: V3<T>,
    /// `e1 x e2` as a double-float, and its length.
    pub dxe: DfV3<T>,
    pub area: T,
    pub scale: T,
}

impl<T: Real> PlanarLight<T> {
    /// `v` in the light's frame, `(v.t1, v.t2, v.nl)`, the last by the
    /// double-float `v.(e1 x e2) / |e1 x e2|`: a lobe axis nearly in the
    /// light's plane (seen edge-on, `R.nl` 1e-7) keeps it, where f32's
    /// `nl` would give it to `eps` absolutely.
    pub fn local(&self, v: V3<T>) -> V3<T> {
        let vd = df_vec_sum(v, V3::zero());
        V3::new(
            v.dot(self.t1),
            v.dot(self.t2),
            df_dot(vd, self.dxe).value() / self.area,
        )
    }
    /// Whether the foot lies inside the light (on every edge's left).
    pub fn foot_inside(&self) -> bool {
        self.lines.iter().all(|l| l.1 >= T::zero())
    }
    /// The light's centre relative to `p` in the frame (scaled).
    pub fn centre(&self) -> V3<T> {
        let half = T::c(0.5);
        V3::new(
            (self.pts[0][0] + self.pts[2][0]) * half,
            (self.pts[0][1] + self.pts[2][1]) * half,
            -self.hs,
        )
    }
}

/// [`PlanarLight`] of the light seen from `p` (its corner `v0` relative to
/// `p` as a double-float), or `None` when `p` is behind it. Twin of the
/// shader's `planar_light_df`.
pub fn planar_light_df<T: Real>(v0: DfV3<T>, e1: V3<T>, e2: V3<T>) -> Option<PlanarLight<T>> {
    let zero = T::zero();
    let (h, delta, area, nl) = planar_frame_df(v0, e1, e2);
    if !(h > zero) {
        return None;
    }
    let (l1, l2) = (e1.length(), e2.length());
    let t1 = e1 * (T::one() / l1);
    let t2 = nl.cross(t1);
    let d1 = [e2.dot(t1) / l2, e2.dot(t2) / l2];
    let dirs = [[T::one(), zero], d1, [-T::one(), zero], [-d1[0], -d1[1]]];
    let scale = T::one() / (l1 + l2);
    let lines: [Line2<T>; 4] = std::array::from_fn(|k| (dirs[k], delta[k] * scale));
    let pts = std::array::from_fn(|k| planar_meet(lines[(k + 3) & 3], lines[k]));
    Some(PlanarLight {
        hs: h * scale,
        lines,
        pts,
        t1,
        t2,
        nl,
        dxe: df_cross(e1, e2),
        area,
        scale,
    })
}

/// The plane `u.x >= 0` (`u` in the light's frame) in the light's plane at
/// scaled height `hs`: its line (direction `(u2, -u1)/|u_xy|`, the kept
/// side on its left) and its function at a point. Twin of the shader's
/// `planar_horizon`.
pub fn planar_horizon<T: Real>(u: V3<T>, hs: T) -> Line2<T> {
    let uxy = (u.x * u.x + u.y * u.y).sqrt();
    ([u.y / uxy, -u.x / uxy], -u.z * hs / uxy)
}

/// `Z = sum theta_k delta_k / D_k` from the sums: the plain sum where its
/// terms share a sign (the foot inside the clipped polygon), else whichever
/// of it and `-sum G` cancels less. Twin of the shader's `planar_z`.
pub fn planar_z<T: Real>(acc: &PlanarSum<T>, inside: bool) -> T {
    if inside || acc.abs_plain <= acc.abs_g {
        acc.z_plain
    } else {
        -acc.g
    }
}

/// The solid angle from the sums, as [`planar_z`] chooses. Twin of the
/// shader's `planar_omega`.
pub fn planar_omega<T: Real>(acc: &PlanarSum<T>, inside: bool) -> T {
    if inside || acc.abs_omega_plain <= acc.abs_s {
        acc.omega_plain
    } else {
        -acc.s
    }
}

/// Exact irradiance mean kernel (as `lambert_exact`) from the light's own
/// plane (module doc): accurate however close `p` is to the plane, edge-on
/// or nearly touching. Twin of the shader's `lambert_planar`.
pub fn lambert_planar<T: Real>(g: &LightGeom<T>, p: V3<T>, n: V3<T>) -> T {
    lambert_planar_df(df_vec_sum(g.corner, -p), g.edge1, g.edge2, n)
}

/// The corner of block `(a, b)` of a `k x k` grid over the light (corner
/// `v0` relative to `p`, edges `e1`, `e2`) relative to `p`, as a
/// double-float: `v0 + e1 a/k + e2 b/k` with exact products, so that every
/// block lies in the light's own plane and shares its neighbours' edges
/// (for `k` a power of two, `e/k` is exact too). Twin of the shader's
/// `planar_block_corner`.
pub fn planar_block_corner<T: Real>(
    v0: DfV3<T>,
    e1: V3<T>,
    e2: V3<T>,
    a: usize,
    b: usize,
    k: usize,
) -> DfV3<T> {
    let (fa, fb) = (T::c(a as f64 / k as f64), T::c(b as f64 / k as f64));
    df_vec_mul_add(df_vec_mul_add(v0, e1, fa), e2, fb)
}

/// Whether `p` is near enough the light's plane for the planar forms:
/// `|h|` below [`LAMBERT_PLANAR_H`] of the larger of the centre's distance
/// and the light's diagonal, and the light wider than `alpha` of that
/// distance. Twin of the shader's `planar_near`.
pub fn planar_near<T: Real>(g: &LightGeom<T>, p: V3<T>, alpha: f64) -> bool {
    let h = light_height(g, p);
    let lc = (g.corner + (g.edge1 + g.edge2) * T::c(0.5) - p).length();
    let reach = (g.edge1 + g.edge2)
        .length()
        .max((g.edge1 - g.edge2).length());
    h.abs() < T::c(LAMBERT_PLANAR_H) * lc.max(reach) && reach > T::c(alpha) * lc
}

/// [`lambert_planar`] of the light with corner `v0` relative to `p` as a
/// double-float. Twin of the shader's `lambert_planar_df`.
pub fn lambert_planar_df<T: Real>(v0: DfV3<T>, e1: V3<T>, e2: V3<T>, n: V3<T>) -> T {
    let zero = T::zero();
    let Some(pl) = planar_light_df(v0, e1, e2) else {
        return zero;
    };
    let nn = pl.local(n);
    let hs = pl.hs;
    let horizon = planar_horizon(nn, hs);
    let f = |q: [T; 2]| nn.x * q[0] + nn.y * q[1] - nn.z * hs;
    let mut acc = PlanarSum::new();
    let (mut exit, mut entry) = (None, None);
    for k in 0..4 {
        let (a, b) = (pl.pts[k], pl.pts[(k + 1) & 3]);
        planar_side(
            &mut acc,
            a,
            b,
            pl.lines[k],
            horizon,
            [f(a), f(b)],
            [nn.x, nn.y],
            hs,
            &mut exit,
            &mut entry,
        );
    }
    if let (Some(x), Some(y)) = (exit, entry) {
        // The closing edge on the horizon's line; its left normal is n's
        // in-plane part, so n.m = |n_xy|.
        let along = |q: [T; 2]| planar_along(horizon.0, q);
        let nxy = (nn.x * nn.x + nn.y * nn.y).sqrt();
        planar_edge(&mut acc, horizon.1, along(x), along(y), hs, nxy);
    }
    let z = planar_z(&acc, pl.foot_inside() && nn.z <= zero);
    // The in-plane part: for a light small or far as seen from p, its
    // terms cancel like the plain sum's (eps/alpha), and the centred form in
    // the light's frame (exact height) keeps it (docs/math.md section 2.1).
    let cl = pl.centre();
    let lc = cl.length();
    let reach = (e1 + e2).length().max((e1 - e2).length()) * pl.scale;
    let y = if reach < T::c(PLANAR_CENTRED_ALPHA) * lc {
        let half = |v: V3<T>| V3::new(v.dot(pl.t1), v.dot(pl.t2), zero) * (T::c(0.5) * pl.scale);
        T::c(2.0)
            * quad_tau1_centred_axis(half(e1), half(e2), cl, lc, nn, V3::new(nn.x, nn.y, zero))
    } else {
        acc.y
    };
    // E = -1/2 sum theta_k n.nu_k, n.nu_k = (-h n.m_k + n3 delta_k) / D_k.
    (T::c(0.5) * (y - nn.z * z)).max(zero) / pl.area
}

#[cfg(test)]
mod tests;
