//! The LTC fitter behind `closedlight fit-ltc` (docs/math.md section 16):
//! per table node, Nelder-Mead on Heitz et al.'s L3 error between the
//! normalised lobe and `D_ltc`, estimated by multiple importance sampling
//! of both. Evaluation ([`super::ltc`]) only reads the table it writes.

use super::ltc::{NS, NT, Node, Table, lobe_norm, norm3, s_of, theta_of};
use std::f64::consts::PI;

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
