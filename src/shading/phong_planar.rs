//! Arvo's lobe recurrence in the light's own plane, for a point close to
//! that plane (docs/math.md section 4.1): the light edge-on or nearly
//! touching, where `phong_exact`'s edge data from unit vectors lose
//! `eps |q - p| / h` (a lobe integral 30 times its value off, measured).
//!
//! The light is clipped twice in its plane ([`super::area_planar`]: exact
//! height and edge lines, crossings where lines meet), to `n.x >= 0` and
//! to `R.x >= 0`. Each clipped edge, a line at signed distance `delta`
//! from the foot between along-line coordinates `ta`, `tb`, gives every
//! quantity the recurrence needs in closed form: its great circle's normal
//! `nu = (h d_y, -h d_x, delta) / D` in the light's frame, its angle
//! `theta`, and the unit vectors to its ends, which lie exactly at depth
//! `-h`. The recurrence itself is the shader's (`moment_edge_terms`); the
//! start values, `tau_1` and the solid angle, are planar sums like
//! [`super::area_planar::lambert_planar`]'s, with the axis `R`. Twin of the shader's `phong_planar`
//! (`shaders/inc/area_phong.glsl`).

use super::area_planar::{
    Line2, PlanarLight, PlanarSum, planar_along, planar_clip, planar_edge, planar_horizon,
    planar_light_df, planar_omega, planar_z,
};
use super::light::LightGeom;
use super::real::{Real, V3};
use crate::geometry::double_float::{DfV3, df_vec_sum};

/// The recurrence's running sums.
#[derive(Clone, Copy, Debug)]
pub struct PlanarMoment<T> {
    /// Sum of the edges' recurrence contributions.
    pub edges: T,
    /// Whether any edge survived both clips.
    pub any: bool,
}

/// One edge's contribution to `tau_m` beyond its start value: Arvo's
/// `E_(k, j)` recurrence folded into one scalar (the shader's split of
/// `moment_edge`), from the unit vector `wa` to the edge's start, its great
/// circle's unit normal `nu` and its angle `theta`, for axis `u`. The end
/// is `wa` turned by `theta` about `nu`, so `g = u.w` and its derivative
/// change along the edge by `dg = sin(theta) g'_a - (1 - cos theta) g_a`
/// and `dg' = -sin(theta) g_a - (1 - cos theta) g'_a`, and the recurrence
/// runs on those differences (and `pb - pa`), not on the ends' values: for
/// an edge seen end-on (1e-7 rad) the difference is all the edge gives,
/// and subtracting the ends' values lost half of it in f32. Twin of the
/// shader's `moment_edge_terms`.
pub fn moment_edge_terms<T: Real>(wa: V3<T>, nu: V3<T>, theta: T, u: V3<T>, m: u32) -> T {
    let zero = T::zero();
    if m <= 1 {
        return zero;
    }
    let half = T::c(0.5);
    let u_nu = u.dot(nu);
    let ga = u.dot(wa);
    let dga = u.dot(nu.cross(wa));
    let (sn, hv) = ((theta).sin(), (theta * half).sin());
    let vers = T::c(2.0) * hv * hv;
    let dg = sn * dga - vers * ga;
    let ddg = -(sn * ga) - vers * dga;
    let gb = ga + dg;
    let c2 = ga * ga + dga * dga;
    let odd = m % 2 == 1;
    // e's start; pa = ga^j and dp = gb^j - ga^j.
    let (mut e, mut pa, mut dp) = if odd {
        (
            -(ga * ddg + dg * dga + dg * ddg) * half + c2 * theta * half,
            ga * ga * ga,
            dg * (gb * gb + gb * ga + ga * ga),
        )
    } else {
        (-ddg, ga * ga, dg * (gb + ga))
    };
    let mut contrib = zero;
    let mut mm = if odd { 1 } else { 0 };
    while mm < m {
        contrib = (T::c((mm + 1) as f64) * contrib - u_nu * e) / T::c((mm + 3) as f64);
        mm += 2;
        if mm >= m {
            break;
        }
        let j = T::c((mm + 1) as f64);
        // pa dga - pb dgb, pb = pa + dp, dgb = dga + ddg.
        e = -(pa * ddg + dp * dga + dp * ddg) / j + (j - T::one()) / j * c2 * e;
        dp = dp * gb * gb + pa * dg * (gb + ga);
        pa = pa * ga * ga;
    }
    contrib
}

/// The point at coordinate `t` along `line` (`t d - delta m`, `m` the
/// left normal). Twin of the shader's `planar_point`.
pub fn planar_point<T: Real>(line: Line2<T>, t: T) -> [T; 2] {
    let (d, delta) = line;
    [t * d[0] + delta * d[1], t * d[1] - delta * d[0]]
}

/// Adds the clipped edge on `line` from `ta` to `tb` (scaled height `hs`):
/// its `tau_1` and solid-angle terms for axis `u` into `acc`, its
/// recurrence contribution into `mo`. Twin of the shader's
/// `phong_planar_edge`.
#[allow(clippy::too_many_arguments)]
pub fn phong_planar_edge<T: Real>(
    acc: &mut PlanarSum<T>,
    mo: &mut PlanarMoment<T>,
    line: Line2<T>,
    ta: T,
    tb: T,
    hs: T,
    u: V3<T>,
    m: u32,
) {
    if !(tb - ta > T::zero()) {
        return;
    }
    mo.any = true;
    let (d, delta) = line;
    let theta = planar_edge(acc, delta, ta, tb, hs, u.y * d[0] - u.x * d[1]);
    let pa = planar_point(line, ta);
    let a = V3::new(pa[0], pa[1], -hs);
    let la = a.length();
    let dd = (delta * delta + hs * hs).sqrt();
    if !(dd > T::zero()) || !(la > T::zero()) {
        return;
    }
    let nu = V3::new(hs * d[1], -hs * d[0], delta) * (T::one() / dd);
    let ct = moment_edge_terms(a * (T::one() / la), nu, theta, u, m);
    mo.edges += ct;
}

/// Edge `a -> b` on `line` clipped by the first plane (done by the
/// caller: `ta`, `tb`), then by the second (`hor2`, function `f2`), into the
/// sums. Twin of the shader's `phong_planar_clip2`.
#[allow(clippy::too_many_arguments)]
fn phong_planar_clip2<T: Real>(
    acc: &mut PlanarSum<T>,
    mo: &mut PlanarMoment<T>,
    line: Line2<T>,
    ta: T,
    tb: T,
    pl: &PlanarLight<T>,
    hor2: (Line2<T>, V3<T>),
    state: &mut (Option<[T; 2]>, Option<[T; 2]>),
    m: u32,
) {
    let (a, b) = (planar_point(line, ta), planar_point(line, tb));
    let f2 = |q: [T; 2]| hor2.1.x * q[0] + hor2.1.y * q[1] - hor2.1.z * pl.hs;
    if let Some((ta, tb)) =
        planar_clip(a, b, line, hor2.0, f2(a), f2(b), &mut state.0, &mut state.1)
    {
        phong_planar_edge(acc, mo, line, ta, tb, pl.hs, hor2.1, m);
    }
}

/// Exact lobe integral mean kernel (as `phong_exact`) from the light's own
/// plane (module doc). Twin of the shader's `phong_planar`.
pub fn phong_planar<T: Real>(g: &LightGeom<T>, p: V3<T>, n: V3<T>, r: V3<T>, s: u32) -> T {
    phong_planar_df(df_vec_sum(g.corner, -p), g.edge1, g.edge2, n, r, s)
}

/// [`phong_planar`] of the light with corner `v0` relative to `p` as a
/// double-float (a texture block's). Twin of the shader's `phong_planar_df`.
pub fn phong_planar_df<T: Real>(
    v0: DfV3<T>,
    e1: V3<T>,
    e2: V3<T>,
    n: V3<T>,
    r: V3<T>,
    s: u32,
) -> T {
    let zero = T::zero();
    let Some(pl) = planar_light_df(v0, e1, e2) else {
        return zero;
    };
    let hs = pl.hs;
    let (nn, rr) = (pl.local(n), pl.local(r));
    let hor1 = planar_horizon(nn, hs);
    let hor2 = (planar_horizon(rr, hs), rr);
    let f1 = |q: [T; 2]| nn.x * q[0] + nn.y * q[1] - nn.z * hs;
    let mut acc = PlanarSum::new();
    let mut mo = PlanarMoment {
        edges: zero,
        any: false,
    };
    let (mut exit, mut entry) = (None, None);
    let mut state2 = (None, None);
    for k in 0..4 {
        let (a, b) = (pl.pts[k], pl.pts[(k + 1) & 3]);
        let line = pl.lines[k];
        if let Some((ta, tb)) = planar_clip(a, b, line, hor1, f1(a), f1(b), &mut exit, &mut entry) {
            phong_planar_clip2(&mut acc, &mut mo, line, ta, tb, &pl, hor2, &mut state2, s);
        }
    }
    if let (Some(x), Some(y)) = (exit, entry) {
        let along = |q: [T; 2]| planar_along(hor1.0, q);
        phong_planar_clip2(
            &mut acc,
            &mut mo,
            hor1,
            along(x),
            along(y),
            &pl,
            hor2,
            &mut state2,
            s,
        );
    }
    if let (Some(x), Some(y)) = state2 {
        let along = |q: [T; 2]| planar_along(hor2.0.0, q);
        phong_planar_edge(&mut acc, &mut mo, hor2.0, along(x), along(y), hs, rr, s);
    }
    if !mo.any {
        return zero;
    }
    let inside = pl.foot_inside() && nn.z <= zero && rr.z <= zero;
    let tau1 = T::c(0.5) * (acc.y - rr.z * planar_z(&acc, inside));
    let omega = planar_omega(&acc, inside).abs();
    let value = match s {
        0 => omega,
        1 => tau1,
        _ => {
            let start = if s % 2 == 1 { T::c(2.0) * tau1 } else { omega };
            start / T::c((s + 1) as f64) + mo.edges
        }
    };
    value.max(zero) / pl.area
}

#[cfg(test)]
mod tests;
