//! `closedlight report gpu-timings`: GPU time per pass for every GPU method
//! on the demo scene (median of N frames after one warm-up frame, which on
//! lavapipe includes the driver's shader compilation), next to a trivial
//! pass and a point-light pass on the same G-buffer.

use super::ReportError;
use crate::env::cache::Cache;
use crate::env::{EnvMethod, EnvSource, Environment};
use crate::gpu::{Gpu, GpuOptions};
use crate::render::{RenderSettings, Renderer, Timings};
use crate::shading::{AreaMethod, closed_form_methods};
use std::io::Write;

/// One row: a label and what it renders.
struct Row {
    label: String,
    area: Option<AreaMethod>,
    env: Option<EnvMethod>,
    point: bool,
    /// Shadows on (only the last row: every other row times the closed
    /// forms alone).
    shadows: bool,
}

/// What `report gpu-timings` renders and how it prints.
#[derive(Clone, Debug)]
pub struct TimingOptions {
    pub width: u32,
    pub height: u32,
    /// Measured frames per row (after one warm-up frame).
    pub frames: usize,
    /// One JSON object per row instead of a Markdown table.
    pub json: bool,
    /// Keep only rows whose label contains one of these (empty: all); the
    /// two baselines always run.
    pub rows: Vec<String>,
}

/// The median, min and max of `v` (non-empty).
fn spread(mut v: Vec<f64>) -> (f64, f64, f64) {
    v.sort_by(|a, b| a.total_cmp(b));
    (v[v.len() / 2], v[0], v[v.len() - 1])
}

pub fn gpu_timings_table(o: &TimingOptions, out: &mut dyn Write) -> Result<(), ReportError> {
    let (width, height, frames) = (o.width, o.height, o.frames);
    let scene = crate::scene::demo::scene()?;
    let e = scene
        .environment
        .as_ref()
        .expect("the demo has an environment");
    let env = Environment::load(
        &EnvSource::Equirect(e.path.clone()),
        e.cube_size,
        Cache::from_env(),
        &mut |_, _, _| {},
    )?;
    let gpu = Gpu::new(&GpuOptions::default())?;
    let mut renderer = Renderer::new(&gpu)?;
    let mut rows = vec![
        Row {
            label: "trivial (G-buffer read, no light)".into(),
            area: None,
            env: None,
            point: false,
            shadows: false,
        },
        Row {
            label: "point light (timing baseline)".into(),
            area: None,
            env: None,
            point: true,
            shadows: false,
        },
    ];
    for m in closed_form_methods() {
        rows.push(Row {
            label: format!("area {m}"),
            area: Some(m),
            env: None,
            point: false,
            shadows: false,
        });
    }
    for e in crate::methods::ENV_METHODS {
        for p in e.timing {
            let m: EnvMethod = format!("{}:{p}", e.name)
                .parse()
                .expect("registry names parse");
            rows.push(Row {
                label: format!("env {m}"),
                area: None,
                env: Some(m),
                point: false,
                shadows: false,
            });
        }
    }
    rows.push(Row {
        label: "full: lambert-exact + env-dct:4".into(),
        area: Some(AreaMethod::LambertExact),
        env: Some(EnvMethod::Dct(4)),
        point: false,
        shadows: false,
    });
    rows.push(Row {
        label: "full: phong-exact + env-dct:4".into(),
        area: Some(AreaMethod::PhongExact),
        env: Some(EnvMethod::Dct(4)),
        point: false,
        shadows: false,
    });
    rows.push(Row {
        label: "full: phong-exact + env-dct:4 + shadows".into(),
        area: Some(AreaMethod::PhongExact),
        env: Some(EnvMethod::Dct(4)),
        point: false,
        shadows: true,
    });
    let keep = |r: &Row| {
        r.label.starts_with("trivial")
            || r.point
            || o.rows.is_empty()
            || o.rows.iter().any(|f| r.label.contains(f.as_str()))
    };
    rows.retain(keep);
    if !o.json {
        writeln!(
            out,
            "\n## GPU time per pass, {width}x{height}, demo scene, median of {frames} frames ({})\n",
            gpu.device_name
        )?;
        writeln!(
            out,
            "| pass | shadow ms | G-buffer ms | lighting ms (min-max) | lighting vs point light | frame ms |"
        )?;
        writeln!(out, "|---|---|---|---|---|---|")?;
    }
    let mut point_ms = f64::NAN;
    for row in rows {
        let settings = RenderSettings {
            width,
            height,
            area_method: row.area,
            env_method: row.env,
            exposure_ev: 0.0,
            tonemap: Default::default(),
            background: Default::default(),
            shadows: row.shadows,
            seed: 1,
            point_baseline: row.point,
            // Timings only: no copies to the CPU in the measured frames.
            readback: crate::render::Readback::NONE,
        };
        renderer.render(&scene, Some(&env), &settings)?; // warm-up: driver shader compile
        let mut t: Vec<Timings> = Vec::new();
        for _ in 0..frames.max(1) {
            t.extend(renderer.render(&scene, Some(&env), &settings)?.timings);
        }
        let of = |f: fn(&Timings) -> f64| spread(t.iter().map(f).collect());
        let (sh, g, (l, lmin, lmax), total) = (
            of(|t| t.shadow_ms).0,
            of(|t| t.gbuffer_ms).0,
            of(|t| t.lighting_ms),
            of(|t| t.total_ms).0,
        );
        if row.point {
            point_ms = l;
        }
        let ratio = l / point_ms;
        if o.json {
            let line = serde_json::json!({
                "row": row.label,
                "shadow_ms": sh,
                "gbuffer_ms": g,
                "lighting_ms": l,
                "lighting_ms_min": lmin,
                "lighting_ms_max": lmax,
                "frame_ms": total,
                "ratio_to_point": if ratio.is_finite() { Some(ratio) } else { None },
            });
            writeln!(out, "{line}")?;
        } else {
            writeln!(
                out,
                "| {} | {sh:.2} | {g:.2} | {l:.2} ({lmin:.1}-{lmax:.1}) | {ratio:.2} | {total:.2} |",
                row.label,
            )?;
        }
    }
    Ok(())
}
