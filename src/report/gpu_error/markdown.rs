//! The outputs of `report gpu-error`: `results.json`, `pareto.json` and
//! the chart, `paper.json`, and `report.md`.

use super::super::ReportError;
use super::{GpuErrorOptions, GpuErrorReport, SLOW_FRAMES, SLOW_MS, plot};
use std::fmt::Write as _;

/// Writes `results.json`, `pareto.*`, `paper.json` and `report.md`.
pub(super) fn write_outputs(o: &GpuErrorOptions, r: &GpuErrorReport) -> Result<(), ReportError> {
    let json = |name: &str, v: serde_json::Value| -> Result<(), ReportError> {
        std::fs::write(
            o.out.join(name),
            serde_json::to_string_pretty(&v).map_err(std::io::Error::other)?,
        )?;
        Ok(())
    };
    json(
        "results.json",
        serde_json::to_value(&r.results).map_err(std::io::Error::other)?,
    )?;
    let panels = plot::panels(&r.results);
    json(
        "pareto.json",
        serde_json::to_value(&panels).map_err(std::io::Error::other)?,
    )?;
    plot::draw(
        &panels,
        &o.out.join("pareto.svg"),
        &o.out.join("pareto.png"),
    )?;
    json(
        "paper.json",
        serde_json::to_value(&r.paper).map_err(std::io::Error::other)?,
    )?;
    std::fs::write(o.out.join("report.md"), markdown(o, r, &panels))?;
    Ok(())
}

/// Error levels at which the report names the fastest method of each panel.
pub const LEVELS: [f64; 6] = [1e-1, 1e-2, 1e-3, 1e-4, 1e-5, 1e-6];

fn markdown(o: &GpuErrorOptions, r: &GpuErrorReport, panels: &[plot::Panel]) -> String {
    let mut m = String::new();
    let _ = writeln!(m, "# Error against GPU time\n");
    let _ = writeln!(
        m,
        "`closedlight report gpu-error --out {}{}` on **{}** ({}), {}. {}x{} pixels, lighting-pass GPU time: median of {} frames after a warm-up frame (timestamps around the pass; shadows off but in the shadowed panel, HDR output; rows whose warm-up pass took over {SLOW_MS} ms: {SLOW_FRAMES} frames, see `frames`). Errors: per covered pixel `e = max_c |x - r| / (|r| + 1e-3 peak)` of the last timed frame against an f64 reference computed from the G-buffer that pass read, by the exact method of the same quantity (docs/math.md section 10); `rel_rms = sqrt(mean e^2)`; PSNR with the reference's peak.\n",
        o.out.display(),
        if o.quick { " --quick" } else { "" },
        r.device,
        r.driver,
        r.date,
        o.width,
        o.height,
        o.frames.max(1)
    );
    let identical = r.results.iter().filter(|x| x.timed_image_identical).count();
    let _ = writeln!(
        m,
        "Every timed frame's image equalled the warm-up frame's bit for bit in {identical} of {} rows.\n",
        r.results.len()
    );
    if !r.skipped.is_empty() {
        let _ = writeln!(m, "Rows not rendered:\n");
        for (scene, method, why) in &r.skipped {
            let _ = writeln!(m, "- {scene}, {method}: {why}");
        }
        m.push('\n');
    }
    let _ = writeln!(m, "## Pareto fronts\n");
    let _ = writeln!(
        m,
        "Per panel, each method's median GPU time over the panel's scenes against its worst `rel_rms` over them; the front is the methods no other method beats in both; a method not rendered on every scene of the panel (above) is left out. Chart: `pareto.svg`, `pareto.png`.\n"
    );
    for p in panels {
        let _ = writeln!(m, "### {} ({} scenes)\n", p.title, p.scenes);
        let _ = writeln!(
            m,
            "| method | GPU ms | vs point | worst rel_rms |\n|---|---|---|---|"
        );
        for f in p.points.iter().filter(|x| x.on_front) {
            let _ = writeln!(
                m,
                "| {} | {:.2} | {:.2} | {:.2e} |",
                f.method, f.gpu_ms, f.ratio_to_point, f.rel_rms
            );
        }
        let _ = writeln!(m);
    }
    let _ = writeln!(m, "## The fastest method at each error level\n");
    let mut head = "| panel |".to_string();
    let mut rule = "|---|".to_string();
    for l in LEVELS {
        let _ = write!(head, " rel_rms <= {l:.0e} |");
        rule.push_str("---|");
    }
    let _ = writeln!(m, "{head}\n{rule}");
    for p in panels {
        let _ = write!(m, "| {} |", p.title);
        for l in LEVELS {
            match p.fastest_within(l) {
                Some(x) => {
                    let _ = write!(m, " {} ({:.1}x) |", x.method, x.ratio_to_point);
                }
                None => m.push_str(" - |"),
            }
        }
        m.push('\n');
    }
    m.push('\n');
    m.push_str(&r.paper.markdown());
    let _ = writeln!(m, "## Environment references\n");
    let _ = writeln!(
        m,
        "`env-reference` (the exact sum over the 64^2 cube's texels) against `env-reference-source` (over the equirect map's own texels), and for the glossy scenes `env-phong-reference` against `env-phong-reference-source`, on evenly spaced covered pixels: the part of every environment row's error that is the cube's resampling.\n"
    );
    let _ = writeln!(m, "| scene | pixels | rel_rms |\n|---|---|---|");
    for (s, e, n) in &r.reference_vs_source {
        let _ = writeln!(m, "| {s} | {n} | {e:.2e} |");
    }
    m.push('\n');
    glossy_silhouettes(&mut m, r);
    budgets(&mut m, r);
    let _ = writeln!(m, "## Every scene and method\n");
    let mut scene = String::new();
    for x in &r.results {
        if x.scene != scene {
            scene = x.scene.clone();
            let _ = writeln!(
                m,
                "\n### {} (trivial {:.2} ms, point {:.2} ms)\n",
                x.scene, x.trivial_ms, x.point_ms
            );
            let _ = writeln!(
                m,
                "| method | frames | GPU ms (min-max) | vs point | vs trivial | rel_rms | rel_p99 | rel_max | PSNR dB | vs source | silhouette |\n|---|---|---|---|---|---|---|---|---|---|---|"
            );
        }
        let _ = writeln!(
            m,
            "| {} | {} | {:.2} ({:.2}-{:.2}) | {:.2} | {:.2} | {:.2e} | {:.2e} | {:.2e} | {:.1} | {} | {} |",
            x.method,
            x.frames,
            x.gpu_ms,
            x.gpu_ms_min,
            x.gpu_ms_max,
            x.ratio_to_point,
            x.ratio_to_trivial,
            x.error.rel_rms,
            x.error.rel_p99,
            x.error.rel_max,
            x.error.psnr_db,
            x.rel_rms_source.map_or("-".into(), |e| format!("{e:.2e}")),
            x.rel_rms_silhouette
                .map_or("-".into(), |e| format!("{e:.2e}"))
        );
    }
    m
}

/// The glossy rows' error over the silhouette (`n.v <= 0.25`) beside the
/// whole frame's: what leaving out the horizon clip costs where it matters.
fn glossy_silhouettes(m: &mut String, r: &GpuErrorReport) {
    let glossy: Vec<_> = r.results.iter().filter(|x| x.kind == "glossy").collect();
    if glossy.is_empty() {
        return;
    }
    let _ = writeln!(m, "## Glossy reflections at the silhouette\n");
    let _ = writeln!(
        m,
        "Glossy rows render the glossy environment term alone (the diffuse environment method off) at a quarter of the report's size in each direction. Prefiltered cubes and spherical harmonics know `R` only, so they cannot clip the lobe by the horizon `n.w >= 0`; blocks and Monte Carlo do. Per glossy scene and method: `rel_rms` over the whole frame and over the silhouette's covered pixels (`n.v <= {}`), where the lobe about `R` reaches below the horizon.\n",
        super::silhouette::SILHOUETTE_NV
    );
    let _ = writeln!(
        m,
        "| scene | method | clips the horizon | rel_rms | silhouette rel_rms | silhouette pixels |\n|---|---|---|---|---|---|"
    );
    for x in glossy {
        let clips = crate::technique::env_phong::find(&x.method_family)
            .map_or("?", |t| if t.clips_horizon() { "yes" } else { "no" });
        let _ = writeln!(
            m,
            "| {} | {} | {} | {:.2e} | {} | {} |",
            x.scene,
            x.method,
            clips,
            x.error.rel_rms,
            x.rel_rms_silhouette
                .map_or("-".into(), |e| format!("{e:.2e}")),
            x.silhouette_pixels.map_or("-".into(), |n| n.to_string())
        );
    }
    m.push('\n');
}

/// The auto rows' worst pixel beside their budget, and their time against
/// the exact method's on the same scene (docs/math.md section 15).
fn budgets(m: &mut String, r: &GpuErrorReport) {
    let autos: Vec<_> = r
        .results
        .iter()
        .filter(|x| x.method_family.ends_with("-auto") && x.kind == "area")
        .collect();
    if autos.is_empty() {
        return;
    }
    let _ = writeln!(m, "\n## Error budgets\n");
    let _ = writeln!(
        m,
        "Each auto row's worst pixel error against the exact method's f64 oracle beside its budget (the budget bounds the method; the shader's f32 error, the exact row's own `rel_max`, adds to it), and its GPU time against the exact method's on the same scene.\n"
    );
    let _ = writeln!(
        m,
        "| scene | method | budget | worst pixel | exact row's worst | time / exact |"
    );
    let _ = writeln!(m, "|---|---|---|---|---|---|");
    for x in autos {
        // The exact method of the auto method's quantity.
        let exact = x
            .method
            .parse::<crate::technique::AreaMethod>()
            .map(|a| a.reference().to_string())
            .unwrap_or_default();
        let e = r
            .results
            .iter()
            .find(|y| y.scene == x.scene && y.method == exact);
        let budget = x.method.split(':').nth(1).unwrap_or("-");
        let _ = writeln!(
            m,
            "| {} | {} | {budget} | {:.2e} | {} | {} |",
            x.scene,
            x.method,
            x.error.rel_max,
            e.map_or("-".into(), |e| format!("{:.2e}", e.error.rel_max)),
            e.map_or("-".into(), |e| format!("{:.2}", x.gpu_ms / e.gpu_ms))
        );
    }
    m.push('\n');
}
