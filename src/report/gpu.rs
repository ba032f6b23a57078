//! `closedlight report gpu-timings`: GPU time per pass for every GPU method
//! on the demo scene (median of N frames after one warm-up frame, which on
//! lavapipe includes the driver's shader compilation), next to a trivial
//! pass and a point-light pass on the same G-buffer.

use super::{ReportError, spread};
use crate::env::cache::Cache;
use crate::gpu::{Gpu, GpuOptions};
use crate::methods::defaults;
use crate::render::{Omissions, RenderSettings, Renderer, Shadows, Timings};
use crate::scene::Scene;
use crate::shading::Emitter;
use crate::technique::{AreaMethod, Quantity, closed_form_methods};
use crate::technique::{EnvMethod, EnvPhongMethod};
use glam::DVec3;
use std::io::Write;

/// The scene a row renders.
#[derive(Clone, Copy, Debug, PartialEq)]
enum RowScene {
    /// The demo: a glossy sphere on a floor, one rectangle light.
    Demo,
    /// The demo with every specular term zero.
    Matte,
    /// The demo with its light replaced by `n` rectangles on a ring above
    /// the sphere, each facing it, their total power that of the one light.
    Ring(usize),
    /// `Ring(16)` plus 16 lights above it that face away from everything
    /// (what per-frame culling removes).
    RingAway(usize),
    /// `Ring(n)` with each light 5 mm square, its power kept: far enough
    /// against its size for the budgets' per-light forms at 1e-2.
    RingSmall(usize),
}

/// One row: a label and what it renders.
struct Row {
    label: String,
    scene: RowScene,
    area: Option<AreaMethod>,
    env: Option<EnvMethod>,
    /// The glossy environment method (the demo's glossy sphere and floor
    /// reflect the map).
    glossy: Option<EnvPhongMethod>,
    point: bool,
    /// The shadow mode (only the full rows that name one: every other row
    /// times the closed forms alone).
    shadows: Shadows,
    omit: Omissions,
}

impl Row {
    fn new(label: impl Into<String>, area: Option<AreaMethod>, env: Option<EnvMethod>) -> Row {
        Row {
            label: label.into(),
            scene: RowScene::Demo,
            area,
            env,
            glossy: None,
            point: false,
            shadows: crate::technique::shadows::UNSHADOWED,
            omit: Omissions::ALL,
        }
    }
    fn scene(mut self, scene: RowScene) -> Row {
        self.scene = scene;
        self
    }
    fn glossy(mut self, m: EnvPhongMethod) -> Row {
        self.glossy = Some(m);
        self
    }
    fn omit(mut self, omit: Omissions) -> Row {
        self.omit = omit;
        self
    }
}

/// The scene of `kind`, made from the demo.
fn row_scene(demo: &Scene, kind: RowScene) -> Scene {
    let mut scene = demo.clone();
    let ring = |n: usize, side: f64, scene: &mut Scene| {
        let one = demo.lights[0].clone();
        let power = one.radiance().unwrap_or_default();
        scene.lights.clear();
        for k in 0..n {
            let phi = std::f64::consts::TAU * k as f64 / n as f64;
            let centre = DVec3::new(2.5 * phi.cos(), 2.5, 2.5 * phi.sin());
            // Facing the sphere's centre; the same area each, radiance / n.
            let axis = -centre.normalize();
            let e1 = axis.cross(DVec3::Y).normalize() * side;
            let e2 = e1.cross(axis).normalize() * side;
            let (e1, e2) = if e1.cross(e2).dot(axis) > 0.0 {
                (e1, e2)
            } else {
                (e2, e1)
            };
            let rad = power.map(|p| p * 1.5 / (n as f64 * side * side));
            scene.lights.push(
                Emitter::new(centre - 0.5 * (e1 + e2), e1, e2, rad)
                    .expect("the report's fixed lights are valid"),
            );
        }
    };
    match kind {
        RowScene::Demo => {}
        RowScene::Matte => {
            for o in &mut scene.objects {
                o.material.specular = [0.0; 3];
            }
        }
        RowScene::Ring(n) => ring(n, 1.0, &mut scene),
        RowScene::RingSmall(n) => ring(n, 0.005, &mut scene),
        RowScene::RingAway(n) => {
            ring(n, 1.0, &mut scene);
            for k in 0..n {
                let x = -4.0 + 8.0 * k as f64 / n as f64;
                // At y = 6, emitting upwards: every object lies behind it.
                scene.lights.push(
                    Emitter::new(
                        DVec3::new(x, 6.0, -0.5),
                        DVec3::new(0.0, 0.0, 1.0),
                        DVec3::new(0.4, 0.0, 0.0),
                        [5.0; 3],
                    )
                    .expect("the report's fixed lights are valid"),
                );
            }
        }
    }
    scene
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
    /// Rounds over all rows (interleaved), each row's frames pooled.
    pub rounds: usize,
}

/// `report gpu-timings`: GPU time per pass of every row, measured in one
/// run with the rows interleaved, as a Markdown table or JSON lines.
pub fn gpu_timings_table(o: &TimingOptions, out: &mut dyn Write) -> Result<(), ReportError> {
    let scene = crate::scene::demo::scene()?;
    let e = scene
        .environment
        .as_ref()
        .expect("the demo has an environment");
    let env = e.load(Cache::from_env())?;
    let gpu = Gpu::new(&GpuOptions::default())?;
    let mut renderer = Renderer::new(&gpu)?;
    let mut rows = timing_rows();
    let keep = |r: &Row| {
        r.label.starts_with("trivial")
            || r.point
            || o.rows.is_empty()
            || o.rows.iter().any(|f| r.label.contains(f.as_str()))
    };
    rows.retain(keep);
    // A budgeted row says what it chose on the demo's map; a budget the map
    // refuses is left out, with a line saying so.
    let mut kept = Vec::new();
    for mut r in rows {
        match r.env.map(|m| env.budget_choice(m)) {
            Some(Err(e)) => eprintln!("closedlight: {}: left out: {e}", r.label),
            Some(Ok(Some(choice))) => {
                r.label = format!("{} ({choice})", r.label);
                // A budget method beside the fixed method its technique
                // names (env-dct-auto: the uniform env-dct:K it starts from).
                let companion = match r.env {
                    Some(m) => m.technique().timing_companion(&env, m.param())?,
                    None => None,
                };
                let budget = r.env;
                kept.push(r);
                if let (Some(c), Some(b)) = (companion, budget) {
                    kept.push(Row::new(
                        format!("env {c} ({b}'s uniform K)"),
                        None,
                        Some(c),
                    ));
                }
            }
            _ => kept.push(r),
        }
    }
    let rows = kept;
    if !o.json {
        print_header(o, &gpu.device_name, out)?;
    }
    let samples = measure(&rows, &scene, &env, &mut renderer, o)?;
    print_rows(&rows, &samples, o.json, out)
}

/// Every row: the two baselines, each closed form, each environment and
/// glossy environment method at its registry timing parameters, full
/// frames, light counts and the omissions.
fn timing_rows() -> Vec<Row> {
    let mut rows = vec![
        Row::new("trivial (G-buffer read, no light)", None, None),
        Row {
            point: true,
            ..Row::new("point light (timing baseline)", None, None)
        },
    ];
    for m in closed_form_methods() {
        rows.push(Row::new(format!("area {m}"), Some(m), None));
    }
    // The auto methods at their registry timing budgets.
    let autos: Vec<AreaMethod> = crate::methods::AREA_METHODS
        .iter()
        .filter(|e| e.param.is_some_and(|p| p.decades) && e.gpu.is_some())
        .flat_map(|e| {
            e.timing.iter().map(|&p| {
                crate::methods::spell(e, p)
                    .parse::<AreaMethod>()
                    .expect("registry names parse")
            })
        })
        .collect();
    for &m in &autos {
        rows.push(Row::new(format!("area {m}"), Some(m), None));
    }
    for e in crate::methods::ENV_METHODS {
        for p in e.timing {
            let m: EnvMethod = crate::methods::spell(e, *p)
                .parse()
                .expect("registry names parse");
            rows.push(Row::new(format!("env {m}"), None, Some(m)));
        }
    }
    for e in crate::methods::ENV_PHONG_METHODS {
        for p in e.timing {
            let m: EnvPhongMethod = crate::methods::spell(e, *p)
                .parse()
                .expect("registry names parse");
            rows.push(Row::new(format!("glossy {m}"), None, None).glossy(m));
        }
    }
    // The exact methods (the per-light and omission rows), and the full
    // frames of render's defaults (the area method with its E pair).
    let (lambert, phong) = (
        Some(Quantity::Irradiance.reference()),
        Some(Quantity::Lobe.reference()),
    );
    let area = AreaMethod::parse_frame(defaults::AREA).expect("the defaults parse");
    let env_m = EnvMethod::parse_frame(defaults::RENDER_ENV).expect("the defaults parse");
    let glossy = EnvPhongMethod::parse_frame(defaults::ENV_PHONG).expect("the defaults parse");
    let pair = area.map(AreaMethod::irradiance_method);
    let (a, e, pr) = (name(area), name(env_m), name(pair));
    rows.push(Row::new(format!("full: {pr} + {e}"), pair, env_m));
    rows.push(Row::new(format!("full: {a} + {e}"), area, env_m));
    let g = name(glossy);
    let mut full_glossy = Row::new(format!("full: {a} + {e} + {g}"), area, env_m);
    if let Some(m) = glossy {
        full_glossy = full_glossy.glossy(m);
    }
    rows.push(full_glossy);
    let modes = crate::technique::shadows::gpu_modes(|e| e.timing);
    for shadows in modes.into_iter().filter(|m| m.is_on()) {
        rows.push(Row {
            shadows,
            ..Row::new(format!("full: {a} + {e} + shadows {shadows}"), area, env_m)
        });
    }
    // Many lights: the time per light should stay about constant.
    for n in [1, 4, 16, 64] {
        for m in [lambert, phong] {
            rows.push(
                Row::new(format!("lights: {n} x {}", name(m)), m, None).scene(RowScene::Ring(n)),
            );
        }
    }
    for &m in &autos {
        rows.push(Row::new(format!("lights: 64 x {m}"), Some(m), None).scene(RowScene::Ring(64)));
    }
    // Lights small against their distance: where a budget shades a whole
    // light by a cheap form (docs/math.md section 15.1).
    for m in [lambert, phong]
        .into_iter()
        .chain(autos.iter().copied().map(Some))
    {
        rows.push(
            Row::new(format!("lights: 64 small x {}", name(m)), m, None)
                .scene(RowScene::RingSmall(64)),
        );
    }
    rows.extend(omission_rows(lambert, phong));
    rows
}

/// A row's method as its label writes it (`none` for no method).
fn name(m: Option<impl std::fmt::Display>) -> String {
    m.map_or_else(|| crate::methods::NONE_NAME.to_string(), |m| m.to_string())
}

/// Each omission: the same scene with it (the default) and without it.
fn omission_rows(lambert: Option<AreaMethod>, phong: Option<AreaMethod>) -> Vec<Row> {
    let mut rows = Vec::new();
    let without = |f: fn(&mut Omissions)| {
        let mut o = Omissions::ALL;
        f(&mut o);
        o
    };
    let (l, p) = (name(lambert), name(phong));
    let omissions: [(String, RowScene, Option<AreaMethod>, Omissions); 5] = [
        (
            format!("no specular code (matte demo, {p})"),
            RowScene::Matte,
            phong,
            without(|o| o.specular = false),
        ),
        (
            format!("no punctual-light loop (demo, {l})"),
            RowScene::Demo,
            lambert,
            without(|o| o.punctual_loop = false),
        ),
        (
            format!("light culling (16 lights + 16 facing away, {l})"),
            RowScene::RingAway(16),
            lambert,
            without(|o| o.light_culling = false),
        ),
        (
            format!("horizon early out (16 lights, {p})"),
            RowScene::Ring(16),
            phong,
            without(|o| o.horizon_early_out = false),
        ),
        (
            format!("near-plane forms (demo, {p})"),
            RowScene::Demo,
            phong,
            without(|o| o.planar_forms = false),
        ),
    ];
    for (what, scene, area, off) in omissions {
        rows.push(Row::new(format!("omit: {what}: on"), area, None).scene(scene));
        rows.push(
            Row::new(format!("omit: {what}: off"), area, None)
                .scene(scene)
                .omit(off),
        );
    }
    rows
}

fn print_header(o: &TimingOptions, device: &str, out: &mut dyn Write) -> Result<(), ReportError> {
    let (width, height, frames) = (o.width, o.height, o.frames);
    writeln!(
        out,
        "\n## GPU time per pass, {width}x{height}, demo scene, median of {} frames ({} round(s) of {frames}, rows interleaved) ({})\n",
        frames * o.rounds.max(1),
        o.rounds.max(1),
        device
    )?;
    writeln!(
        out,
        "| pass | shadow ms | G-buffer ms | lighting ms (min-max) | lighting vs point light | frame ms |"
    )?;
    writeln!(out, "|---|---|---|---|---|---|")?;
    Ok(())
}

/// Each row's frames, rows interleaved round by round, so that slow drifts
/// of a noisy machine spread over all of them; each row's frames pooled.
fn measure(
    rows: &[Row],
    scene: &Scene,
    env: &crate::env::Environment,
    renderer: &mut Renderer,
    o: &TimingOptions,
) -> Result<Vec<Vec<Timings>>, ReportError> {
    let (width, height, frames) = (o.width, o.height, o.frames);
    let mut scenes: Vec<(RowScene, Scene)> = Vec::new();
    for row in rows {
        if !scenes.iter().any(|(k, _)| *k == row.scene) {
            scenes.push((row.scene, row_scene(scene, row.scene)));
        }
    }
    let mut samples: Vec<Vec<Timings>> = vec![Vec::new(); rows.len()];
    let rounds = o.rounds.max(1);
    for round in 0..rounds {
        for (k, row) in rows.iter().enumerate() {
            let scene = &scenes
                .iter()
                .find(|(kind, _)| *kind == row.scene)
                .expect("made above")
                .1;
            let settings = RenderSettings {
                width,
                height,
                area_method: if row.point {
                    Some(crate::technique::area::BASELINE)
                } else {
                    row.area
                },
                textured_method: None,
                env_method: row.env,
                env_phong_method: row.glossy,
                exposure_ev: 0.0,
                env_rotation_deg: 0.0,
                tonemap: Default::default(),
                background: Default::default(),
                shadows: row.shadows,
                seed: 1,
                // Timings only: no copies to the CPU in the measured frames.
                readback: crate::render::Readback::NONE,
                omit: row.omit,
                budgets_per_pixel: false,
                accumulate: None,
                jitter: [0.0; 2],
                denoise: crate::render::Denoise::Off,
            };
            if round == 0 {
                renderer.render(scene, Some(env), &settings)?; // warm-up: driver shader compile
            }
            for _ in 0..frames.max(1) {
                samples[k].extend(renderer.render(scene, Some(env), &settings)?.timings);
            }
        }
    }
    Ok(samples)
}

/// The table (or JSON lines) from each row's frames; lighting times as
/// ratios to the point-light baseline's.
fn print_rows(
    rows: &[Row],
    samples: &[Vec<Timings>],
    json: bool,
    out: &mut dyn Write,
) -> Result<(), ReportError> {
    let point_ms = rows
        .iter()
        .zip(samples)
        .find(|(r, _)| r.point)
        .map_or(f64::NAN, |(_, t)| {
            spread(t.iter().map(|t| t.lighting_ms).collect()).0
        });
    for (row, t) in rows.iter().zip(samples) {
        let of = |f: fn(&Timings) -> f64| spread(t.iter().map(f).collect());
        let (sh, g, (l, lmin, lmax), total) = (
            of(|t| t.shadow_ms).0,
            of(|t| t.gbuffer_ms).0,
            of(|t| t.lighting_ms),
            of(|t| t.total_ms).0,
        );
        let ratio = l / point_ms;
        if json {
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
            // The trivial row runs before the point-light baseline exists.
            let ratio = if ratio.is_finite() {
                format!("{ratio:.2}")
            } else {
                "-".to_string()
            };
            writeln!(
                out,
                "| {} | {sh:.2} | {g:.2} | {l:.2} ({lmin:.1}-{lmax:.1}) | {ratio} | {total:.2} |",
                row.label,
            )?;
        }
    }
    Ok(())
}
