//! `closedlight report env-error`: irradiance error of every environment
//! method against the exact texel sum over the cube (`env-reference`: the
//! method's own error) and over the source equirect
//! (`env-reference-source`: what the user sees, the cube's resampling
//! included), with CPU time per normal, on real maps.

use super::ReportError;
use crate::env::cache::Cache;
use crate::env::{EnvSource, Environment};
use crate::rng::Rng;
use crate::technique::EnvMethod;
use glam::DVec3;
use std::io::Write;
use std::path::PathBuf;
use std::time::Instant;

/// The methods of the table, in order.
pub fn table_methods() -> Vec<EnvMethod> {
    crate::methods::ENV_METHODS
        .iter()
        .flat_map(|e| {
            e.report.iter().map(move |p| {
                crate::methods::spell(e, *p)
                    .parse()
                    .expect("registry names parse")
            })
        })
        .collect()
}

/// Relative RMS `sqrt(sum |x - r|^2 / sum |r|^2)` over normals and channels,
/// and the largest per-channel relative error where `r` exceeds 1e-3 of
/// the mean reference.
pub fn error_stats(got: &[[f64; 3]], reference: &[[f64; 3]]) -> (f64, f64) {
    let (mut num, mut den) = (0.0, 0.0);
    let mean = reference.iter().flatten().sum::<f64>() / (3 * reference.len()).max(1) as f64;
    let mut max_rel: f64 = 0.0;
    for (x, r) in got.iter().zip(reference) {
        for ch in 0..3 {
            num += (x[ch] - r[ch]).powi(2);
            den += r[ch] * r[ch];
            if r[ch] > 1e-3 * mean {
                max_rel = max_rel.max((x[ch] - r[ch]).abs() / r[ch]);
            }
        }
    }
    ((num / den).sqrt(), max_rel)
}

/// `count` seeded uniform random unit normals.
pub fn random_normals(count: usize, seed: u64) -> Vec<DVec3> {
    let mut rng = Rng::new(seed);
    (0..count).map(|_| rng.unit_vector()).collect()
}

/// The table for each map in `maps`.
pub fn env_error_table(
    maps: &[PathBuf],
    count: usize,
    cube_size: usize,
    out: &mut dyn Write,
) -> Result<(), ReportError> {
    let normals = random_normals(count, 0xe4f1);
    for path in maps {
        let env = Environment::load(
            &EnvSource::Equirect(path.clone()),
            cube_size,
            Cache::from_env(),
            &mut |_, _, _| {},
        )?;
        let t0 = Instant::now();
        let reference: Vec<[f64; 3]> = normals.iter().map(|&n| env.reference(n)).collect();
        let ref_us = t0.elapsed().as_secs_f64() * 1e6 / count as f64;
        let source = env.prepare(EnvMethod::ReferenceSource)?;
        let t0 = Instant::now();
        let source_ref: Vec<[f64; 3]> = normals
            .iter()
            .map(|&n| source.eval_unit(n, 0).rgb)
            .collect();
        let source_us = t0.elapsed().as_secs_f64() * 1e6 / count as f64;
        let (resample_rms, resample_max) = error_stats(&reference, &source_ref);
        writeln!(
            out,
            "\n## {}: irradiance error vs env-reference (the cube) and env-reference-source (the map), {count} random normals, cube {cube_size}^2 per face\n",
            path.display()
        )?;
        writeln!(
            out,
            "env-reference: {ref_us:.1} us per normal; env-reference-source: {source_us:.1} us per normal; the cube's resampling error (env-reference vs env-reference-source): rel. RMS {resample_rms:.2e}, max rel. {resample_max:.2e}\n"
        )?;
        writeln!(
            out,
            "| method | rel. RMS vs cube | max rel. vs cube | rel. RMS vs map | max rel. vs map | us/normal | time vs reference |"
        )?;
        writeln!(out, "|---|---|---|---|---|---|---|")?;
        for method in table_methods() {
            if let Err(e) = env.budget_choice(method) {
                writeln!(out, "| {method} | refused: {e} | | | | | |")?;
                continue;
            }
            let prepared = env.prepare(method)?;
            let t0 = Instant::now();
            let got: Vec<[f64; 3]> = normals
                .iter()
                .enumerate()
                .map(|(i, &n)| prepared.eval_unit(n, i as u64).rgb)
                .collect();
            let us = t0.elapsed().as_secs_f64() * 1e6 / count as f64;
            let (rms, max) = error_stats(&got, &reference);
            let (srms, smax) = error_stats(&got, &source_ref);
            writeln!(
                out,
                "| {method} | {rms:.2e} | {max:.2e} | {srms:.2e} | {smax:.2e} | {us:.2} | {:.3} |",
                us / ref_us
            )?;
        }
        dct_auto_table(&env, &normals, &reference, out)?;
    }
    Ok(())
}

/// The budgeted methods' choices on one map (docs/math.md section 5.5):
/// at each budget, `env-dct-auto`'s truncation per face beside the
/// uniform `env-dct:K` it starts from, and `env-auto`'s method; each with
/// the error measured on the budget normals (what chose it) and on this
/// table's random normals (an independent check), both relative to the
/// mean irradiance, the budget's unit.
fn dct_auto_table(
    env: &Environment,
    normals: &[glam::DVec3],
    reference: &[[f64; 3]],
    out: &mut dyn Write,
) -> Result<(), ReportError> {
    let ebar = env.mean_irradiance();
    let worst = |method: EnvMethod| -> Result<f64, ReportError> {
        let prepared = env.prepare(method)?;
        let mut w = 0.0f64;
        for (i, &n) in normals.iter().enumerate() {
            let e = prepared.eval_unit(n, i as u64).rgb;
            for ch in 0..3 {
                w = w.max((e[ch] - reference[i][ch]).abs() / ebar[ch].max(f64::MIN_POSITIVE));
            }
        }
        Ok(w)
    };
    let m = env.cube.size;
    writeln!(
        out,
        "\nError budgets (errors / mean irradiance; measured: on the {} budget normals, which chose; check: on the random normals above). env-dct:{m}, every coefficient: measured {:.2e}\n",
        crate::technique::env::budget::BUDGET_NORMALS,
        env.measured_error(EnvMethod::Dct(m))?
    )?;
    writeln!(
        out,
        "| EPS | env-dct-auto K per face (+X -X +Y -Y +Z -Z) | measured | check | chord terms vs env-dct:K | env-dct:K (uniform) measured | env-auto renders as | measured | check |"
    )?;
    writeln!(out, "|---|---|---|---|---|---|---|---|---|")?;
    for p in [2usize, 3, 4] {
        let dct = match env.dct_auto_choice(p) {
            Ok(c) => format!(
                "{:?} | {:.2e} | {:.2e} | {} vs {} | env-dct:{}: {:.2e}",
                c.ks,
                c.error,
                worst(EnvMethod::DctAuto(p))?,
                c.ks.iter().map(|k| k * k).sum::<usize>(),
                6 * c.uniform_k * c.uniform_k,
                c.uniform_k,
                c.uniform_error
            ),
            Err(_) => "none meets it | - | - | - | -".to_string(),
        };
        let auto = match env.auto_choice(p) {
            Ok(c) => format!(
                "{} | {:.2e} | {:.2e}",
                c.method,
                c.error,
                worst(EnvMethod::Auto(p))?
            ),
            Err(_) => "none meets it | - | -".to_string(),
        };
        writeln!(out, "| 1e-{p} | {dct} | {auto} |")?;
    }
    Ok(())
}
