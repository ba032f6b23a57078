//! Error budgets measured on the map (docs/math.md section 5.5):
//! `env-dct-auto:EPS` (the DCT truncated per face) and `env-auto:EPS` (the
//! cheapest environment method and parameter). Both are chosen at
//! precompute from errors measured against `env-reference` on
//! [`BUDGET_NORMALS`] normals spread evenly over the sphere, in the
//! budget's unit: the worst over normals and channels of
//! `|E(n) - E_ref(n)| / Ebar`, `Ebar` the map's mean irradiance per channel.
//! The measurements and the choices are cached with the map's other
//! precomputation.

use super::EnvMethod;
use crate::env::{EnvError, Environment};
use crate::shading::env_dct::{DctTables, face_dct_sum, face_exact_part, face_linear_factor};
use glam::DVec3;
use std::sync::Arc;

/// How many normals the budgets are measured on (a Fibonacci sphere:
/// neighbours about 3.2 degrees apart).
pub const BUDGET_NORMALS: usize = 4096;

/// The share of a budget the measured error may take: the rest covers the
/// error between the budget normals, which a choice does not see
/// (`tests/env_core.rs` checks the budget itself on 20,000 random normals).
pub const MEASURED_SHARE: f64 = 0.8;

/// The `K` each face of `env-dct-auto` may take: every `K <= 16` (what
/// `env-dct:K` takes on the GPU), then coarser steps up to the cube's `M`.
const DCT_AUTO_KS: &[usize] = &[
    1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 20, 24, 32, 48, 64, 96, 128,
];

/// The irradiance map sizes `env-auto` tries, smallest first.
const AUTO_MAP_SIZES: &[usize] = &[8, 16, 32, 64, 128, 256];

/// [`BUDGET_NORMALS`] unit normals on a Fibonacci sphere (deterministic).
pub fn budget_normals() -> Vec<DVec3> {
    let n = BUDGET_NORMALS;
    let golden = std::f64::consts::PI * (3.0 - 5f64.sqrt());
    (0..n)
        .map(|i| {
            let z = 1.0 - (2 * i + 1) as f64 / n as f64;
            let r = (1.0 - z * z).max(0.0).sqrt();
            let phi = golden * i as f64;
            DVec3::new(r * phi.cos(), r * phi.sin(), z)
        })
        .collect()
}

/// `f` at every budget normal, spread over the machine's threads.
fn over_normals<T: Send + Clone + Default>(
    normals: &[DVec3],
    f: impl Fn(DVec3) -> T + Sync,
) -> Vec<T> {
    let threads = std::thread::available_parallelism()
        .map_or(1, |n| n.get())
        .min(16);
    let chunk = normals.len().div_ceil(threads).max(1);
    let mut out = vec![T::default(); normals.len()];
    std::thread::scope(|scope| {
        for (part, ns) in out.chunks_mut(chunk).zip(normals.chunks(chunk)) {
            let f = &f;
            scope.spawn(move || {
                for (o, &n) in part.iter_mut().zip(ns) {
                    *o = f(n);
                }
            });
        }
    });
    out
}

/// `env-dct-auto:EPS`'s choice on one map.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DctAutoChoice {
    /// The residual's truncation per face (+X -X +Y -Y +Z -Z).
    pub ks: [usize; 6],
    /// Its measured error (the budget's unit).
    pub error: f64,
    /// The smallest `K` for which `env-dct:K` (every face `K`) meets the
    /// budget, where the choice starts, and that `K`'s measured error.
    pub uniform_k: usize,
    pub uniform_error: f64,
}

/// `env-auto:EPS`'s choice on one map.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AutoChoice {
    /// The method it renders as.
    pub method: EnvMethod,
    /// Its measured error (the budget's unit).
    pub error: f64,
}

/// `env-auto`'s estimate of a method's lighting-pass cost, in ms at
/// 1024x1024 on lavapipe: fits to one `report gpu-timings` run
/// (docs/reports.md: irradiance map 42.75 ms; `sh:2` 57.7, `sh:8` 183.2;
/// `dct:1` 127.3, `dct:4` 319.8, `dct:8` 622.4). Only the order matters.
pub fn cost_estimate(m: EnvMethod, dct_k: usize) -> f64 {
    match m {
        EnvMethod::IrradianceMap(_) => 42.75,
        EnvMethod::Sh(l) => 42.0 + 1.74 * ((l + 1) * (l + 1)) as f64,
        _ => {
            let k = dct_k as f64;
            69.0 + 56.4 * k + 1.6 * k * k
        }
    }
}

/// What the measured error may reach under the budget `1e-P`.
fn budget(p: usize) -> f64 {
    MEASURED_SHARE * 10f64.powi(-(p as i32))
}

impl Environment {
    /// `env-reference` at every budget normal (cached with the map).
    pub fn budget_reference(&self) -> Result<Arc<Vec<[f64; 3]>>, EnvError> {
        self.derived("budget-reference", Some(BUDGET_NORMALS), |_| {
            Ok(over_normals(&budget_normals(), |n| self.reference(n)))
        })
    }

    /// The worst of `|E_m(n) - E_ref(n)| / Ebar` over the budget normals and
    /// the channels: the error `m` is chosen by in a budget (cached with the
    /// map).
    pub fn measured_error(&self, m: EnvMethod) -> Result<f64, EnvError> {
        let key = format!("measured-{}", m.to_string().replace(':', "_"));
        let v = self.derived(&key, Some(1), |_| {
            let reference = self.budget_reference()?;
            let normals = budget_normals();
            let prepared = self.prepare_at(m, &normals)?;
            let got = over_normals(&normals, |n| prepared.eval_unit(n, 0).rgb);
            Ok(vec![[self.relative_worst(&got, &reference), 0.0, 0.0]])
        })?;
        Ok(v[0][0])
    }

    /// The worst of `|got - reference| / Ebar` over normals and channels.
    fn relative_worst(&self, got: &[[f64; 3]], reference: &[[f64; 3]]) -> f64 {
        let ebar = self.mean_irradiance().map(|e| e.max(f64::MIN_POSITIVE));
        got.iter()
            .zip(reference)
            .flat_map(|(x, r)| (0..3).map(move |ch| (x[ch] - r[ch]).abs() / ebar[ch]))
            .fold(0.0, f64::max)
    }

    /// `env-dct-auto:1e-P`'s choice (docs/math.md section 5.5), cached with
    /// the map; an error where no truncation up to `M` meets the budget.
    pub fn dct_auto_choice(&self, p: usize) -> Result<DctAutoChoice, EnvError> {
        // The key names the share: a choice made under another is not read.
        let key = format!("dct-auto-1e-{p}-share-{MEASURED_SHARE}");
        let v = self.derived(&key, Some(3), |_| {
            let c = self.choose_dct_auto(budget(p))?;
            let f = |k: usize| k as f64;
            Ok(vec![
                [f(c.ks[0]), f(c.ks[1]), f(c.ks[2])],
                [f(c.ks[3]), f(c.ks[4]), f(c.ks[5])],
                [c.error, f(c.uniform_k), c.uniform_error],
            ])
        })?;
        let k = |x: f64| x.round() as usize;
        Ok(DctAutoChoice {
            ks: [
                k(v[0][0]),
                k(v[0][1]),
                k(v[0][2]),
                k(v[1][0]),
                k(v[1][1]),
                k(v[1][2]),
            ],
            error: v[2][0],
            uniform_k: k(v[2][1]),
            uniform_error: v[2][2],
        })
    }

    /// `env-dct-auto:1e-P`'s tables.
    pub fn dct_auto_tables(&self, p: usize) -> Result<DctTables, EnvError> {
        Ok(DctTables::per_face(
            &self.residual_dct,
            self.dct_auto_choice(p)?.ks,
        ))
    }

    /// The error of `env-dct` at a budget normal splits by face: the parts
    /// that need no truncation minus the reference, `a(n)`, plus each cut
    /// face's truncated residual `r_f(n; K_f)`. Measured once for every `K`
    /// of [`DCT_AUTO_KS`] up to `M`; then the smallest uniform `K` that
    /// meets `eps`, then faces lowered one step at a time (the step that
    /// saves most chord terms, `K^2`, first) while the budget holds.
    fn choose_dct_auto(&self, eps: f64) -> Result<DctAutoChoice, EnvError> {
        let m = self.residual_dct.k;
        let ks: Vec<usize> = DCT_AUTO_KS.iter().copied().filter(|&k| k <= m).collect();
        let reference = self.budget_reference()?;
        let nk = ks.len();
        // Per normal: a(n), then r_f(n; K) at index 1 + f nk + ki; the same
        // for every budget, so made once per map and process.
        let stride = 1 + 6 * nk;
        let flat = self.derived("dct-auto-parts", None, |_| {
            let tables: Vec<DctTables> = ks
                .iter()
                .map(|&k| DctTables::per_face(&self.residual_dct, [k; 6]))
                .collect();
            let rows = over_normals(&budget_normals(), |n| {
                let mut row = vec![[0.0; 3]; stride];
                for f in 0..6 {
                    let (part, cut) = face_exact_part(n, f, &self.exact);
                    for ch in 0..3 {
                        row[0][ch] += part[ch];
                    }
                    if cut {
                        let l = face_linear_factor(f, n);
                        for (ki, t) in tables.iter().enumerate() {
                            row[1 + f * nk + ki] = face_dct_sum(l, &t.faces[f]).map(|v| 4.0 * v);
                        }
                    }
                }
                row
            });
            Ok(rows.into_iter().flatten().collect())
        })?;
        let parts: Vec<&[[f64; 3]]> = flat.chunks(stride).collect();
        let ebar = self.mean_irradiance().map(|e| e.max(f64::MIN_POSITIVE));
        let error = |config: &[usize; 6]| -> f64 {
            let mut worst = 0.0f64;
            for (row, r) in parts.iter().zip(reference.iter()) {
                for ch in 0..3 {
                    let mut e = row[0][ch] - r[ch];
                    for (f, &ki) in config.iter().enumerate() {
                        e += row[1 + f * nk + ki][ch];
                    }
                    worst = worst.max(e.abs() / ebar[ch]);
                }
            }
            worst
        };
        let Some((uniform, uniform_error)) = (0..nk)
            .map(|ki| (ki, error(&[ki; 6])))
            .find(|&(_, e)| e <= eps)
        else {
            return Err(EnvError::Invalid(format!(
                "env-dct-auto: no truncation meets {:.0e} on this map (env-dct:{m}, every coefficient, measures {:.2e} of the mean irradiance; the budget allows {MEASURED_SHARE} of itself on the measured normals)",
                eps / MEASURED_SHARE,
                error(&[nk - 1; 6])
            )));
        };
        let mut config = [uniform; 6];
        let mut current = uniform_error;
        loop {
            let best = (0..6)
                .filter(|&f| config[f] > 0)
                .map(|f| {
                    let mut c = config;
                    c[f] -= 1;
                    let saving = ks[config[f]].pow(2) - ks[c[f]].pow(2);
                    (saving, c, error(&c))
                })
                .filter(|t| t.2 <= eps)
                .max_by_key(|t| t.0);
            match best {
                Some((_, c, e)) => {
                    config = c;
                    current = e;
                }
                None => break,
            }
        }
        Ok(DctAutoChoice {
            ks: config.map(|ki| ks[ki]),
            error: current,
            uniform_k: ks[uniform],
            uniform_error,
        })
    }

    /// `env-auto:1e-P`'s choice (docs/math.md section 5.5): of the
    /// irradiance maps (sizes 8 to 256), SH orders 0 to 8 and
    /// `env-dct-auto` at the same budget, in the order of
    /// [`cost_estimate`], the first whose measured error meets the budget;
    /// an error where none does.
    pub fn auto_choice(&self, p: usize) -> Result<AutoChoice, EnvError> {
        let eps = budget(p);
        let mut candidates: Vec<(f64, EnvMethod)> = AUTO_MAP_SIZES
            .iter()
            .map(|&r| EnvMethod::IrradianceMap(r))
            .chain((0..=8).map(EnvMethod::Sh))
            .map(|m| (cost_estimate(m, 0), m))
            .collect();
        // env-dct-auto enters at env-dct:1's cost, its cheapest form.
        candidates.push((
            cost_estimate(EnvMethod::DctAuto(p), 1),
            EnvMethod::DctAuto(p),
        ));
        candidates.sort_by(|a, b| a.0.total_cmp(&b.0));
        let mut tried = Vec::new();
        for (_, m) in candidates {
            if let EnvMethod::DctAuto(_) = m {
                if let Ok(c) = self.dct_auto_choice(p) {
                    return Ok(AutoChoice {
                        method: m,
                        error: c.error,
                    });
                }
                tried.push(format!("{m}: none"));
                continue;
            }
            let e = self.measured_error(m)?;
            if e <= eps {
                return Ok(AutoChoice {
                    method: m,
                    error: e,
                });
            }
            tried.push(format!("{m}: {e:.1e}"));
        }
        Err(EnvError::Invalid(format!(
            "env-auto:1e-{p}: no environment method meets this budget on this map (measured, of the mean irradiance, against {MEASURED_SHARE} of it: {})",
            tried.join(", ")
        )))
    }

    /// What a budgeted method chose on this map, in words (`as
    /// env-irradiance-map:64`, `K [13, 14, 1, 3, 8, 1]`); `None` for a
    /// method without a budget; an error where the budget is refused.
    pub fn budget_choice(&self, m: EnvMethod) -> Result<Option<String>, EnvError> {
        Ok(match m {
            EnvMethod::Auto(p) => Some(format!("as {}", self.auto_choice(p)?.method)),
            EnvMethod::DctAuto(p) => Some(format!("K {:?}", self.dct_auto_choice(p)?.ks)),
            _ => None,
        })
    }

    /// The method `m` renders as on this map: `env-auto`'s choice, else `m`.
    pub fn resolve(&self, m: EnvMethod) -> Result<EnvMethod, EnvError> {
        match m {
            EnvMethod::Auto(p) => Ok(self.auto_choice(p)?.method),
            m => Ok(m),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn budget_normals_are_unit_and_even() {
        let ns = budget_normals();
        assert_eq!(ns.len(), BUDGET_NORMALS);
        for n in &ns {
            assert!((n.length() - 1.0).abs() < 1e-12);
        }
        // Even: every octant holds 1/8 of them within 1%, and the largest
        // gap (the farthest any direction is from its nearest normal, over
        // random directions) is below 2.5 degrees.
        for oct in 0..8 {
            let s = |b: usize| if oct & b != 0 { 1.0 } else { -1.0 };
            let count = ns
                .iter()
                .filter(|n| n.x * s(1) > 0.0 && n.y * s(2) > 0.0 && n.z * s(4) > 0.0)
                .count();
            assert!((count as f64 - 512.0).abs() < 6.0, "octant {oct}: {count}");
        }
        let mut rng = crate::rng::Rng::new(3);
        let worst = (0..500)
            .map(|_| {
                let d = rng.unit_vector();
                ns.iter().map(|n| n.dot(d)).fold(-1.0, f64::max).acos()
            })
            .fold(0.0, f64::max);
        assert!(worst.to_degrees() < 2.5, "{}", worst.to_degrees());
    }
}
