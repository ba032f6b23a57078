//! `report dynamic-env`: what each environment method costs when its map
//! changes (docs/results.md, "A changing environment"). The map is the
//! daylight sky (docs/math.md section 18) at [`HOURS`]; for each:
//!
//! - the cube itself, made on the CPU (every method needs it);
//! - each method's own precompute from that cube: the DCT tables (every
//!   DCT method), the SH projection on the CPU and, in a row of its own, on
//!   the GPU (docs/math.md section 5.7), an irradiance cube's convolution;
//!   nothing for Monte Carlo, which reads the cube;
//! - the lighting pass's GPU time (median of [`FRAMES`] frames after a
//!   warm-up), and the frame's relative RMS against that sky's own
//!   `env-reference` from the same G-buffer (diffuse light only: the
//!   bundled model with its area light off and no glossy term).
//!
//! A frame whose map changes every `c` frames then costs `shading +
//! (cube + precompute) / c`. The upload of each method's data is not
//! counted (the lighting pass's time starts with it on the GPU).

use super::ReportError;
use super::gpu_error::plot::{Panel, PanelPoint, draw};
use crate::env::Environment;
use crate::env::sky::Sky;
use crate::reference::image::{EnvLight, frame_error, reference_image};
use crate::render::env_compute::EnvCompute;
use crate::render::{Readback, RenderSettings};
use crate::technique::EnvMethod;
use std::io::Write;
use std::time::Instant;

/// The hours of the June sky at 45 N the map takes in turn.
pub const HOURS: [f64; 3] = [8.0, 12.5, 17.0];
/// Timed frames per method and sky.
const FRAMES: usize = 3;
/// The rates of change: every frame, every tenth, never.
pub const RATES: [Option<usize>; 3] = [Some(1), Some(10), None];

/// Where a method's precompute comes from.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Own {
    /// It reads the cube (Monte Carlo).
    Nothing,
    /// The DCT tables of the six faces.
    Dct,
    /// The SH projection, on the CPU in f64.
    ShCpu,
    /// The SH projection, on the GPU's compute passes.
    ShGpu,
    /// The data the method's technique makes from the map (an irradiance
    /// cube's convolution), by `technique::data::prepare_env`.
    Derived,
}

/// The study's rows: the method and where its precompute comes from.
const STUDY: &[(&str, Own)] = &[
    ("mc:16", Own::Nothing),
    ("mc:64", Own::Nothing),
    ("mc:256", Own::Nothing),
    ("mc:4096", Own::Nothing),
    ("sh:2", Own::ShCpu),
    ("sh:2", Own::ShGpu),
    ("sh:4", Own::ShGpu),
    ("irradiance-map:16", Own::Derived),
    ("irradiance-map:32", Own::Derived),
    ("dct:4", Own::Dct),
    ("dct:8", Own::Dct),
    ("dct-plain:8", Own::Dct),
    ("dct-paper-mean:8", Own::Dct),
];

/// One method's measurement over the skies.
#[derive(Clone, Debug, serde::Serialize)]
pub struct DynamicRow {
    /// The method, and where its SH comes from when it has any.
    pub method: String,
    /// The cube from the model (CPU), median over the skies, ms.
    pub cube_ms: f64,
    /// The method's own precompute from the cube, median, ms.
    pub own_ms: f64,
    /// The lighting pass, median over the skies' medians, ms.
    pub shading_ms: f64,
    /// The worst relative RMS over the skies.
    pub error: f64,
}

impl DynamicRow {
    /// The precompute per change, the cube included.
    pub fn precompute_ms(&self) -> f64 {
        self.cube_ms + self.own_ms
    }

    /// The frame's cost when the map changes every `every` frames (never:
    /// the shading alone).
    pub fn frame_ms(&self, every: Option<usize>) -> f64 {
        self.shading_ms + every.map_or(0.0, |c| self.precompute_ms() / c as f64)
    }
}

fn label(method: &str, own: Own) -> String {
    match own {
        Own::ShCpu => format!("{method} (SH on the CPU)"),
        Own::ShGpu => format!("{method} (SH on the GPU)"),
        _ => method.to_string(),
    }
}

fn ms_since(t: Instant) -> f64 {
    t.elapsed().as_secs_f64() * 1e3
}

/// Measures every row of [`STUDY`] at `size`.
pub fn measure(size: (u32, u32), validation: bool) -> Result<Vec<DynamicRow>, ReportError> {
    let (gpu, mut renderer) = super::device(validation)?;
    let compute = EnvCompute::new(&gpu)?;
    // Diffuse light alone (area light and glossy term off): the reference
    // is the exact irradiance times the albedo.
    let mut scene = crate::scene::Scene::from_model(&crate::scene::demo::bundled_model(), None)?;
    let base = RenderSettings {
        width: size.0,
        height: size.1,
        area_method: None,
        env_phong_method: None,
        shadows: crate::technique::shadows::UNSHADOWED,
        readback: Readback {
            ldr: false,
            hdr: true,
            gbuffer: true,
        },
        ..RenderSettings::default()
    };
    // Per row: (cube ms, own ms, shading ms, error) for each sky.
    let mut per_row: Vec<Vec<(f64, f64, f64, f64)>> = vec![Vec::new(); STUDY.len()];
    for hour in HOURS {
        let sky = Sky::new(hour, 3.0, 45.0, 172).map_err(crate::env::EnvError::Invalid)?;
        let t = Instant::now();
        let cube = sky.cubemap(crate::env::DEFAULT_CUBE_SIZE);
        let cube_ms = ms_since(t);
        // All three DCT images (each DCT method reads one or two) and the
        // faces' exact parts that env-dct takes for uncut faces.
        let t = Instant::now();
        let dct = crate::env::dct::all_images(&cube);
        let moments = crate::shading::env_reference::face_moments(&cube);
        let dct_ms = ms_since(t);
        drop((dct, moments));
        let t = Instant::now();
        let sh = crate::env::sh::sh_project(&cube);
        let sh_cpu_ms = ms_since(t);
        drop(sh);
        // Its wall time, the upload and readback included: what a change
        // costs the frame on this machine.
        let t = Instant::now();
        let (gpu_sh, gpu_time) = compute.sh_project(&cube)?;
        let sh_gpu_ms = ms_since(t);
        super::validated(&gpu)?;
        // The GPU rows' frames read the GPU's coefficients.
        let gpu_env = Environment::from_cubemap(cube.clone(), &sky.to_string()).with_sh(gpu_sh);
        let env = Environment::from_cubemap(cube, &sky.to_string());
        scene.environment = Some(crate::scene::EnvironmentRef {
            source: crate::env::EnvSource::Sky(sky),
            intensity: 1.0,
            cube_size: crate::env::DEFAULT_CUBE_SIZE,
        });
        eprintln!(
            "{sky}: cube {cube_ms:.1} ms, DCT {dct_ms:.1} ms, SH {sh_cpu_ms:.1} ms (CPU), {sh_gpu_ms:.1} ms (GPU, wall; its timestamps {:.1} ms)",
            gpu_time.gpu_ms
        );
        let mut reference: Option<Vec<[f64; 3]>> = None;
        for (k, &(name, own)) in STUDY.iter().enumerate() {
            let env = if own == Own::ShGpu { &gpu_env } else { &env };
            let method = EnvMethod::parse_frame(name)?
                .ok_or_else(|| crate::env::EnvError::Invalid(format!("{name}: no method")))?;
            let t = Instant::now();
            crate::technique::data::prepare_env(env, Some(method), None)?;
            let prepared_ms = ms_since(t);
            let own_ms = match own {
                Own::Nothing => 0.0,
                Own::Dct => dct_ms,
                Own::ShCpu => sh_cpu_ms,
                Own::ShGpu => sh_gpu_ms,
                Own::Derived => prepared_ms,
            };
            let settings = RenderSettings {
                env_method: Some(method),
                ..base.clone()
            };
            renderer.render(&scene, Some(env), &settings)?;
            let mut times = Vec::new();
            let mut last = None;
            for _ in 0..FRAMES {
                let frame = renderer.render(&scene, Some(env), &settings)?;
                times.push(frame.timings.map_or(f64::NAN, |t| t.lighting_ms));
                last = Some(frame);
            }
            super::validated(&gpu)?;
            let frame = last.expect("FRAMES > 0");
            // Every row's G-buffer is the same (only the method differs).
            let r = reference.get_or_insert_with(|| {
                let light = EnvLight::diffuse(env, EnvMethod::Reference);
                reference_image(&frame, &scene, None, Some(light), None, None)
            });
            let (_, summary) = frame_error(&frame, r, name);
            per_row[k].push((cube_ms, own_ms, super::spread(times).0, summary.rel_rms));
        }
    }
    Ok(STUDY
        .iter()
        .zip(per_row)
        .map(|(&(name, own), v)| DynamicRow {
            method: label(name, own),
            cube_ms: super::spread(v.iter().map(|x| x.0).collect()).0,
            own_ms: super::spread(v.iter().map(|x| x.1).collect()).0,
            shading_ms: super::spread(v.iter().map(|x| x.2).collect()).0,
            error: v.iter().map(|x| x.3).fold(0.0, f64::max),
        })
        .collect())
}

/// The Pareto panel of one rate: each row's frame time against its error.
pub fn panel(rows: &[DynamicRow], every: Option<usize>) -> Panel {
    let mut points: Vec<PanelPoint> = rows
        .iter()
        .map(|r| PanelPoint {
            method: r.method.clone(),
            // The registry's family name, for the chart's fixed colours.
            family: format!("env-{}", r.method.split(':').next().unwrap_or("")),
            gpu_ms: r.frame_ms(every),
            ratio_to_point: f64::NAN,
            rel_rms: r.error,
            on_front: false,
        })
        .collect();
    points.sort_by(|a, b| {
        a.gpu_ms
            .total_cmp(&b.gpu_ms)
            .then(a.rel_rms.total_cmp(&b.rel_rms))
    });
    let mut best = f64::INFINITY;
    let mut front = Vec::new();
    for p in &mut points {
        if p.rel_rms < best {
            best = p.rel_rms;
            p.on_front = true;
            front.push(p.method.clone());
        }
    }
    Panel {
        family: None,
        title: match every {
            Some(1) => "the map changes every frame".into(),
            Some(c) => format!("the map changes every {c} frames"),
            None => "the map never changes".into(),
        },
        scenes: HOURS.len(),
        points,
        front,
        x_desc: "ms a frame: lighting pass + (cube + precompute) / frames per change".into(),
        y_desc: "worst rel_rms over the skies".into(),
    }
}

/// Monte Carlo at equal error, extrapolated from its two largest rows:
/// the error as `a N^-b` and the lighting pass as linear in `N` between
/// them; `(N, lighting ms)` at `error`. `None` with fewer than two rows.
fn mc_at(rows: &[&DynamicRow], error: f64) -> Option<(f64, f64, f64)> {
    let n_of = |r: &DynamicRow| -> Option<f64> { r.method.strip_prefix("mc:")?.parse().ok() };
    let mut pts: Vec<(f64, &DynamicRow)> =
        rows.iter().filter_map(|r| Some((n_of(r)?, *r))).collect();
    pts.sort_by(|a, b| a.0.total_cmp(&b.0));
    let [.., (n0, r0), (n1, r1)] = pts.as_slice() else {
        return None;
    };
    let b = (r0.error / r1.error).ln() / (n1 / n0).ln();
    if !(b.is_finite() && b > 0.0) {
        // Not falling with N: nothing to extrapolate.
        return None;
    }
    let n = n1 * (r1.error / error).powf(1.0 / b);
    let per_sample = (r1.shading_ms - r0.shading_ms) / (n1 - n0);
    Some((n, r1.shading_ms + per_sample * (n - n1), b))
}

/// The paper's model against Monte Carlo at each rate: the frame time of
/// `dct-paper-mean:8` over that of the cheapest `mc:N` at least as
/// accurate, or, where none is, of the `N` the measured rows extrapolate
/// to at its error (said so).
fn verdict(rows: &[DynamicRow], every: Option<usize>) -> String {
    let paper = rows.iter().find(|r| r.method.starts_with("dct-paper"));
    let mut mc: Vec<&DynamicRow> = rows
        .iter()
        .filter(|r| r.method.starts_with("mc:"))
        .collect();
    mc.sort_by(|a, b| a.frame_ms(every).total_cmp(&b.frame_ms(every)));
    let (Some(p), Some(best)) = (
        paper,
        mc.iter()
            .copied()
            .min_by(|a, b| a.error.total_cmp(&b.error)),
    ) else {
        return "no paper or Monte Carlo row".into();
    };
    let (against_ms, against) = match mc.iter().find(|r| r.error <= p.error) {
        Some(r) => (
            r.frame_ms(every),
            format!(
                "{} {:.2} ms (error {:.2e}), the cheapest Monte Carlo row as accurate",
                r.method,
                r.frame_ms(every),
                r.error
            ),
        ),
        None => match mc_at(&mc, p.error) {
            Some((n, shading, b)) => {
                // Monte Carlo needs no precompute: only the cube per change.
                let ms = shading + every.map_or(0.0, |c| best.cube_ms / c as f64);
                (
                    ms,
                    format!(
                        "mc:N at its error, N = {n:.0} extrapolated from the two largest rows (error as N^-{b:.2}, time linear in N): about {ms:.0} ms; the most accurate row measured, {}, has {:.2e}",
                        best.method, best.error
                    ),
                )
            }
            None => (
                best.frame_ms(every),
                format!("{} (less accurate)", best.method),
            ),
        },
    };
    let ratio = against_ms / p.frame_ms(every);
    format!(
        "{} {:.2} ms a frame (error {:.2e}) against {against}: {}",
        p.method,
        p.frame_ms(every),
        p.error,
        if ratio >= 10.0 {
            format!("{ratio:.1}x faster, an order of magnitude")
        } else if ratio >= 1.0 {
            format!("{ratio:.1}x faster, less than an order of magnitude")
        } else {
            format!("{:.1}x slower", 1.0 / ratio)
        }
    )
}

/// The table, the verdicts and (with `out`) the chart.
pub fn dynamic_env_table(
    size: (u32, u32),
    json: bool,
    validation: bool,
    out_dir: Option<&std::path::Path>,
    out: &mut dyn Write,
) -> Result<(), ReportError> {
    let rows = measure(size, validation)?;
    if json {
        for r in &rows {
            for every in RATES {
                let line = serde_json::json!({
                    "method": r.method,
                    "change_every": every,
                    "precompute_ms": r.precompute_ms(),
                    "cube_ms": r.cube_ms,
                    "own_ms": r.own_ms,
                    "shading_ms": r.shading_ms,
                    "frame_ms": r.frame_ms(every),
                    "error": r.error,
                });
                writeln!(out, "{line}")?;
            }
        }
    } else {
        writeln!(
            out,
            "\n## A changing environment: the sky at {HOURS:?}h, {}x{}\n",
            size.0, size.1
        )?;
        writeln!(
            out,
            "| method | cube ms | own precompute ms | lighting ms | frame ms, every frame | every 10 | never | worst rel_rms |\n|---|---|---|---|---|---|---|---|"
        )?;
        for r in &rows {
            writeln!(
                out,
                "| {} | {:.1} | {:.2} | {:.2} | {:.1} | {:.2} | {:.2} | {:.2e} |",
                r.method,
                r.cube_ms,
                r.own_ms,
                r.shading_ms,
                r.frame_ms(Some(1)),
                r.frame_ms(Some(10)),
                r.frame_ms(None),
                r.error
            )?;
        }
        writeln!(out)?;
        for every in RATES {
            let p = panel(&rows, every);
            writeln!(
                out,
                "- {}: front {}; {}",
                p.title,
                p.front.join(", "),
                verdict(&rows, every)
            )?;
        }
    }
    if let Some(dir) = out_dir {
        std::fs::create_dir_all(dir)?;
        let panels: Vec<Panel> = RATES.iter().map(|&e| panel(&rows, e)).collect();
        draw(
            &panels,
            &dir.join("dynamic-env.svg"),
            &dir.join("dynamic-env.png"),
        )?;
    }
    Ok(())
}
