//! `report dynamic-env`: what each environment method costs when its map
//! changes (docs/results.md, "A changing environment"). The map is the
//! daylight sky (docs/math.md section 18) at [`HOURS`]; for each:
//!
//! - the cube itself, made on the CPU (every method needs it);
//! - each method's own precompute from that cube: the DCT tables (every
//!   DCT method), the SH projection on the CPU and, in a row of its own, on
//!   the GPU (docs/math.md section 5.7), an irradiance cube's convolution
//!   (and, in a row of its own, the GPU's direct sum), a glossy bake (and
//!   the GPU's);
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
use super::gpu_error::plot::{Panel, PanelPoint, draw, mark_front};
use crate::env::Environment;
use crate::env::sky::Sky;
use crate::reference::image::{EnvLight, frame_error, reference_image};
use crate::render::env_compute::EnvCompute;
use crate::render::{Readback, RenderSettings};
use crate::technique::{EnvMethod, EnvPhongMethod};
use std::io::Write;
use std::time::Instant;

mod change;

use change::{change, derive_on_gpu};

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
    /// The DCT tables of the six faces (and the faces' exact moments
    /// `env-dct` takes for uncut faces), on the CPU.
    Dct,
    /// The DCT tables on the GPU's compute passes, the moments on the CPU.
    DctGpu,
    /// The SH projection, on the CPU in f64.
    ShCpu,
    /// The SH projection, on the GPU's compute passes.
    ShGpu,
    /// The data the method's technique makes from the map (an irradiance
    /// cube's convolution, a glossy bake), by `technique::data::prepare_env`.
    Derived,
    /// The SH projection (CPU) and what the technique makes from it.
    ShAndDerived,
    /// The irradiance cube by the GPU's direct sum (docs/math.md section
    /// 5.7), or the glossy bake on the GPU (section 14.2.1).
    DerivedGpu,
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
    ("irradiance-map:16", Own::DerivedGpu),
    ("irradiance-map:32", Own::Derived),
    ("dct:4", Own::Dct),
    ("dct:4", Own::DctGpu),
    ("dct:8", Own::Dct),
    ("dct:8", Own::DctGpu),
    ("dct-plain:8", Own::Dct),
    ("dct-paper-mean:8", Own::Dct),
    ("dct-paper-mean:8", Own::DctGpu),
];

/// The glossy rows (the sphere's glossy term alone, at half the size: its
/// reference sums every texel at every pixel), and whether `--quick`
/// keeps them.
const GLOSSY: &[(&str, Own, bool)] = &[
    ("prefiltered:16", Own::Derived, false),
    ("prefiltered:16", Own::DerivedGpu, false),
    ("prefiltered:32", Own::Derived, false),
    ("blocks:4", Own::Derived, true),
    ("blocks:8", Own::Derived, false),
    ("sh:8", Own::ShAndDerived, true),
    ("mc:64", Own::Derived, false),
    ("mc:256", Own::Derived, false),
];
/// The glossy sphere's shininess.
pub const GLOSSY_S: u32 = 64;

/// One method's measurement over the skies.
#[derive(Clone, Debug, serde::Serialize)]
pub struct DynamicRow {
    /// The method, and where its SH comes from when it has any (glossy
    /// methods: `glossy NAME`).
    pub method: String,
    /// A glossy environment method (the sphere's term).
    pub glossy: bool,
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
        Own::DctGpu => format!("{method} (DCT on the GPU)"),
        Own::DerivedGpu => format!("{method} (on the GPU)"),
        _ => method.to_string(),
    }
}

fn ms_since(t: Instant) -> f64 {
    t.elapsed().as_secs_f64() * 1e3
}

/// The lighting pass's median over [`FRAMES`] frames after a warm-up, and
/// the last frame.
fn timed(
    renderer: &mut crate::render::Renderer,
    gpu: &crate::gpu::Gpu,
    scene: &crate::scene::Scene,
    env: &Environment,
    settings: &RenderSettings,
) -> Result<(f64, crate::render::Frame), ReportError> {
    renderer.render(scene, Some(env), settings)?;
    let mut times = Vec::new();
    let mut last = None;
    for _ in 0..FRAMES {
        let frame = renderer.render(scene, Some(env), settings)?;
        times.push(frame.timings.map_or(f64::NAN, |t| t.lighting_ms));
        last = Some(frame);
    }
    super::validated(gpu)?;
    Ok((super::spread(times).0, last.expect("FRAMES > 0")))
}

/// The scenes: the bundled model for the diffuse rows (area light off, no
/// glossy term: the reference is the exact irradiance times the albedo),
/// a mirror-like sphere at `s = GLOSSY_S` for the glossy ones (albedo 0:
/// the glossy term alone), each under `sky`.
fn scenes(sky: Sky) -> Result<[crate::scene::Scene; 2], ReportError> {
    let model = crate::scene::demo::bundled_model();
    let mut diffuse = crate::scene::Scene::from_model(&model, None)?;
    let mut glossy = super::gpu_error::scenes::phong_sphere_env_scene(&model, GLOSSY_S)?;
    for s in [&mut diffuse, &mut glossy] {
        s.environment = Some(crate::scene::EnvironmentRef {
            source: crate::env::EnvSource::Sky(sky),
            intensity: 1.0,
            cube_size: crate::env::DEFAULT_CUBE_SIZE,
        });
    }
    Ok([diffuse, glossy])
}

/// Measures every row of [`STUDY`] at `size` and of [`GLOSSY`] at half of
/// it; `quick`: the first sky only, and the glossy rows marked quick.
pub fn measure(
    size: (u32, u32),
    validation: bool,
    quick: bool,
) -> Result<Vec<DynamicRow>, ReportError> {
    let (gpu, mut renderer) = super::device(validation)?;
    let compute = EnvCompute::new(&gpu)?;
    let base = RenderSettings {
        width: size.0,
        height: size.1,
        area_method: None,
        shadows: crate::technique::shadows::UNSHADOWED,
        readback: Readback {
            ldr: false,
            hdr: true,
            gbuffer: true,
        },
        ..RenderSettings::default()
    };
    let glossy_rows: Vec<&(&str, Own, bool)> = GLOSSY.iter().filter(|r| !quick || r.2).collect();
    let hours = if quick { &HOURS[..1] } else { &HOURS[..] };
    // Per row: (cube ms, own ms, shading ms, error) for each sky.
    let mut per_row: Vec<Vec<(f64, f64, f64, f64)>> =
        vec![Vec::new(); STUDY.len() + glossy_rows.len()];
    for &hour in hours {
        let sky = Sky::new(hour, 3.0, 45.0, 172).map_err(crate::env::EnvError::Invalid)?;
        let c = change(sky, &compute, &gpu)?;
        let [diffuse_scene, glossy_scene] = scenes(sky)?;
        let own_of = |own: Own, prepared_ms: f64| match own {
            Own::Nothing => 0.0,
            Own::Dct => c.dct_ms,
            Own::ShCpu => c.sh_cpu_ms,
            Own::ShGpu => c.sh_gpu_ms,
            Own::DctGpu => c.dct_gpu_ms,
            Own::Derived | Own::DerivedGpu => prepared_ms,
            Own::ShAndDerived => c.sh_cpu_ms + prepared_ms,
        };
        let mut reference: Option<Vec<[f64; 3]>> = None;
        for (k, &(name, own)) in STUDY.iter().enumerate() {
            let env = if matches!(own, Own::ShGpu | Own::DctGpu | Own::DerivedGpu) {
                &c.gpu_env
            } else {
                &c.env
            };
            let method = EnvMethod::parse_frame(name)?
                .ok_or_else(|| crate::env::EnvError::Invalid(format!("{name}: no method")))?;
            let t = Instant::now();
            if own == Own::DerivedGpu {
                derive_on_gpu(env, &compute, Some(method), None)?;
            }
            crate::technique::data::prepare_env(env, Some(method), None)?;
            let own_ms = own_of(own, ms_since(t));
            let settings = RenderSettings {
                env_method: Some(method),
                env_phong_method: None,
                ..base.clone()
            };
            let (ms, frame) = timed(&mut renderer, &gpu, &diffuse_scene, env, &settings)?;
            // Every row's G-buffer is the same (only the method differs).
            let r = reference.get_or_insert_with(|| {
                let light = EnvLight::diffuse(&c.env, EnvMethod::Reference);
                reference_image(&frame, &diffuse_scene, None, Some(light), None, None)
            });
            let (_, summary) = frame_error(&frame, r, name);
            per_row[k].push((c.cube_ms, own_ms, ms, summary.rel_rms));
        }
        let mut reference: Option<Vec<[f64; 3]>> = None;
        for (k, &&(name, own, _)) in glossy_rows.iter().enumerate() {
            let method = EnvPhongMethod::parse_frame(name)?
                .ok_or_else(|| crate::env::EnvError::Invalid(format!("{name}: no method")))?;
            let env = if own == Own::DerivedGpu {
                &c.gpu_env
            } else {
                &c.env
            };
            let t = Instant::now();
            if own == Own::DerivedGpu {
                derive_on_gpu(env, &compute, None, Some(method))?;
            }
            crate::technique::data::prepare_env(env, None, Some(method))?;
            let own_ms = own_of(own, ms_since(t));
            let settings = RenderSettings {
                width: (size.0 / 2).max(1),
                height: (size.1 / 2).max(1),
                env_method: None,
                env_phong_method: Some(method),
                ..base.clone()
            };
            let (ms, frame) = timed(&mut renderer, &gpu, &glossy_scene, env, &settings)?;
            let r = reference.get_or_insert_with(|| {
                let light = EnvLight {
                    env: &c.env,
                    diffuse: None,
                    glossy: Some(crate::technique::env_phong::REFERENCE),
                    turn: crate::env::rotation::UNTURNED,
                };
                reference_image(&frame, &glossy_scene, None, Some(light), None, None)
            });
            let (_, summary) = frame_error(&frame, r, name);
            per_row[STUDY.len() + k].push((c.cube_ms, own_ms, ms, summary.rel_rms));
        }
    }
    let names = STUDY.iter().map(|&(n, o)| (label(n, o), false)).chain(
        glossy_rows
            .iter()
            .map(|r| (format!("glossy {}", label(r.0, r.1)), true)),
    );
    Ok(names
        .zip(per_row)
        .map(|((method, glossy), v)| DynamicRow {
            method,
            glossy,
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
            family: match r.method.strip_prefix("glossy ") {
                Some(m) => format!("env-phong-{}", m.split(':').next().unwrap_or("")),
                None => format!("env-{}", r.method.split(':').next().unwrap_or("")),
            },
            gpu_ms: r.frame_ms(every),
            ratio_to_point: f64::NAN,
            rel_rms: r.error,
            on_front: false,
        })
        .collect();
    let front = mark_front(&mut points);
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

/// One Markdown table of `rows`.
fn table(out: &mut dyn Write, rows: &[&DynamicRow]) -> std::io::Result<()> {
    writeln!(
        out,
        "| method | cube ms | own precompute ms | lighting ms | frame ms, every frame | every 10 | never | worst rel_rms |\n|---|---|---|---|---|---|---|---|"
    )?;
    for r in rows {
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
    writeln!(out)
}

/// The table, the verdicts and (with `out`) the chart; `quick`: one sky
/// and two glossy rows (a test's run).
pub fn dynamic_env_table(
    size: (u32, u32),
    (json, validation, quick): (bool, bool, bool),
    out_dir: Option<&std::path::Path>,
    out: &mut dyn Write,
) -> Result<(), ReportError> {
    let rows = measure(size, validation, quick)?;
    let (diffuse, glossy): (Vec<DynamicRow>, Vec<DynamicRow>) =
        rows.iter().cloned().partition(|r| !r.glossy);
    if json {
        for r in &rows {
            for every in RATES {
                let line = serde_json::json!({
                    "method": r.method,
                    "glossy": r.glossy,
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
        let hours = if quick { &HOURS[..1] } else { &HOURS[..] };
        writeln!(
            out,
            "\n## A changing environment: the sky at {hours:?}h, diffuse at {}x{}\n",
            size.0, size.1
        )?;
        table(out, &diffuse.iter().collect::<Vec<_>>())?;
        for every in RATES {
            let p = panel(&diffuse, every);
            writeln!(
                out,
                "- {}: front {}; {}",
                p.title,
                p.front.join(", "),
                verdict(&diffuse, every)
            )?;
        }
        writeln!(
            out,
            "\n### Glossy: a sphere at s = {GLOSSY_S}, its glossy term alone, {}x{}\n",
            (size.0 / 2).max(1),
            (size.1 / 2).max(1)
        )?;
        table(out, &glossy.iter().collect::<Vec<_>>())?;
        for every in RATES {
            let p = panel(&glossy, every);
            writeln!(out, "- {}: front {}", p.title, p.front.join(", "))?;
        }
    }
    if let Some(dir) = out_dir {
        std::fs::create_dir_all(dir)?;
        let mut panels: Vec<Panel> = RATES.iter().map(|&e| panel(&diffuse, e)).collect();
        for e in RATES {
            let mut p = panel(&glossy, e);
            p.title = format!("glossy: {}", p.title);
            panels.push(p);
        }
        draw(
            &panels,
            &dir.join("dynamic-env.svg"),
            &dir.join("dynamic-env.png"),
        )?;
    }
    Ok(())
}
