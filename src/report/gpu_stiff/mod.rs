//! `closedlight report gpu-stiff`: every GPU closed form evaluated by the
//! lighting shader (the probe of `eval --gpu`, [`crate::render::probe`]) on
//! stiff and random inputs, against its own f64 twin fed the same f32
//! inputs, so that the table measures the shader's arithmetic and not the
//! method's approximation or the rounding of its inputs.
//!
//! Per method and regime: the worst and median relative error, the worst
//! error relative to `max(|ref|, peak/200)` (`peak`: the same light seen
//! head-on, the map's largest irradiance on the 26 cube directions, or for
//! a glossy method its largest `S_env` with `R = n` there), so
//! that 2e-4 on it means "within 2e-4 relative, or within 1e-6 of the
//! peak", and the counts of NaN, Inf and negative outputs.
//!
//! One file per kind: [`area`], [`textured`], [`env`] (irradiance from a
//! map) and [`lobe`] (glossy light from a map); the light configurations
//! of the area regimes are [`crate::shading::cases`]'s.

use super::ReportError;
use crate::render::Renderer;
use crate::render::probe::{ProbeInput, ProbeMethod, ProbeRect};
use crate::technique::Case;
use std::io::Write;

mod area;
mod env;
mod lobe;
mod textured;

pub use area::{area_methods, area_rows};
pub use env::{env_maps, env_normals, env_rows};
pub use lobe::{lobe_regimes, lobe_rows};
pub use textured::{textured_regimes, textured_rows, textured_textures};

/// One row: a method on one regime's cases.
#[derive(Clone, Debug, serde::Serialize)]
pub struct StiffRow {
    pub method: String,
    pub regime: String,
    pub cases: usize,
    /// Worst and median of |gpu - ref| / |ref| (ref = 0: 0 if gpu = 0, else inf).
    pub worst_rel: f64,
    pub median_rel: f64,
    /// Worst |gpu - ref| / max(|ref|, peak / 200).
    pub worst_bounded: f64,
    /// The case of the worst bounded error.
    pub worst_case: String,
    pub nan: usize,
    pub inf: usize,
    pub negative: usize,
    /// Cases whose f64 value is past f32's range (the shader saturates
    /// them at 3e38; left out of the errors).
    pub saturated: usize,
}

fn rel(x: f64, r: f64) -> f64 {
    if r == 0.0 {
        if x == 0.0 { 0.0 } else { f64::INFINITY }
    } else {
        (x - r).abs() / r.abs()
    }
}

/// Collects one row from (gpu, reference, peak, case name) tuples.
fn row(method: &str, regime: &str, values: &[(f64, f64, f64, String)]) -> StiffRow {
    let mut rels: Vec<f64> = Vec::new();
    let (mut nan, mut inf, mut negative, mut saturated) = (0, 0, 0, 0);
    let mut worst_bounded = 0.0;
    let mut worst_case = String::new();
    for (g, r, peak, name) in values {
        if g.is_nan() {
            nan += 1;
        } else if g.is_infinite() {
            inf += 1;
        } else if *g < 0.0 {
            negative += 1;
        }
        if r.abs() > f32::MAX as f64 {
            saturated += 1;
            continue;
        }
        // A value below f32's range is right as 0.
        let r = &if (*r as f32) == 0.0 && *g == 0.0 {
            0.0
        } else {
            *r
        };
        rels.push(if g.is_finite() { rel(*g, *r) } else { f64::NAN });
        let b = if g.is_finite() {
            (g - r).abs() / r.abs().max(peak / 200.0)
        } else {
            f64::INFINITY
        };
        let b = if b.is_nan() { 0.0 } else { b };
        if worst_case.is_empty() || b > worst_bounded {
            worst_bounded = b;
            worst_case = name.clone();
        }
    }
    let mut finite: Vec<f64> = rels.iter().copied().filter(|e| !e.is_nan()).collect();
    finite.sort_by(f64::total_cmp);
    StiffRow {
        method: method.into(),
        regime: regime.into(),
        cases: values.len(),
        worst_rel: finite.last().copied().unwrap_or(f64::NAN),
        median_rel: finite.get(finite.len() / 2).copied().unwrap_or(f64::NAN),
        worst_bounded,
        worst_case,
        nan,
        inf,
        negative,
        saturated,
    }
}

/// The probe's inputs of `cases`: each light at unit radiance.
fn probe_inputs(cases: &[Case]) -> Vec<ProbeInput> {
    cases
        .iter()
        .map(|c| ProbeInput {
            p: c.p,
            n: c.n,
            r: c.r,
            shininess: c.s as f64,
            light: Some(ProbeRect {
                corner: c.light.corner(),
                edge1: c.light.edge1(),
                edge2: c.light.edge2(),
                radiance: [1.0; 3],
            }),
        })
        .collect()
}

/// `renderer.probe` of `method` on every group of inputs in one frame
/// (one submission per method and map, not per regime), the values split
/// back by group.
fn probe_groups(
    renderer: &mut Renderer,
    method: ProbeMethod,
    groups: &[Vec<ProbeInput>],
) -> Result<Vec<Vec<[f32; 3]>>, ReportError> {
    let all: Vec<ProbeInput> = groups.iter().flatten().copied().collect();
    let mut values = renderer.probe(method, &all, 1)?.values.into_iter();
    Ok(groups
        .iter()
        .map(|g| values.by_ref().take(g.len()).collect())
        .collect())
}

/// `gpu(i)` for every job on this thread (the renderer's) while `cpu(i)`
/// runs for every job on a second one: lavapipe compiles each new shader
/// variant on one core, and the f64 twins need none of its output, so the
/// two overlap. Both in job order; the first error of either is returned.
fn overlapped<G, C: Send>(
    jobs: usize,
    mut gpu: impl FnMut(usize) -> Result<G, ReportError>,
    cpu: impl Fn(usize) -> C + Sync,
) -> Result<Vec<(G, C)>, ReportError> {
    std::thread::scope(|scope| {
        let twins = scope.spawn(|| (0..jobs).map(&cpu).collect::<Vec<C>>());
        let outs: Result<Vec<G>, ReportError> = (0..jobs).map(&mut gpu).collect();
        let twins = twins.join().expect("the twins' thread");
        Ok(outs?.into_iter().zip(twins).collect())
    })
}

/// Runs the sweep on a fresh device (validation as asked) and prints it as
/// Markdown (per method, its worst regime first) or JSON lines.
pub fn gpu_stiff_table(
    json: bool,
    validation: bool,
    out: &mut dyn Write,
) -> Result<(), ReportError> {
    let (gpu, mut renderer) = crate::report::device(validation)?;
    let mut rows = area_rows(&mut renderer)?;
    rows.extend(textured_rows(&mut renderer)?);
    let maps = env_maps(crate::env::cache::Cache::from_env())?;
    rows.extend(env_rows(&mut renderer, &maps, 200)?);
    rows.extend(lobe_rows(&mut renderer, &maps, 200)?);
    super::validated(&gpu)?;
    if json {
        for r in &rows {
            writeln!(out, "{}", serde_json::to_string(r).unwrap_or_default())?;
        }
        return Ok(());
    }
    writeln!(
        out,
        "\n## GPU stiff cases: the lighting shader (f32, {}) against each method's f64 twin on the same f32 inputs\n",
        gpu.device_name
    )?;
    writeln!(
        out,
        "bounded: |gpu - ref| / max(|ref|, peak/200), so <= 2e-4 means within 2e-4 relative or 1e-6 of the peak.\n"
    )?;
    writeln!(
        out,
        "| method | regime | cases | worst rel | median rel | worst bounded | worst case | NaN | Inf | < 0 | saturated |"
    )?;
    writeln!(out, "|---|---|---|---|---|---|---|---|---|---|---|")?;
    for r in &rows {
        writeln!(
            out,
            "| {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} |",
            r.method,
            r.regime,
            r.cases,
            super::fmt_err(r.worst_rel),
            super::fmt_err(r.median_rel),
            super::fmt_err(r.worst_bounded),
            r.worst_case,
            r.nan,
            r.inf,
            r.negative,
            r.saturated
        )?;
    }
    bounds_summary(&rows, out)
}

/// Per method, its worst row and the bounds its technique states looser
/// than [`DEFAULT_BOUND`] or none (`technique::bounds`), each with the
/// regimes it covers and their worst; and the count of all such regimes:
/// the exemptions.
fn bounds_summary(rows: &[StiffRow], out: &mut dyn Write) -> Result<(), ReportError> {
    use crate::technique::bounds::{DEFAULT_BOUND, is_exact_form, stated};
    writeln!(
        out,
        "\n## Stated bounds: each method's worst regime, and the bounds its technique states looser than {DEFAULT_BOUND:e}\n"
    )?;
    writeln!(
        out,
        "| method | worst bounded | on | looser bounds: regimes, bound, their worst |"
    )?;
    writeln!(out, "|---|---|---|---|")?;
    let mut methods: Vec<&str> = Vec::new();
    for r in rows {
        if !methods.contains(&r.method.as_str()) {
            methods.push(&r.method);
        }
    }
    let (mut exemptions, mut exempt_methods, mut exact_exemptions) = (0, 0, 0);
    for m in methods {
        let mine: Vec<&StiffRow> = rows.iter().filter(|r| r.method == m).collect();
        let worst = mine
            .iter()
            .max_by(|a, b| a.worst_bounded.total_cmp(&b.worst_bounded))
            .expect("a method has rows");
        let looser = match stated(m) {
            None => "not a known method".to_string(),
            Some(None) => "Monte Carlo: measured in distribution, not bounded".to_string(),
            Some(Some(bounds)) => {
                let mut parts = Vec::new();
                for b in bounds
                    .iter()
                    .filter(|b| b.bound.is_none_or(|v| v > DEFAULT_BOUND))
                {
                    // The rows this bound is the first to cover.
                    let covered: Vec<&&StiffRow> = mine
                        .iter()
                        .filter(|r| bounds.iter().find(|x| x.regimes.covers(&r.regime)) == Some(b))
                        .collect();
                    if covered.is_empty() {
                        continue;
                    }
                    exemptions += covered.len();
                    if is_exact_form(m) {
                        exact_exemptions += covered.len();
                    }
                    let w = covered.iter().map(|r| r.worst_bounded).fold(0.0, f64::max);
                    let which = b.regimes;
                    let bound = b.bound.map_or("none".to_string(), |v| format!("{v:e}"));
                    parts.push(format!(
                        "{which} ({} regime{}): {bound}, worst {}",
                        covered.len(),
                        if covered.len() == 1 { "" } else { "s" },
                        super::fmt_err(w)
                    ));
                }
                exempt_methods += !parts.is_empty() as usize;
                if parts.is_empty() {
                    "-".to_string()
                } else {
                    parts.join("; ")
                }
            }
        };
        writeln!(
            out,
            "| {m} | {} | {} | {looser} |",
            super::fmt_err(worst.worst_bounded),
            worst.regime,
        )?;
    }
    writeln!(
        out,
        "\nexemptions: {exemptions} (regimes held looser than {DEFAULT_BOUND:e} or to nothing, over {exempt_methods} methods; each bound's reason is in its technique's file; Monte Carlo, measured in distribution, not counted)"
    )?;
    writeln!(
        out,
        "exemptions of the exact forms (the exact E and S and the textured blocks: technique::bounds::is_exact_form): {exact_exemptions}"
    )?;
    Ok(())
}
