//! `closedlight report`: error against run time for every rectangle-light
//! method, and the numerical-stability tables (stiff cases, f32 error).
//!
//! Error is always against the exact value of the same quantity (`E` from
//! `lambert-exact`, `S` from `phong-exact`, both pinned to quadrature by the
//! tests); times are CPU nanoseconds per evaluation measured in the same run,
//! so ratios between methods are meaningful even on a noisy machine.

pub mod denoise;
pub mod dynamic_env;
pub mod env;
pub mod gpu;
pub mod gpu_error;
pub mod gpu_stiff;
pub mod preview;

use crate::rng::Rng;
use crate::shading::monte_carlo::Integrand;
use crate::technique::area::phong_paper_trinomial::{
    trinomial_f32_median_error, trinomial_f32_threshold,
};
use crate::technique::{
    AreaMethod, Case, Quantity, cases_at, closed_form_methods, mean_kernel, stiff_cases,
};
use std::io::Write;
use std::time::Instant;

/// `Ok` if the validation layer reported nothing on `gpu`, else its count
/// and first message (on one line): every GPU report ends on it.
pub(crate) fn validated(gpu: &crate::gpu::Gpu) -> Result<(), ReportError> {
    let messages = gpu.validation_messages();
    match messages.first() {
        Some(first) => Err(ReportError::Validation(
            messages.len(),
            first.replace('\n', " "),
        )),
        None => Ok(()),
    }
}

/// A fresh device (the validation layer on if asked) and a renderer on
/// it: how every GPU report starts.
pub(crate) fn device(
    validation: bool,
) -> Result<(std::sync::Arc<crate::gpu::Gpu>, crate::render::Renderer), ReportError> {
    let gpu = crate::gpu::Gpu::new(&crate::gpu::GpuOptions {
        validation,
        ..Default::default()
    })?;
    let renderer = crate::render::Renderer::new(&gpu)?;
    Ok((gpu, renderer))
}

/// The scenes `render`'s default is judged on (README's pictures): the
/// demo, the bundled model under the forest map, `reflective.toml`.
pub(crate) fn default_scenes() -> Result<Vec<(&'static str, crate::scene::Scene)>, ReportError> {
    let mut model = crate::scene::Scene::from_model(&crate::scene::demo::bundled_model(), None)?;
    model.environment = Some(crate::scene::EnvironmentRef::equirect(
        "assets/env/forest.exr".as_ref(),
    ));
    Ok(vec![
        ("demo", crate::scene::demo::scene()?),
        ("suzanne.glb --env forest.exr", model),
        (
            "reflective.toml",
            crate::scene::Scene::load(std::path::Path::new("assets/scenes/reflective.toml"))?,
        ),
    ])
}

/// `render`'s default methods at `size`, the HDR image alone read back:
/// what the reports that judge `render`'s picture start from.
pub(crate) fn render_defaults(size: (u32, u32)) -> crate::render::RenderSettings {
    use crate::methods::defaults;
    use crate::technique::{AreaMethod, EnvMethod, EnvPhongMethod, TexturedMethod};
    let ok = "the defaults parse";
    crate::render::RenderSettings {
        width: size.0,
        height: size.1,
        area_method: AreaMethod::parse_frame(defaults::AREA).expect(ok),
        textured_method: TexturedMethod::parse_frame(defaults::TEXTURED).expect(ok),
        env_method: EnvMethod::parse_frame(defaults::RENDER_ENV).expect(ok),
        env_phong_method: EnvPhongMethod::parse_frame(defaults::ENV_PHONG).expect(ok),
        readback: crate::render::Readback {
            hdr: true,
            ..crate::render::Readback::NONE
        },
        ..crate::render::RenderSettings::default()
    }
}

/// The median, min and max of `v` (NaN for an empty `v`): how the GPU
/// reports give times.
pub(crate) fn spread(mut v: Vec<f64>) -> (f64, f64, f64) {
    if v.is_empty() {
        return (f64::NAN, f64::NAN, f64::NAN);
    }
    v.sort_by(|a, b| a.total_cmp(b));
    (v[v.len() / 2], v[0], v[v.len() - 1])
}

fn median(v: &mut [f64]) -> f64 {
    v.sort_by(f64::total_cmp);
    if v.is_empty() {
        f64::NAN
    } else {
        v[v.len() / 2]
    }
}

fn rel_err(x: f64, r: f64) -> f64 {
    if r == 0.0 {
        if x == 0.0 { 0.0 } else { f64::INFINITY }
    } else {
        (x - r).abs() / r.abs()
    }
}

/// Error of every method against the exact value at `d^2/A = 1, 4, 16, 64`,
/// with CPU time per evaluation.
pub fn area_error_table(count: usize, s: u32, out: &mut dyn Write) -> std::io::Result<()> {
    let ratios = [1.0, 4.0, 16.0, 64.0];
    let sets: Vec<Vec<Case>> = ratios
        .iter()
        .enumerate()
        .map(|(i, &q)| cases_at(q, s, count, 1000 + i as u64))
        .collect();
    writeln!(
        out,
        "\n## Rectangle lights: relative error vs exact, s = {s}, {count} random unit-area lights per d^2/A\n"
    )?;
    writeln!(
        out,
        "| method | d2/A=1 median | max | 4 median | max | 16 median | max | 64 median | max | ns/eval | time vs exact |"
    )?;
    writeln!(out, "|---|---|---|---|---|---|---|---|---|---|---|")?;
    let methods = crate::technique::area::report_methods();
    let exact_ns = |m: AreaMethod| time_method(m, &sets[1], false);
    let (lambert_ns, phong_ns) = (
        exact_ns(Quantity::Irradiance.reference()),
        exact_ns(Quantity::Lobe.reference()),
    );
    for method in methods {
        let mut row = format!("| {method} |");
        for set in &sets {
            let mut errs: Vec<f64> = set
                .iter()
                .map(|c| {
                    let exact = mean_kernel::<f64>(method.reference(), c);
                    rel_err(eval_f64(method, c, false, 7), exact)
                })
                .collect();
            let max = errs.iter().cloned().fold(0.0, f64::max);
            row += &format!(" {:.2e} | {:.2e} |", median(&mut errs), max);
        }
        let ns = time_method(method, &sets[1], false);
        let base = if method.is_phong() {
            phong_ns
        } else {
            lambert_ns
        };
        row += &format!(" {ns:.0} | {:.2} |", ns / base);
        writeln!(out, "{row}")?;
    }
    writeln!(
        out,
        "\nMonte Carlo rows estimate E (`lambert-exact` is their reference); times at d2/A = 4."
    )?;
    Ok(())
}

/// A method's value in f64; Monte Carlo estimates `E` (or `S` with `lobe`).
fn eval_f64(method: AreaMethod, c: &Case, lobe: bool, seed: u64) -> f64 {
    let f = if lobe {
        Integrand::Lobe {
            r: c.r,
            shininess: c.s as f64,
        }
    } else {
        Integrand::Irradiance
    };
    match method.technique().sampler() {
        Some(sample) => {
            let k = method.param().unwrap_or(1);
            sample(&c.light.geom(), c.p, c.n, &f, None, k, &mut Rng::new(seed)).mean
        }
        None => mean_kernel::<f64>(method, c),
    }
}

/// Mean CPU time per evaluation in ns over `cases` (the best of 3 passes).
fn time_method(method: AreaMethod, cases: &[Case], lobe: bool) -> f64 {
    let mut best = f64::INFINITY;
    for _ in 0..3 {
        let t = Instant::now();
        let mut acc = 0.0;
        for c in cases {
            acc += eval_f64(method, c, lobe, 1);
        }
        std::hint::black_box(acc);
        best = best.min(t.elapsed().as_nanos() as f64 / cases.len() as f64);
    }
    best
}

/// f32 relative error of each closed form (vs the same method in f64) on the stiff cases.
pub fn stiff_table(out: &mut dyn Write) -> std::io::Result<()> {
    writeln!(
        out,
        "\n## Stiff cases: f64 value (mean kernel, E or S per unit intensity) and f32 relative error vs f64\n"
    )?;
    let mut header = "| case | s |".to_string();
    let closed = closed_form_methods();
    for &m in &closed {
        header += &format!(" {m} |");
    }
    writeln!(out, "{header}")?;
    writeln!(out, "|---|---|{}", "---|".repeat(closed.len()))?;
    for c in stiff_cases() {
        let mut row = format!("| {} | {} |", c.name, c.s);
        for &m in &closed {
            if let Some(max) = m.integer_shininess_max().filter(|&max| c.s as f64 > max) {
                row += &format!(" n/a (s > {max}) |");
                continue;
            }
            let v64 = mean_kernel::<f64>(m, &c);
            let v32 = mean_kernel::<f32>(m, &c) as f64;
            row += &format!(" {v64:.3e} / {} |", fmt_err(rel_err(v32, v64)));
        }
        writeln!(out, "{row}")?;
    }
    Ok(())
}

fn fmt_err(e: f64) -> String {
    if e.is_nan() {
        "NaN".into()
    } else if e.is_infinite() {
        "inf".into()
    } else {
        format!("{e:.1e}")
    }
}

/// Runs the tables named by `which` (`area-error`, `stiff`, `trinomial-f32`, `all`).
/// Why a report could not be written.
#[derive(Debug, thiserror::Error)]
pub enum ReportError {
    #[error(transparent)]
    Io(#[from] std::io::Error),
    #[error(transparent)]
    Env(#[from] crate::env::EnvError),
    #[error(transparent)]
    Scene(#[from] crate::scene::SceneError),
    #[error(transparent)]
    Gpu(#[from] crate::gpu::GpuError),
    #[error(transparent)]
    Render(#[from] crate::render::RenderError),
    #[error(transparent)]
    Bvh(#[from] crate::bvh::BvhError),
    #[error("the validation layer reported {0} message(s); the first: {1}")]
    Validation(usize, String),
    #[error("report gpu-error needs --out DIR")]
    MissingOut,
    #[error(
        "unknown report table {0:?} (expected area-error, stiff, trinomial-f32, env-error, gpu-timings, denoise, preview, dynamic-env, gpu-stiff, gpu-error, all)"
    )]
    UnknownTable(String),
    #[error(
        "unknown gpu-error panel {0:?} (expected demo-area, plane, phong-sphere, model-area, demo-env, sphere-env, model-env, phong-sphere-env, model-env-glossy, shadowed, textured-plane, picture)"
    )]
    UnknownPanel(String),
}

/// What `closedlight report` was asked for besides the table.
#[derive(Clone, Debug)]
pub struct ReportOptions {
    /// Configurations per bucket, random normals, or (gpu-timings) frames per row.
    pub count: usize,
    /// gpu-timings, gpu-stiff: JSON lines instead of Markdown.
    pub json: bool,
    /// gpu-timings: label filters (empty: every row).
    pub rows: Vec<String>,
    /// gpu-timings: interleaved rounds over all rows.
    pub rounds: usize,
    /// gpu-stiff, gpu-error: the Vulkan validation layer on (any message fails it).
    pub validation: bool,
    /// gpu-error: the output directory (required there).
    pub out: Option<std::path::PathBuf>,
    /// gpu-error: timed frames per row (default 10, `quick` 3).
    pub frames: Option<usize>,
    /// gpu-error: the quick subset.
    pub quick: bool,
    /// gpu-error: image size (default 256x256, `quick` 64x64).
    pub size: Option<(u32, u32)>,
    /// gpu-error: the panels to run, by their kebab-case names (empty: all).
    pub panels: Vec<String>,
}

impl Default for ReportOptions {
    fn default() -> Self {
        ReportOptions {
            count: 400,
            json: false,
            rows: Vec::new(),
            rounds: 1,
            validation: false,
            out: None,
            frames: None,
            quick: false,
            size: None,
            panels: Vec::new(),
        }
    }
}

/// The tables of whole frames at one size (not part of `all`: each needs
/// a Vulkan device and takes a minute or more on lavapipe): whether
/// `which` was one.
fn frame_tables(
    which: &str,
    options: &ReportOptions,
    out: &mut dyn Write,
) -> Result<bool, ReportError> {
    let (json, validation) = (options.json, options.validation);
    match which {
        "denoise" => {
            let size = options.size.unwrap_or((128, 128));
            denoise::denoise_table(size, json, validation, out)?;
        }
        "preview" => {
            let size = options.size.unwrap_or((512, 512));
            preview::preview_table(size, 30.0, json, validation, out)?;
        }
        "dynamic-env" => {
            let size = options.size.unwrap_or((128, 128));
            let dir = options.out.as_deref();
            let flags = (json, validation, options.quick);
            dynamic_env::dynamic_env_table(size, flags, dir, out)?;
        }
        _ => return Ok(false),
    }
    Ok(true)
}

pub fn run(which: &str, options: &ReportOptions, out: &mut dyn Write) -> Result<(), ReportError> {
    let count = options.count;
    let all = which == "all";
    let mut any = false;
    if all || which == "area-error" {
        area_error_table(count, 20, out)?;
        area_error_table(count, 100, out)?;
        any = true;
    }
    if all || which == "stiff" {
        stiff_table(out)?;
        any = true;
    }
    if all || which == "trinomial-f32" {
        writeln!(
            out,
            "\n## f32 trinomial expansion: median relative error at d2/A = 4 ({count} lights)\n"
        )?;
        writeln!(out, "| s | median f32 error |\n|---|---|")?;
        for s in [1, 2, 4, 6, 8, 10, 12, 16, 20, 30, 40] {
            writeln!(
                out,
                "| {s} | {:.2e} |",
                trinomial_f32_median_error(s, count)
            )?;
        }
        match trinomial_f32_threshold(count) {
            Some(s) => writeln!(out, "\nFirst shininess above 1% median f32 error: s = {s}")?,
            None => writeln!(
                out,
                "\nThe f32 trinomial stays below 1% median error up to s = 1000"
            )?,
        }
        any = true;
    }
    if all || which == "env-error" {
        env::env_error_table(
            &crate::scene::demo::bundled_maps(),
            count,
            crate::env::DEFAULT_CUBE_SIZE,
            out,
        )?;
        any = true;
    }
    if which == "gpu-timings" {
        // Not part of `all`: it needs a Vulkan device and takes minutes at 1024^2.
        let (width, height) = options.size.unwrap_or((1024, 1024));
        let timing = gpu::TimingOptions {
            width,
            height,
            frames: count.clamp(1, 100),
            json: options.json,
            rows: options.rows.clone(),
            rounds: options.rounds,
        };
        gpu::gpu_timings_table(&timing, out)?;
        any = true;
    }
    any |= frame_tables(which, options, out)?;
    if which == "gpu-stiff" {
        // Not part of `all`: it needs a Vulkan device.
        gpu_stiff::gpu_stiff_table(options.json, options.validation, out)?;
        any = true;
    }
    if which == "gpu-error" {
        // Not part of `all`: it needs a Vulkan device and writes a directory.
        let dir = options.out.clone().ok_or(ReportError::MissingOut)?;
        let mut o = gpu_error::GpuErrorOptions::new(dir, options.quick);
        o.validation = options.validation;
        if let Some(f) = options.frames {
            o.frames = f.clamp(1, 1000);
        }
        if let Some((w, h)) = options.size {
            (o.width, o.height) = (w, h);
        }
        // The picture panel measures whole accumulated renders, not the
        // lighting pass: its own run and outputs.
        let picture = options.panels.iter().any(|p| p == "picture");
        for name in options.panels.iter().filter(|p| *p != "picture") {
            let family = gpu_error::Family::ALL
                .into_iter()
                .find(|f| f.name() == name)
                .ok_or_else(|| ReportError::UnknownPanel(name.clone()))?;
            o.panels.push(family);
        }
        if !picture || !o.panels.is_empty() {
            gpu_error::gpu_error_report(&o, out)?;
        }
        if picture {
            // Its reference costs about 10 ms a ray: 48x48 unless asked.
            let (width, height) = options.size.unwrap_or(gpu_error::PICTURE_SIZE);
            let o = gpu_error::GpuErrorOptions { width, height, ..o };
            gpu_error::picture_panel(&o, out)?;
        }
        any = true;
    }
    if !any {
        return Err(ReportError::UnknownTable(which.to_string()));
    }
    Ok(())
}
