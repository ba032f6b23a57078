//! Monte Carlo estimators of the same integrals as the closed forms (docs/math.md
//! section 6): uniform sampling of the light's area, and uniform sampling of
//! its solid angle (two spherical triangles, Arvo 1995, "Stratified sampling
//! of spherical triangles", SIGGRAPH). Unbiased; each returns the mean kernel
//! and its standard error `sqrt(var / N)` from the sample variance.
//!
//! Point and line lights have no solid angle; both estimators sample them by
//! position (a point light's estimate is then exact, with zero error).

use super::area_textured::parallelogram_uv;
use super::light::{LightGeom, LightShape};
use super::real::V3;
use crate::rng::Rng;
use glam::DVec3;

/// What is integrated over directions `w` (unit, from `p` to the light).
#[derive(Debug, Clone, Copy)]
pub enum Integrand {
    /// `max(0, n.w)`: irradiance `E`.
    Irradiance,
    /// `max(0, R.w)^s` on `n.w >= 0`: the lobe integral `S` (for `s = 0` the
    /// constant lobe on the hemisphere `R.w >= 0`, as in the closed forms).
    Lobe { r: DVec3, shininess: f64 },
}

impl Integrand {
    /// The integrand at direction `w` for surface normal `n`.
    pub fn at(&self, w: DVec3, n: DVec3) -> f64 {
        let nw = n.dot(w);
        match *self {
            Integrand::Irradiance => nw.max(0.0),
            Integrand::Lobe { r, shininess } => {
                if nw < 0.0 {
                    return 0.0;
                }
                let c = r.dot(w);
                if c < 0.0 {
                    0.0
                } else if shininess == 0.0 {
                    1.0
                } else {
                    c.powf(shininess)
                }
            }
        }
    }
}

/// A sample mean and its standard error.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct McEstimate {
    pub mean: f64,
    pub stderr: f64,
}

impl McEstimate {
    /// Mean and standard error from the sum and sum of squares of `n` samples.
    pub fn from_sums(sum: f64, sum_sq: f64, n: usize) -> McEstimate {
        finish(sum, sum_sq, n)
    }
}

fn finish(sum: f64, sum_sq: f64, n: usize) -> McEstimate {
    let nf = n as f64;
    let mean = sum / nf;
    let var = if n > 1 {
        ((sum_sq - sum * mean) / (nf - 1.0)).max(0.0)
    } else {
        0.0
    };
    McEstimate {
        mean,
        stderr: (var / nf).sqrt(),
    }
}

/// Area-measure kernel `f(w) h / r^3` at the light point `q`.
fn area_kernel(g: &LightGeom<f64>, q: DVec3, p: DVec3, n: DVec3, f: &Integrand) -> f64 {
    let x = q - p;
    let r2 = x.length_squared();
    let r = r2.sqrt();
    let h = -g.normal.to_d().dot(x);
    if h <= 0.0 || r == 0.0 {
        return 0.0;
    }
    f.at(x / r, n) * h / (r2 * r)
}

/// A weight on the light's points by their `(u, v)` (a textured light's
/// texture channel, docs/math.md section 17.5); `None`: 1.
pub type Weight<'a> = Option<&'a (dyn Fn(f64, f64) -> f64 + Sync)>;

/// Mean kernel by uniform area sampling: `mean of f(w(q)) h/r^3`, `q` uniform on the light.
pub fn mc_area(
    g: &LightGeom<f64>,
    p: DVec3,
    n: DVec3,
    f: &Integrand,
    samples: usize,
    rng: &mut Rng,
) -> McEstimate {
    mc_area_weighted(g, p, n, f, None, samples, rng)
}

/// [`mc_area`] with each sample weighted by `weight(u, v)`.
pub fn mc_area_weighted(
    g: &LightGeom<f64>,
    p: DVec3,
    n: DVec3,
    f: &Integrand,
    weight: Weight,
    samples: usize,
    rng: &mut Rng,
) -> McEstimate {
    let (c, e1, e2) = (g.corner.to_d(), g.edge1.to_d(), g.edge2.to_d());
    if g.height(V3::from_d(p)) <= 0.0 || samples == 0 {
        return McEstimate {
            mean: 0.0,
            stderr: 0.0,
        };
    }
    let (mut s, mut s2) = (0.0, 0.0);
    for _ in 0..samples {
        let (u, v) = (rng.uniform(), rng.uniform());
        let mut k = area_kernel(g, c + e1 * u + e2 * v, p, n, f);
        if let Some(w) = weight {
            k *= w(u, v);
        }
        s += k;
        s2 += k * k;
    }
    finish(s, s2, samples)
}

/// Solid angle of the spherical triangle of unit vectors `a, b, c` (Van Oosterom-Strackee).
fn triangle_solid_angle(a: DVec3, b: DVec3, c: DVec3) -> f64 {
    let num = a.dot(b.cross(c));
    let den = 1.0 + a.dot(b) + b.dot(c) + c.dot(a);
    (2.0 * num.atan2(den)).abs()
}

/// Arvo's uniform sample of the spherical triangle `(a, b, c)` of area `area`.
fn sample_spherical_triangle(a: DVec3, b: DVec3, c: DVec3, area: f64, xi1: f64, xi2: f64) -> DVec3 {
    let tangent = |from: DVec3, to: DVec3| (to - from * from.dot(to)).normalize_or_zero();
    let (tb, tc) = (tangent(a, b), tangent(a, c));
    let alpha = tb.dot(tc).clamp(-1.0, 1.0).acos();
    let cos_c = a.dot(b);
    let ahat = xi1 * area;
    let (s, t) = (ahat - alpha).sin_cos();
    let u = t - alpha.cos();
    let v = s + alpha.sin() * cos_c;
    let q =
        (((v * t - u * s) * alpha.cos() - v) / ((v * s + u * t) * alpha.sin())).clamp(-1.0, 1.0);
    let chat = a * q + tangent(a, c) * (1.0 - q * q).max(0.0).sqrt();
    let z = 1.0 - xi2 * (1.0 - chat.dot(b));
    b * z + tangent(b, chat) * (1.0 - z * z).max(0.0).sqrt()
}

/// Mean kernel by uniform solid-angle sampling: `Omega/A * mean of f(w)`.
pub fn mc_solid_angle(
    g: &LightGeom<f64>,
    p: DVec3,
    n: DVec3,
    f: &Integrand,
    samples: usize,
    rng: &mut Rng,
) -> McEstimate {
    mc_solid_angle_weighted(g, p, n, f, None, samples, rng)
}

/// [`mc_solid_angle`] with each sample weighted by `weight(u, v)` of the
/// light point its direction hits.
pub fn mc_solid_angle_weighted(
    g: &LightGeom<f64>,
    p: DVec3,
    n: DVec3,
    f: &Integrand,
    weight: Weight,
    samples: usize,
    rng: &mut Rng,
) -> McEstimate {
    if g.shape != LightShape::Area {
        return mc_area_weighted(g, p, n, f, weight, samples, rng);
    }
    if g.height(V3::from_d(p)) <= 0.0 || samples == 0 {
        return McEstimate {
            mean: 0.0,
            stderr: 0.0,
        };
    }
    let w = g.corners().map(|q| (q.to_d() - p).normalize());
    let tris = [[w[0], w[1], w[2]], [w[0], w[2], w[3]]];
    let areas = tris.map(|t| triangle_solid_angle(t[0], t[1], t[2]));
    let omega = areas[0] + areas[1];
    if !(omega > 0.0) {
        return mc_area_weighted(g, p, n, f, weight, samples, rng);
    }
    let (nl, p0l) = (g.normal.to_d(), g.corner.to_d());
    let p0 = areas[0] / omega;
    let (mut s, mut s2) = (0.0, 0.0);
    for _ in 0..samples {
        let pick = rng.uniform();
        let (xi1, xi2) = (rng.uniform(), rng.uniform());
        let i = usize::from(pick >= p0);
        let t = tris[i];
        let dir = sample_spherical_triangle(t[0], t[1], t[2], areas[i], xi1, xi2);
        let mut k = f.at(dir, n) * omega / g.area;
        if let Some(w) = weight {
            // The plane hit along dir: p + dir t, t = nl.(P0 - p) / nl.dir.
            let q = p + dir * (nl.dot(p0l - p) / nl.dot(dir));
            let (u, v) = parallelogram_uv(g.edge1, g.edge2, V3::from_d(q) - g.corner);
            k *= w(u, v);
        }
        s += k;
        s2 += k * k;
    }
    finish(s, s2, samples)
}
