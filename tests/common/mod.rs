//! Shared test helpers: random light configurations and brute-force
//! reference integrands written from the definitions in docs/math.md, sharing no
//! code with the methods under test (only the nested quadrature routine).
#![allow(dead_code)]

use closedlight::rng::Rng;
use closedlight::shading::Emitter;
use closedlight::shading::quadrature::integrate_unit_square;
use glam::DVec3;

/// Where the light sits relative to the shading point's hemisphere.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Category {
    /// Anywhere above the horizon, facing `p`.
    Generic,
    /// Centre near the horizon plane: the light crosses it.
    Straddling,
    /// Entirely below the horizon: `E = S = 0`.
    BehindSurface,
    /// `p` behind the one-sided light: `E = S = 0`.
    FacingAway,
    /// An edge lies in the horizon plane (the light rests on the surface's tangent plane).
    Touching,
}

pub const CATEGORIES: [Category; 5] = [
    Category::Generic,
    Category::Straddling,
    Category::BehindSurface,
    Category::FacingAway,
    Category::Touching,
];

#[derive(Debug, Clone)]
pub struct Config {
    pub light: Emitter,
    pub p: DVec3,
    pub n: DVec3,
    pub r: DVec3,
    pub s: u32,
    pub category: Category,
}

fn orthonormal(n: DVec3) -> (DVec3, DVec3) {
    let a = if n.x.abs() < 0.9 { DVec3::X } else { DVec3::Y };
    let t = n.cross(a).normalize();
    (t, n.cross(t))
}

/// A random unit-ish parallelogram light whose centre is at `centre`, oriented
/// so that it faces `p` (or away from it when `away`).
pub fn light_at(rng: &mut Rng, centre: DVec3, p: DVec3, away: bool, area: f64) -> Emitter {
    loop {
        let mut nl = rng.unit_vector();
        let to_p = p - centre;
        if (nl.dot(to_p) > 0.0) == away {
            nl = -nl;
        }
        let (t, b) = orthonormal(nl);
        let ratio = rng.range(0.3, 3.0);
        let skew = if rng.uniform() < 0.3 {
            rng.range(-0.6, 0.6)
        } else {
            0.0
        };
        let (a1, a2) = ((area * ratio).sqrt(), (area / ratio).sqrt());
        let rot = rng.range(0.0, std::f64::consts::TAU);
        let (s, c) = rot.sin_cos();
        let u1 = t * c + b * s;
        let u2 = -t * s + b * c;
        let e1 = u1 * a1;
        let e2 = (u2 + u1 * skew) * a2;
        // keep e1 x e2 along nl
        let (e1, e2) = if e1.cross(e2).dot(nl) > 0.0 {
            (e1, e2)
        } else {
            (e2, e1)
        };
        let corner = centre - (e1 + e2) * 0.5;
        if let Ok(l) = Emitter::new(corner, e1, e2, [1.0, 0.5, 0.25]) {
            return l;
        }
    }
}

/// `count` configurations cycling through the categories, with
/// `d^2/A` log-uniform in `[0.5, 100]` and shininess mostly small.
pub fn configs(seed: u64, count: usize) -> Vec<Config> {
    let mut rng = Rng::new(seed);
    (0..count)
        .map(|i| {
            let category = CATEGORIES[i % CATEGORIES.len()];
            let p = DVec3::new(
                rng.range(-1.0, 1.0),
                rng.range(-1.0, 1.0),
                rng.range(-1.0, 1.0),
            );
            let n = rng.unit_vector();
            let area = rng.range(0.2, 2.0);
            let d2_over_a = (rng.range(0.5f64.ln(), 100f64.ln())).exp();
            let dist = (d2_over_a * area).sqrt();
            let (t, b) = orthonormal(n);
            let dir = match category {
                Category::Generic | Category::FacingAway => {
                    let mut d = rng.unit_vector();
                    if d.dot(n) < 0.0 {
                        d = -d;
                    }
                    d
                }
                Category::Straddling | Category::Touching => {
                    let phi = rng.range(0.0, std::f64::consts::TAU);
                    (t * phi.cos() + b * phi.sin() + n * rng.range(-0.15, 0.15)).normalize()
                }
                Category::BehindSurface => {
                    let mut d = rng.unit_vector();
                    if d.dot(n) > -0.3 {
                        d = (d - n * (d.dot(n) + 1.0)).normalize();
                    }
                    d
                }
            };
            let centre = p + dir * dist;
            let mut light = light_at(&mut rng, centre, p, category == Category::FacingAway, area);
            match category {
                Category::BehindSurface => {
                    // push the whole light below the horizon plane
                    let lowest = light_corners(&light)
                        .iter()
                        .map(|q| n.dot(*q - p))
                        .fold(f64::MIN, f64::max);
                    if lowest > 0.0 {
                        let shift = -n * (lowest + 0.01);
                        light = Emitter::new(
                            light.corner() + shift,
                            light.edge1(),
                            light.edge2(),
                            [1.0, 0.5, 0.25],
                        )
                        .unwrap();
                    }
                }
                Category::Touching => {
                    // make edge1 lie in the horizon plane through p: project the
                    // corner and edge1 onto it, keep edge2 as it is
                    let e1 = light.edge1() - n * n.dot(light.edge1());
                    let c = light.corner() - n * n.dot(light.corner() - p);
                    let mut e2 = light.edge2();
                    if n.dot(e2) < 0.0 {
                        e2 = -e2;
                    }
                    let (e1, e2) = if e1.cross(e2).dot(p - c) > 0.0 {
                        (e1, e2)
                    } else {
                        (e2, e1)
                    };
                    if let Ok(l) = Emitter::new(c, e1, e2, [1.0, 0.5, 0.25]) {
                        light = l;
                    }
                }
                _ => {}
            }
            let mut r = rng.unit_vector();
            if r.dot(n) < 0.0 {
                r = -r;
            }
            // Half of the lobes aim near the light, so S is not always tiny.
            if rng.uniform() < 0.5 {
                let c = light.corner() + (light.edge1() + light.edge2()) * 0.5;
                r = ((c - p).normalize() + rng.unit_vector() * 0.3).normalize();
            }
            let s = match rng.uniform() {
                x if x < 0.2 => rng.range(0.0, 4.0) as u32,
                x if x < 0.8 => rng.range(4.0, 40.0) as u32,
                _ => rng.range(40.0, 200.0) as u32,
            };
            Config {
                light,
                p,
                n,
                r,
                s,
                category,
            }
        })
        .collect()
}

pub fn light_corners(l: &Emitter) -> [DVec3; 4] {
    let c = l.corner();
    [c, c + l.edge1(), c + l.edge1() + l.edge2(), c + l.edge2()]
}

/// Point on the light at `(u, v)`, relative to `p`.
fn rel(l: &Emitter, p: DVec3, u: f64, v: f64) -> DVec3 {
    l.corner() + l.edge1() * u + l.edge2() * v - p
}

fn line(l: &Emitter, p: DVec3, m: DVec3) -> [f64; 3] {
    [m.dot(l.corner() - p), m.dot(l.edge1()), m.dot(l.edge2())]
}

/// Relative tolerance requested of the reference quadrature.
pub const QUAD_TOL: f64 = 1e-12;

/// Exact mean kernel of `E`: integral over `[0,1]^2` of `max(0, n.w) h / r^3`.
pub fn ref_lambert_exact(c: &Config) -> f64 {
    let (l, p, n) = (&c.light, c.p, c.n);
    let f = |u: f64, v: f64| {
        let x = rel(l, p, u, v);
        let r = x.length();
        let h = -l.normal().dot(x);
        if h <= 0.0 {
            0.0
        } else {
            (n.dot(x) / r).max(0.0) * h / (r * r * r)
        }
    };
    integrate_unit_square(&f, &[line(l, p, n)], QUAD_TOL, floor(c))
}

/// Exact mean kernel of `S`: `max(0, R.w)^s [n.w >= 0] h / r^3`.
pub fn ref_phong_exact(c: &Config) -> f64 {
    ref_phong_real(c, c.s as f64)
}

/// [`ref_phong_exact`] at a real shininess `s` (the config's is ignored).
pub fn ref_phong_real(c: &Config, s: f64) -> f64 {
    let (l, p, n, rr) = (&c.light, c.p, c.n, c.r);
    let f = |u: f64, v: f64| {
        let x = rel(l, p, u, v);
        let r = x.length();
        let h = -l.normal().dot(x);
        // The horizon test allows rounding-level negatives so that a light
        // edge lying in the horizon plane is inside consistently, not noisily.
        if h <= 0.0 || n.dot(x) < -1e-14 * r {
            return 0.0;
        }
        // s = 0: the constant lobe over the hemisphere R.w >= 0.
        let cr = rr.dot(x) / r;
        if cr < 0.0 {
            return 0.0;
        }
        (if s == 0.0 { 1.0 } else { cr.powf(s) }) * h / (r * r * r)
    };
    integrate_unit_square(&f, &[line(l, p, n), line(l, p, rr)], QUAD_TOL, floor(c))
}

/// `phong-ltc`'s own integrand by quadrature (docs/math.md section 16):
/// `N D_ltc(w) h / r^3` over the light, the node looked up at `c.s` and
/// `n.R`, `D_ltc` in the shading frame `phong_ltc` builds (`x` toward
/// `R`; an arbitrary tangent when `R` is along `n`), without the horizon
/// clip (the LTC's own support ends where `(M^-1 w).z = 0`).
pub fn ref_phong_ltc(c: &Config) -> f64 {
    use closedlight::shading::ltc::{ltc_density, table};
    let (l, p, n, rr) = (&c.light, c.p, c.n, c.r);
    let m = table().lookup(c.s as f64, n.dot(rr));
    let mut t1 = rr - n * n.dot(rr);
    if t1.length() < 1e-6 {
        let a = if n.x.abs() < 0.9 { DVec3::X } else { DVec3::Y };
        t1 = a - n * n.dot(a);
    }
    let t1 = t1.normalize();
    let t2 = n.cross(t1);
    let f = |u: f64, v: f64| {
        let x = rel(l, p, u, v);
        let r = x.length();
        let h = -l.normal().dot(x);
        if h <= 0.0 {
            return 0.0;
        }
        let w = x / r;
        m.norm * ltc_density(&m, [t1.dot(w), t2.dot(w), n.dot(w)]) * h / (r * r * r)
    };
    // The kink where (M^-1 w).z = 0: a plane through p.
    let k = t1 * m.m20 + n * m.m22;
    integrate_unit_square(&f, &[line(l, p, k)], QUAD_TOL, floor(c))
}

/// `d^2` of the paper's model, written from its definition.
pub fn ref_d2(l: &Emitter, p: DVec3, mean: bool) -> f64 {
    let c = l.corner() + (l.edge1() + l.edge2()) * 0.5;
    let d2 = (c - p).length_squared();
    if mean {
        // mean of |q - p|^2 over the light, by quadrature
        integrate_unit_square(&|u, v| rel(l, p, u, v).length_squared(), &[], 1e-14, 0.0)
    } else {
        d2
    }
}

/// The paper's Lambert integrand: `h/d^4 max(0, n.(q - p))`.
pub fn ref_lambert_paper(c: &Config, mean: bool) -> f64 {
    let (l, p, n) = (&c.light, c.p, c.n);
    let h = l.normal().dot(p - l.corner());
    if h <= 0.0 {
        return 0.0;
    }
    let d2 = ref_d2(l, p, mean);
    let f = |u: f64, v: f64| h / (d2 * d2) * n.dot(rel(l, p, u, v)).max(0.0);
    integrate_unit_square(&f, &[line(l, p, n)], QUAD_TOL, floor(c))
}

/// The paper's Phong integrand: `h/d^(s+3) max(0, R.(q - p))^s [n.(q-p) >= 0]`.
pub fn ref_phong_paper(c: &Config, mean: bool) -> f64 {
    let (l, p, n, rr, s) = (&c.light, c.p, c.n, c.r, c.s as f64);
    let h = l.normal().dot(p - l.corner());
    if h <= 0.0 {
        return 0.0;
    }
    let d = ref_d2(l, p, mean).sqrt();
    let f = |u: f64, v: f64| {
        let x = rel(l, p, u, v);
        if n.dot(x) < -1e-14 * x.length() {
            return 0.0;
        }
        let z = rr.dot(x) / d;
        if z < 0.0 {
            return 0.0;
        }
        h / (d * d * d) * if s == 0.0 { 1.0 } else { z.powf(s) }
    };
    integrate_unit_square(&f, &[line(l, p, n), line(l, p, rr)], QUAD_TOL, floor(c))
}

/// Upper bound of any mean kernel here: the unclipped `integral h / r^3`
/// (solid angle over area), the scale for absolute floors.
pub fn ref_scale(c: &Config) -> f64 {
    let (l, p) = (&c.light, c.p);
    let f = |u: f64, v: f64| {
        let x = rel(l, p, u, v);
        let r = x.length();
        (-l.normal().dot(x)).abs() / (r * r * r)
    };
    integrate_unit_square(&f, &[], 1e-8, 0.0)
}

/// Absolute accuracy asked of the reference quadrature: 1e-14 of the light's
/// unclipped solid angle per area (100x below the tests' floor).
pub fn floor(c: &Config) -> f64 {
    1e-14 * ref_scale(c)
}

/// `f(w)` of the exact integrands (`lobe`: `S`, else `E`) and the area-measure
/// factor `h/r^3` at `(u, v)`; `None` where the light does not contribute.
pub fn direction_terms(c: &Config, lobe: bool, u: f64, v: f64) -> Option<(f64, f64)> {
    let l = &c.light;
    let x = rel(l, c.p, u, v);
    let r = x.length();
    let h = -l.normal().dot(x);
    if h <= 0.0 || c.n.dot(x) < -1e-14 * r {
        return None;
    }
    let f = if lobe {
        let cr = c.r.dot(x) / r;
        if cr < 0.0 {
            return None;
        }
        if c.s == 0 { 1.0 } else { cr.powf(c.s as f64) }
    } else {
        (c.n.dot(x) / r).max(0.0)
    };
    Some((f, h / (r * r * r)))
}

/// Integral over the square of `g(f, h/r^3)` with the right break lines.
/// `abs_floor` as in `integrate_unit_square` (the integrand's rounding noise).
pub fn integrate_terms(c: &Config, lobe: bool, abs_floor: f64, g: impl Fn(f64, f64) -> f64) -> f64 {
    let (l, p) = (&c.light, c.p);
    let mut lines = vec![line(l, p, c.n)];
    if lobe {
        lines.push(line(l, p, c.r));
    }
    let f = |u: f64, v: f64| direction_terms(c, lobe, u, v).map_or(0.0, |(f, k)| g(f, k));
    integrate_unit_square(&f, &lines, QUAD_TOL, abs_floor)
}
