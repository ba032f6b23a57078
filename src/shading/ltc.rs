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
//! [`fit_table`] fits `M = B [[a, 0, b], [0, c, 0], [0, 0, 1]]` (`B` the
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
/// frame's environment data at `frame.env_layout.w`): per node, i-major,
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

/// An LTC `M = B K` and its inverse, `K = [[a, 0, b], [0, c, 0], [0, 0, 1]]`,
/// `B` the rotation by `phi` about `y` (its `z` the lobe's mean direction).
struct Ltc {
    m: [[f64; 3]; 3],
    inv: [[f64; 3]; 3],
    det_inv: f64,
}

fn mul(m: &[[f64; 3]; 3], v: [f64; 3]) -> [f64; 3] {
    std::array::from_fn(|r| m[r][0] * v[0] + m[r][1] * v[1] + m[r][2] * v[2])
}

fn norm3(v: [f64; 3]) -> f64 {
    (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt()
}

impl Ltc {
    fn new(a: f64, c: f64, b: f64, phi: f64) -> Ltc {
        let (sp, cp) = phi.sin_cos();
        // B's columns: X = (cos, 0, -sin), Y, Z = (sin, 0, cos).
        let bm = [[cp, 0.0, sp], [0.0, 1.0, 0.0], [-sp, 0.0, cp]];
        let k = [[a, 0.0, b], [0.0, c, 0.0], [0.0, 0.0, 1.0]];
        let m = std::array::from_fn(|r| {
            std::array::from_fn(|col| (0..3).map(|t| bm[r][t] * k[t][col]).sum())
        });
        let kinv = [[1.0 / a, 0.0, -b / a], [0.0, 1.0 / c, 0.0], [0.0, 0.0, 1.0]];
        // B^-1 = B^T.
        let inv = std::array::from_fn(|r| {
            std::array::from_fn(|col| (0..3).map(|t| kinv[r][t] * bm[col][t]).sum())
        });
        Ltc {
            m,
            inv,
            det_inv: 1.0 / (a * c),
        }
    }

    fn eval(&self, w: [f64; 3]) -> f64 {
        let wo = mul(&self.inv, w);
        let l = norm3(wo);
        (wo[2] / l).max(0.0) / PI * self.det_inv / (l * l * l)
    }

    fn sample(&self, u1: f64, u2: f64) -> [f64; 3] {
        let (r, ph) = (u1.sqrt(), 2.0 * PI * u2);
        let wo = [r * ph.cos(), r * ph.sin(), (1.0 - u1).max(0.0).sqrt()];
        let w = mul(&self.m, wo);
        let l = norm3(w);
        w.map(|x| x / l)
    }

    fn node(&self, norm: f64) -> Node {
        Node {
            m00: self.inv[0][0],
            m02: self.inv[0][2],
            m11: self.inv[1][1],
            m20: self.inv[2][0],
            m22: self.inv[2][2],
            norm,
        }
    }
}

/// The target of one node: the lobe about `R` at `theta`, its proposal
/// density (the lobe normalised over the sphere) and its normalised value.
struct Lobe {
    s: f64,
    r: [f64; 3],
    norm: f64,
}

impl Lobe {
    fn cos(&self, w: [f64; 3]) -> f64 {
        (self.r[0] * w[0] + self.r[1] * w[1] + self.r[2] * w[2]).max(0.0)
    }
    fn pdf(&self, w: [f64; 3]) -> f64 {
        (self.s + 1.0) / (2.0 * PI) * self.cos(w).powf(self.s)
    }
    fn value(&self, w: [f64; 3]) -> f64 {
        if w[2] <= 0.0 {
            0.0
        } else {
            self.cos(w).powf(self.s) / self.norm
        }
    }
    fn sample(&self, u1: f64, u2: f64) -> [f64; 3] {
        let ct = u1.powf(1.0 / (self.s + 1.0));
        let st = (1.0 - ct * ct).max(0.0).sqrt();
        let ph = 2.0 * PI * u2;
        // About R: T = (r.z, 0, -r.x) and y.
        let t = [self.r[2], 0.0, -self.r[0]];
        std::array::from_fn(|k| {
            ct * self.r[k] + st * ph.cos() * t[k] + st * ph.sin() * if k == 1 { 1.0 } else { 0.0 }
        })
    }
}

/// Stratified points of the unit square (a rank-1 lattice, Fibonacci).
fn lattice(n: usize) -> Vec<(f64, f64)> {
    let g = 0.618_033_988_749_894_9;
    (0..n)
        .map(|k| ((k as f64 + 0.5) / n as f64, (k as f64 * g).fract()))
        .collect()
}

/// `integral |D_ltc - D|^q dw` by balance-heuristic MIS over `pts`, half
/// the samples from the lobe, half from the LTC.
fn distance(lobe: &Lobe, ltc: &Ltc, pts: &[(f64, f64)], q: i32) -> f64 {
    let mut sum = 0.0;
    for &(u1, u2) in pts {
        for w in [lobe.sample(u1, u2), ltc.sample(u1, u2)] {
            let (f, g) = (lobe.value(w), ltc.eval(w));
            let p = lobe.pdf(w) + g;
            if p > 0.0 {
                sum += (f - g).abs().powi(q) / p;
            }
        }
    }
    sum / pts.len() as f64
}

/// Nelder-Mead minimum of `f` from `x0` (steps `step`), `iters` iterations.
fn nelder_mead<const D: usize>(
    f: &impl Fn([f64; D]) -> f64,
    x0: [f64; D],
    step: f64,
    iters: usize,
) -> [f64; D] {
    let mut simplex: Vec<([f64; D], f64)> = (0..=D)
        .map(|k| {
            let mut x = x0;
            if k > 0 {
                x[k - 1] += step;
            }
            (x, f(x))
        })
        .collect();
    for _ in 0..iters {
        simplex.sort_by(|a, b| a.1.total_cmp(&b.1));
        let centroid: [f64; D] =
            std::array::from_fn(|d| simplex[..D].iter().map(|p| p.0[d]).sum::<f64>() / D as f64);
        let worst = simplex[D];
        let along = |t: f64| -> [f64; D] {
            std::array::from_fn(|d| centroid[d] + t * (worst.0[d] - centroid[d]))
        };
        let xr = along(-1.0);
        let fr = f(xr);
        if fr < simplex[0].1 {
            let xe = along(-2.0);
            let fe = f(xe);
            simplex[D] = if fe < fr { (xe, fe) } else { (xr, fr) };
        } else if fr < simplex[D - 1].1 {
            simplex[D] = (xr, fr);
        } else {
            let xc = along(if fr < worst.1 { -0.5 } else { 0.5 });
            let fc = f(xc);
            if fc < worst.1.min(fr) {
                simplex[D] = (xc, fc);
            } else {
                let best = simplex[0].0;
                for p in simplex.iter_mut().skip(1) {
                    p.0 = std::array::from_fn(|d| best[d] + 0.5 * (p.0[d] - best[d]));
                    p.1 = f(p.0);
                }
            }
        }
    }
    simplex.sort_by(|a, b| a.1.total_cmp(&b.1));
    simplex[0].0
}

/// One fitted row: each node and its L1 fit error.
pub type Row = Vec<(Node, f64)>;

/// Fits one row of the table (`s_i`, every `theta_j`, each node started
/// from its neighbour's fit); returns the nodes and their L1 errors.
pub fn fit_row(i: usize) -> Row {
    let s = s_of(i);
    let pts = lattice(512);
    let check = lattice(4096);
    // Start: the cosine (exact at s = 1, theta = 0), narrowed like the lobe.
    let mut x = [(2.0 / (s + 2.0)).sqrt().ln(), 0.0, 0.0];
    let mut out = Vec::with_capacity(NT);
    for j in 0..NT {
        let theta = theta_of(j);
        let r = [theta.sin(), 0.0, theta.cos()];
        let lobe = Lobe {
            s,
            r,
            norm: lobe_norm(s, theta),
        };
        // The mean direction of the clipped lobe (its angle from n).
        let (mut mx, mut mz) = (0.0, 0.0);
        for &(u1, u2) in &check {
            let w = lobe.sample(u1, u2);
            if w[2] > 0.0 {
                mx += w[0];
                mz += w[2];
            }
        }
        let phi = mx.atan2(mz);
        let ltc = |x: [f64; 3]| Ltc::new(x[0].exp(), x[1].exp(), x[2], phi);
        let err = |x: [f64; 3]| distance(&lobe, &ltc(x), &pts, 3);
        if j == 0 {
            // Symmetric about n: one parameter, c = a, b = 0.
            let best = nelder_mead(&|y: [f64; 1]| err([y[0], y[0], 0.0]), [x[0]], 0.2, 80);
            x = [best[0], best[0], 0.0];
        } else {
            x = nelder_mead(&err, x, 0.1, 150);
        }
        let fitted = ltc(x);
        let l1 = distance(&lobe, &fitted, &check, 1);
        out.push((fitted.node(lobe.norm), l1));
    }
    out
}

/// The whole table, rows spread over the machine's threads; `progress`
/// gets the rows done.
pub fn fit_table(progress: &(dyn Fn(usize) + Sync)) -> Table {
    let threads = std::thread::available_parallelism()
        .map_or(1, |n| n.get())
        .min(16);
    let next = std::sync::atomic::AtomicUsize::new(0);
    let done = std::sync::atomic::AtomicUsize::new(0);
    let rows: std::sync::Mutex<Vec<Option<Row>>> = std::sync::Mutex::new(vec![None; NS]);
    std::thread::scope(|scope| {
        for _ in 0..threads {
            scope.spawn(|| {
                loop {
                    let i = next.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
                    if i >= NS {
                        break;
                    }
                    let row = fit_row(i);
                    rows.lock().unwrap()[i] = Some(row);
                    progress(done.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1);
                }
            });
        }
    });
    let mut nodes = Vec::with_capacity(NS * NT);
    let mut l1 = Vec::with_capacity(NS * NT);
    for row in rows.into_inner().unwrap() {
        for (n, e) in row.expect("every row fitted") {
            nodes.push(n);
            l1.push(e);
        }
    }
    Table { nodes, l1 }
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

    #[test]
    fn an_ltc_is_a_distribution() {
        // integral D_ltc = 1 over the sphere (a fine midpoint grid in z and
        // azimuth), for an anisotropic, sheared, tilted M.
        let ltc = Ltc::new(0.3, 0.5, 0.2, 0.4);
        let (nz, np) = (1500, 1500);
        let mut sum = 0.0;
        for a in 0..nz {
            let z = -1.0 + 2.0 * (a as f64 + 0.5) / nz as f64;
            let rho = (1.0 - z * z).sqrt();
            for b in 0..np {
                let ph = 2.0 * PI * (b as f64 + 0.5) / np as f64;
                sum += ltc.eval([rho * ph.cos(), rho * ph.sin(), z]);
            }
        }
        let total = sum * 4.0 * PI / (nz * np) as f64;
        assert!((total - 1.0).abs() < 2e-3, "{total}");
    }
}
