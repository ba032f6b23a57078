//! Linearly transformed cosines for this project's Phong lobe
//! (docs/math.md section 16): `phong-ltc`, what engines ship for rectangle
//! lights (Heitz, Dupuy, Hill and Neubelt 2016), fitted here to
//! `max(0, R.w)^s` clipped to the upper hemisphere of `n`.
//!
//! In the shading frame (`z = n`, `R` in the `xz` plane at angle `theta`
//! from `n`) the lobe normalised over the hemisphere,
//! `D(w) = max(0, R.w)^s [w.z > 0] / N(s, theta)`, is approximated by a
//! clamped cosine `D_o(w_o) = max(0, w_o.z)/pi` seen through a linear map
//! `M`: `D_ltc(w) = D_o(M^-1 w / |M^-1 w|) det(M^-1) / |M^-1 w|^3`. The
//! integral of `D_ltc` over a polygon is the clamped-cosine integral of the
//! polygon `M^-1 P`, Lambert's formula with the horizon clip
//! ([`lambert_exact`]), so `S ~ N(s, theta) lambert(M^-1 P) / pi`.
//!
//! [`super::ltc_fit::fit_table`] fits `M = B [[a, 0, b], [0, c, 0], [0, 0, 1]]` (`B` the
//! frame of the lobe's mean direction) per table node by Nelder-Mead on
//! Heitz et al.'s L3 error, estimated by multiple importance sampling of
//! the lobe and the LTC; `closedlight fit-ltc` writes the table that
//! `assets/ltc/phong_ltc.txt` holds and [`table`] reads.

use super::area_lambert::lambert_exact;
use super::light::{LightGeom, LightShape};
use super::quadrature::integrate_1d;
use crate::geometry::real::{Real, V3};
use std::f64::consts::{FRAC_PI_2, PI};
use std::sync::OnceLock;

/// Table nodes along `u = ln(1 + s)/ln(1 + S_MAX)` and `v = theta/(pi/2)`.
pub const NS: usize = 32;
pub const NT: usize = 32;
/// The largest shininess tabulated (the shaders' clamp); above it the
/// last row is used.
pub const S_MAX: f64 = 10_000.0;

/// One node: `M^-1` in the shading frame, rows `(m00, 0, m02)`,
/// `(0, m11, 0)`, `(m20, 0, m22)`, and the lobe's hemispherical integral
/// `N(s, theta)`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Node {
    pub m00: f64,
    pub m02: f64,
    pub m11: f64,
    pub m20: f64,
    pub m22: f64,
    pub norm: f64,
}

/// The fitted table: `nodes[i NT + j]` at `s_i`, `theta_j`, and each
/// node's fit error (the L1 distance `integral |D_ltc - D| dw`, 0 .. 2).
#[derive(Clone, Debug, PartialEq)]
pub struct Table {
    pub nodes: Vec<Node>,
    pub l1: Vec<f64>,
}

/// The shininess of row `i`.
pub fn s_of(i: usize) -> f64 {
    (1.0 + S_MAX).powf(i as f64 / (NS - 1) as f64) - 1.0
}

/// The angle between `R` and `n` of column `j`.
pub fn theta_of(j: usize) -> f64 {
    FRAC_PI_2 * j as f64 / (NT - 1) as f64
}

/// The checked-in table (parsed once).
pub fn table() -> &'static Table {
    static T: OnceLock<Table> = OnceLock::new();
    T.get_or_init(|| {
        parse(include_str!("../../assets/ltc/phong_ltc.txt"))
            .expect("assets/ltc/phong_ltc.txt parses (tests/ltc.rs)")
    })
}

/// The table's text: a comment header (what it is, the command that
/// writes it), then one line per node: `i j m00 m02 m11 m20 m22 norm l1`.
pub fn format(t: &Table) -> String {
    let mut s = String::from(
        "# LTC fit of the Phong lobe max(0, R.w)^s clipped to the upper hemisphere\n\
         # (docs/math.md section 16). Written by `closedlight fit-ltc`; do not edit.\n\
         # Nodes: s_i = (1 + 10000)^(i/31) - 1, theta_j = (pi/2) j/31.\n\
         # Columns: i j m00 m02 m11 m20 m22 norm l1 (M^-1 rows (m00 0 m02) (0 m11 0)\n\
         # (m20 0 m22) in the frame z = n, R in xz; norm = N(s, theta); l1 = fit error).\n",
    );
    for i in 0..NS {
        for j in 0..NT {
            let n = t.nodes[i * NT + j];
            s += &format!(
                "{i} {j} {:.12e} {:.12e} {:.12e} {:.12e} {:.12e} {:.12e} {:.4e}\n",
                n.m00,
                n.m02,
                n.m11,
                n.m20,
                n.m22,
                n.norm,
                t.l1[i * NT + j]
            );
        }
    }
    s
}

/// Parses [`format`]'s text; an error names the line.
pub fn parse(text: &str) -> Result<Table, String> {
    let mut nodes = vec![None; NS * NT];
    let mut l1 = vec![0.0; NS * NT];
    for (k, line) in text.lines().enumerate() {
        let line = line.trim();
        if line.is_empty() || line.starts_with('#') {
            continue;
        }
        let f: Vec<&str> = line.split_whitespace().collect();
        let bad = || format!("line {}: expected `i j` and 7 numbers", k + 1);
        if f.len() != 9 {
            return Err(bad());
        }
        let (i, j): (usize, usize) = (
            f[0].parse().map_err(|_| bad())?,
            f[1].parse().map_err(|_| bad())?,
        );
        let v: Vec<f64> = f[2..]
            .iter()
            .map(|x| x.parse::<f64>().ok().filter(|x| x.is_finite()))
            .collect::<Option<_>>()
            .ok_or_else(bad)?;
        if i >= NS || j >= NT {
            return Err(format!("line {}: node ({i}, {j}) outside the table", k + 1));
        }
        nodes[i * NT + j] = Some(Node {
            m00: v[0],
            m02: v[1],
            m11: v[2],
            m20: v[3],
            m22: v[4],
            norm: v[5],
        });
        l1[i * NT + j] = v[6];
    }
    let nodes = nodes
        .into_iter()
        .enumerate()
        .map(|(k, n)| n.ok_or_else(|| format!("node ({}, {}) missing", k / NT, k % NT)))
        .collect::<Result<_, _>>()?;
    Ok(Table { nodes, l1 })
}

impl Table {
    /// The node at `s`, `cos theta` by bilinear interpolation of the
    /// entries (`s` clamped to `0 .. S_MAX`, `theta` to `0 .. pi/2`).
    pub fn lookup(&self, s: f64, cos_theta: f64) -> Node {
        let u = ((1.0 + s.clamp(0.0, S_MAX)).ln() / (1.0 + S_MAX).ln()) * (NS - 1) as f64;
        let v = cos_theta.clamp(0.0, 1.0).acos() / FRAC_PI_2 * (NT - 1) as f64;
        let (i0, j0) = (
            (u.floor() as usize).min(NS - 2),
            (v.floor() as usize).min(NT - 2),
        );
        let (fu, fv) = (u - i0 as f64, v - j0 as f64);
        let at = |i: usize, j: usize| self.nodes[i * NT + j];
        let mix = |g: fn(&Node) -> f64| {
            let a = g(&at(i0, j0)) * (1.0 - fv) + g(&at(i0, j0 + 1)) * fv;
            let b = g(&at(i0 + 1, j0)) * (1.0 - fv) + g(&at(i0 + 1, j0 + 1)) * fv;
            a * (1.0 - fu) + b * fu
        };
        Node {
            m00: mix(|n| n.m00),
            m02: mix(|n| n.m02),
            m11: mix(|n| n.m11),
            m20: mix(|n| n.m20),
            m22: mix(|n| n.m22),
            norm: mix(|n| n.norm),
        }
    }
}

/// The table as `shaders/inc/area_ltc.glsl` reads it (appended to the
/// frame's environment data at its slot, `DATA_LTC`): per node, i-major,
/// `(m00, m02, m11, m20)` and `(m22, N, 0, 0)`.
pub fn ltc_gpu_data() -> Vec<[f32; 4]> {
    table()
        .nodes
        .iter()
        .flat_map(|n| {
            [
                [n.m00 as f32, n.m02 as f32, n.m11 as f32, n.m20 as f32],
                [n.m22 as f32, n.norm as f32, 0.0, 0.0],
            ]
        })
        .collect()
}

/// `phong-ltc`'s mean kernel `S / I` of a one-sided light (docs/math.md
/// section 16): `N(s, theta) lambert(M^-1 P) / (pi A)`, the light taken
/// into the shading frame (`z = n`, `x` toward `R`) and through the
/// table's `M^-1`. `R` below the horizon takes the `theta = pi/2` column.
pub fn phong_ltc<T: Real>(g: &LightGeom<T>, p: V3<T>, n: V3<T>, r: V3<T>, s: f64) -> T {
    let m = table().lookup(s, n.dot(r).to_f64());
    ltc_kernel(g, p, n, r, &m)
}

/// The map `d -> M^-1 B^T d` of a node: a direction (or offset) into the
/// shading frame (`z = n`, `x` toward `R`'s tangent part) and through the
/// node's `M^-1`. Linear, so it takes a rectangle to a parallelogram.
pub fn ltc_transform<T: Real>(n: V3<T>, r: V3<T>, m: &Node) -> impl Fn(V3<T>) -> V3<T> + use<T> {
    let cos_t = n.dot(r);
    let mut t1 = r - n * cos_t;
    if t1.length() < T::c(1e-6) {
        // R along n: the lobe is symmetric about n, any tangent will do.
        let a = if n.x.abs() < T::c(0.9) {
            V3::new(T::one(), T::zero(), T::zero())
        } else {
            V3::new(T::zero(), T::one(), T::zero())
        };
        t1 = a - n * n.dot(a);
    }
    let t1 = t1.normalize_or_zero();
    let t2 = n.cross(t1);
    let (m00, m02, m11, m20, m22) = (
        T::c(m.m00),
        T::c(m.m02),
        T::c(m.m11),
        T::c(m.m20),
        T::c(m.m22),
    );
    move |d: V3<T>| {
        let (x, y, z) = (t1.dot(d), t2.dot(d), n.dot(d));
        V3::new(m00 * x + m02 * z, m11 * y, m20 * x + m22 * z)
    }
}

/// `N lambert(M^-1 P) / (pi A)` for one node `m` (what [`phong_ltc`]
/// evaluates after the table lookup).
pub fn ltc_kernel<T: Real>(g: &LightGeom<T>, p: V3<T>, n: V3<T>, r: V3<T>, m: &Node) -> T {
    let tr = ltc_transform(n, r, m);
    let (m00, m02, m11, m20, m22) = (
        T::c(m.m00),
        T::c(m.m02),
        T::c(m.m11),
        T::c(m.m20),
        T::c(m.m22),
    );
    if g.shape != LightShape::Area {
        // A point or a segment: the limit of a vanishing light, N D_ltc(w)
        // h / r^3 at the point, integrated along the segment (as
        // phong-exact's limits, src/shading/moments.rs).
        let det = m11 * (m00 * m22 - m02 * m20);
        let kernel = |x: V3<T>| -> T {
            let r2 = x.length_squared();
            let r = r2.sqrt();
            let h = T::zero() - g.normal.dot(x);
            if !(h > T::zero()) {
                return T::zero();
            }
            let wo = tr(x * (T::one() / r));
            let l = wo.length();
            let d = (wo.z / l).max(T::zero()) / T::PI() * det / (l * l * l);
            T::c(m.norm) * d * h / (r2 * r)
        };
        let rel = g.corner - p;
        return match g.shape {
            LightShape::Point => kernel(rel),
            _ => {
                let f = |t: T| kernel(rel + g.edge1 * t);
                let coarse = integrate_1d(&f, T::zero(), T::one(), T::infinity(), 0);
                integrate_1d(&f, T::zero(), T::one(), coarse.abs() * T::c(1e-6), 30)
            }
        };
    }
    ltc_kernel_moved(tr(g.corner - p), tr(g.edge1), tr(g.edge2), g.area, m)
}

/// `N lambert(M^-1 P) / (pi A)` of a rectangle already through `M^-1`
/// (corner `c` relative to the shading point, edges `f1`, `f2`), `area0`
/// its own area `A` before the transform: the part of [`ltc_kernel`] that
/// `phong_textured_ltc` shares, having transformed the light once.
pub fn ltc_kernel_moved<T: Real>(c: V3<T>, f1: V3<T>, f2: V3<T>, area0: T, m: &Node) -> T {
    let cross = f1.cross(f2);
    let area = cross.length();
    if !(area > T::zero()) {
        return T::zero();
    }
    let moved = LightGeom {
        corner: c,
        edge1: f1,
        edge2: f2,
        normal: cross * (T::one() / area),
        area,
        shape: LightShape::Area,
    };
    let z = V3::new(T::zero(), T::zero(), T::one());
    T::c(m.norm) * lambert_exact(&moved, V3::zero(), z) * area / (T::PI() * area0)
}

/// `N(s, theta) = integral over w.z > 0 of max(0, R.w)^s dw`: with
/// `t = cos` of the angle from `R`, the circle of directions at `t` lies
/// above the horizon for a measure `Phi(t)` of its azimuths
/// (`2 pi - 2 acos(t cot(theta) / sqrt(1 - t^2))`, all of it for
/// `t >= sin theta`), so `N = integral_0^1 t^s Phi(t) dt`.
pub fn lobe_norm(s: f64, theta: f64) -> f64 {
    let (st, ct) = theta.sin_cos();
    let phi = |t: f64| {
        if t >= st {
            return 2.0 * PI;
        }
        let c = t * ct / ((1.0 - t * t).sqrt() * st);
        2.0 * PI - 2.0 * c.clamp(-1.0, 1.0).acos()
    };
    let f = |t: f64| t.powf(s) * phi(t);
    let tol = 1e-13 * 2.0 * PI / (s + 1.0);
    // t^s lives within a few 1/(s + 1) of t = 1: break there at doubling
    // widths (else the rule's first nodes all miss it), and at the kink.
    let mut breaks = vec![0.0, st, 1.0];
    let mut w = 0.25 / (s + 1.0);
    while w < 1.0 {
        breaks.push(1.0 - w);
        w *= 2.0;
    }
    breaks.sort_by(f64::total_cmp);
    breaks.dedup();
    breaks
        .windows(2)
        .map(|b| integrate_1d(&f, b[0], b[1], tol, 40))
        .sum()
}

/// `D_ltc(w)` of node `m` for a direction `w` given in the shading frame
/// (`z = n`, `x` toward `R`): the density [`ltc_kernel`] integrates.
pub fn ltc_density(m: &Node, w: [f64; 3]) -> f64 {
    let wo = [
        m.m00 * w[0] + m.m02 * w[2],
        m.m11 * w[1],
        m.m20 * w[0] + m.m22 * w[2],
    ];
    let det = m.m11 * (m.m00 * m.m22 - m.m02 * m.m20);
    let l = norm3(wo);
    (wo[2] / l).max(0.0) / PI * det / (l * l * l)
}

/// `|v|`.
pub(super) fn norm3(v: [f64; 3]) -> f64 {
    (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_lobe_norm_matches_its_closed_form_at_normal_incidence_and_quadrature_elsewhere() {
        for s in [0.0, 1.0, 7.5, 100.0, 1e4] {
            let want = 2.0 * PI / (s + 1.0);
            assert!((lobe_norm(s, 0.0) - want).abs() <= 1e-10 * want, "s={s}");
        }
        // Elsewhere against a brute-force sum over a fine (z, azimuth) grid
        // of the hemisphere (midpoint rule; dw = dz dphi), 1e-4 relative.
        for (s, theta) in [(1.0, 0.7), (10.0, 1.2), (3.0, FRAC_PI_2)] {
            let (nz, np) = (2000, 2000);
            let r = [f64::sin(theta), 0.0, f64::cos(theta)];
            let mut sum = 0.0;
            for a in 0..nz {
                let z = (a as f64 + 0.5) / nz as f64;
                let rho = (1.0 - z * z).sqrt();
                for b in 0..np {
                    let ph = 2.0 * PI * (b as f64 + 0.5) / np as f64;
                    let c = r[0] * rho * ph.cos() + r[2] * z;
                    sum += c.max(0.0).powf(s);
                }
            }
            let brute = sum * 2.0 * PI / (nz * np) as f64;
            let got = lobe_norm(s, theta);
            assert!(
                (got - brute).abs() <= 1e-4 * brute,
                "s={s} theta={theta}: {got} vs {brute}"
            );
        }
    }
}
