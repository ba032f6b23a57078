//! `closedlight report`: error against run time for every rectangle-light
//! method, and the numerical-stability tables (stiff cases, f32 error).
//!
//! Error is always against the exact value of the same quantity (`E` from
//! `lambert-exact`, `S` from `phong-exact`, both pinned to quadrature by the
//! tests); times are CPU nanoseconds per evaluation measured in the same run,
//! so ratios between methods are meaningful even on a noisy machine.

pub mod env;
pub mod gpu;
pub mod gpu_error;
pub mod gpu_stiff;

use crate::rng::Rng;
use crate::shading::monte_carlo::{Integrand, mc_area, mc_solid_angle};
use crate::shading::{
    AreaMethod, DistanceModel, Emitter, LightGeom, Real, V3, area_lambert as al, area_phong as ap,
    closed_form_methods,
};
use glam::DVec3;
use std::io::Write;
use std::time::Instant;

/// The median, min and max of `v` (NaN for an empty `v`): how the GPU
/// reports give times.
pub(crate) fn spread(mut v: Vec<f64>) -> (f64, f64, f64) {
    if v.is_empty() {
        return (f64::NAN, f64::NAN, f64::NAN);
    }
    v.sort_by(|a, b| a.total_cmp(b));
    (v[v.len() / 2], v[0], v[v.len() - 1])
}

/// One shading configuration.
#[derive(Debug, Clone)]
pub struct Case {
    pub name: String,
    pub light: Emitter,
    pub p: DVec3,
    pub n: DVec3,
    pub r: DVec3,
    pub s: u32,
}

/// The mean kernel of `method` in precision `T` (closed forms only; Monte
/// Carlo is handled by the caller).
pub fn mean_kernel<T: Real>(method: AreaMethod, c: &Case) -> T {
    let g: LightGeom<T> = c.light.geom();
    let (p, n, r) = (V3::from_d(c.p), V3::from_d(c.n), V3::from_d(c.r));
    match method {
        AreaMethod::LambertExact => al::lambert_exact(&g, p, n),
        AreaMethod::LambertPaper(m) => al::lambert_paper(&g, p, n, m),
        AreaMethod::PhongExact => ap::phong_exact(&g, p, n, r, c.s),
        AreaMethod::PhongPaperTrinomial(m) => ap::phong_paper_trinomial(&g, p, n, r, c.s, m),
        AreaMethod::PhongPaperStable(m) => ap::phong_paper_stable(&g, p, n, r, T::c(c.s as f64), m),
        AreaMethod::McArea(_) | AreaMethod::McSolidAngle(_) => T::nan(),
    }
}

fn orthonormal(n: DVec3) -> (DVec3, DVec3) {
    let a = if n.x.abs() < 0.9 { DVec3::X } else { DVec3::Y };
    let t = n.cross(a).normalize();
    (t, n.cross(t))
}

/// Random unit-area lights at a fixed `d^2/A` (distance to the centre), within
/// 70 degrees of the normal `+z` at `p = 0`, tilted up to 45 degrees from facing
/// `p`, aspect 1:2 to 2:1; the lobe axis `R` within ~15 degrees of the light.
pub fn cases_at(d2_over_a: f64, s: u32, count: usize, seed: u64) -> Vec<Case> {
    let mut rng = Rng::new(seed);
    let n = DVec3::Z;
    (0..count)
        .map(|i| {
            let cos_max = 70f64.to_radians().cos();
            let z = rng.range(cos_max, 1.0);
            let phi = rng.range(0.0, std::f64::consts::TAU);
            let rr = (1.0 - z * z).sqrt();
            let dir = DVec3::new(rr * phi.cos(), rr * phi.sin(), z);
            let centre = dir * d2_over_a.sqrt();
            let tilt = rng.range(0.0, 45f64.to_radians());
            let (t, b) = orthonormal(-dir);
            let az = rng.range(0.0, std::f64::consts::TAU);
            let nl = -dir * tilt.cos() + (t * az.cos() + b * az.sin()) * tilt.sin();
            let (u1, u2) = orthonormal(nl);
            let aspect = rng.range(0.5, 2.0);
            let (e1, e2) = (u1 * aspect.sqrt(), u2 / aspect.sqrt());
            let (e1, e2) = if e1.cross(e2).dot(nl) > 0.0 {
                (e1, e2)
            } else {
                (e2, e1)
            };
            let light = Emitter::new(centre - (e1 + e2) * 0.5, e1, e2, [1.0; 3])
                .expect("unit-area light is valid");
            let r = (dir + rng.unit_vector() * 0.25).normalize();
            let r = if r.dot(n) > 0.0 { r } else { dir };
            Case {
                name: format!("random-{i}"),
                light,
                p: DVec3::ZERO,
                n,
                r,
                s,
            }
        })
        .collect()
}

/// The named stiff configurations every method must survive (also used by
/// `tests/area_stiff.rs`). `p = 0`, `n = +z` unless the case is about them.
pub fn stiff_cases() -> Vec<Case> {
    let sq = |corner: DVec3, e1: DVec3, e2: DVec3| Emitter::new(corner, e1, e2, [1.0; 3]).unwrap();
    // A unit square at height 1 facing down (-z), centred over `x0`.
    let above = |x0: f64, size: f64, height: f64| {
        sq(
            DVec3::new(x0 - size / 2.0, -size / 2.0, height),
            DVec3::new(0.0, size, 0.0),
            DVec3::new(size, 0.0, 0.0),
        )
    };
    let toward = |l: &Emitter| (l.corner() + (l.edge1() + l.edge2()) * 0.5).normalize();
    let case = |name: &str, light: Emitter, n: DVec3, r: Option<DVec3>, s: u32| {
        let r = r.unwrap_or_else(|| toward(&light));
        Case {
            name: name.into(),
            light,
            p: DVec3::ZERO,
            n: n.normalize(),
            r,
            s,
        }
    };
    let z = DVec3::Z;
    // A light standing on the horizon: corner at z = 0, tilted 30 degrees.
    let standing = sq(
        DVec3::new(0.5, -0.5, 0.0),
        DVec3::new(0.0, 1.0, 0.0),
        DVec3::new(0.5, 0.0, 0.866_025_403_784_438_6),
    );
    let standing = Emitter::new(
        standing.corner(),
        standing.edge2(),
        standing.edge1(),
        [1.0; 3],
    )
    .map(|l| {
        if l.normal().dot(-l.corner()) > 0.0 {
            l
        } else {
            standing.clone()
        }
    })
    .unwrap();
    // Corner exactly on the horizon, the rest above it.
    let corner_on = {
        let c = DVec3::new(0.3, 0.2, 0.0);
        let e1 = DVec3::new(0.8, 0.0, 0.6);
        let e2 = DVec3::new(0.0, 0.9, 0.4);
        let l = sq(c, e1, e2);
        if l.normal().dot(-c) > 0.0 {
            l
        } else {
            sq(c, e2, e1)
        }
    };
    let parallel = |tilt: f64| {
        // edge1 along x with n.e1 = tilt; the light crosses the horizon
        let c = DVec3::new(-0.5, 0.8, -0.3);
        let e1 = DVec3::new(1.0, 0.0, tilt);
        let e2 = DVec3::new(0.0, 0.2, 1.0);
        let l = sq(c, e1, e2);
        if l.normal().dot(-c) > 0.0 {
            l
        } else {
            sq(c, e2, e1)
        }
    };
    let off_axis_small = above(0.0, 0.05, 2.0);
    let r30 = DVec3::new(30f64.to_radians().sin(), 0.0, 30f64.to_radians().cos());
    let edge_mid = {
        let l = above(0.3, 1.0, 1.0);
        (l.corner() + l.edge1() * 0.5).normalize()
    };
    vec![
        case("corner exactly on the horizon", corner_on, z, None, 20),
        case(
            "edge parallel to the horizon, n.e1 = 0",
            parallel(0.0),
            z,
            None,
            20,
        ),
        case(
            "edge parallel to the horizon, n.e1 = 1e-12",
            parallel(1e-12),
            z,
            None,
            20,
        ),
        case(
            "light standing on the horizon (edge in it)",
            standing,
            z,
            None,
            20,
        ),
        case(
            "area 1e-12 at distance 1",
            above(0.2, 1e-6, 1.0),
            z,
            None,
            20,
        ),
        case("area 1e6 at distance 1", above(0.0, 1e3, 1.0), z, None, 20),
        case(
            "distance 1e-6 (unit light)",
            above(0.0, 1.0, 1e-6),
            z,
            None,
            20,
        ),
        case(
            "distance 1e6 (unit light)",
            above(0.0, 1.0, 1e6),
            z,
            None,
            20,
        ),
        case("shininess 0", above(0.4, 1.0, 1.5), z, None, 0),
        case("shininess 1", above(0.4, 1.0, 1.5), z, None, 1),
        case("shininess 1e3", above(0.4, 1.0, 1.5), z, None, 1000),
        case("shininess 1e4", above(0.4, 1.0, 1.5), z, None, 10000),
        case(
            "grazing normal (89.9 deg to the light)",
            above(0.0, 0.5, 2.0),
            DVec3::new(1.0, 0.0, 0.001745),
            None,
            20,
        ),
        case(
            "normal exactly perpendicular to the light's centre",
            above(0.0, 0.5, 2.0),
            DVec3::X,
            None,
            20,
        ),
        case(
            "R exactly on the light's edge",
            above(0.3, 1.0, 1.0),
            z,
            Some(edge_mid),
            50,
        ),
        case(
            "small light 30 deg off the lobe axis, s = 100",
            off_axis_small,
            z,
            Some(r30),
            100,
        ),
    ]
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

fn exact_of(method: AreaMethod) -> AreaMethod {
    if method.is_phong() {
        AreaMethod::PhongExact
    } else {
        AreaMethod::LambertExact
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
    let mut methods: Vec<AreaMethod> = closed_form_methods();
    methods.extend([
        AreaMethod::McArea(16),
        AreaMethod::McArea(256),
        AreaMethod::McSolidAngle(16),
        AreaMethod::McSolidAngle(256),
    ]);
    let exact_ns = |m: AreaMethod| time_method(m, &sets[1], false);
    let (lambert_ns, phong_ns) = (
        exact_ns(AreaMethod::LambertExact),
        exact_ns(AreaMethod::PhongExact),
    );
    for method in methods {
        let mut row = format!("| {method} |");
        for set in &sets {
            let mut errs: Vec<f64> = set
                .iter()
                .map(|c| {
                    let exact = mean_kernel::<f64>(exact_of(method), c);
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
    let g = c.light.geom::<f64>();
    let mut rng = Rng::new(seed);
    match method {
        AreaMethod::McArea(k) => mc_area(&g, c.p, c.n, &f, k, &mut rng).mean,
        AreaMethod::McSolidAngle(k) => mc_solid_angle(&g, c.p, c.n, &f, k, &mut rng).mean,
        m => mean_kernel::<f64>(m, c),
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
            if matches!(m, AreaMethod::PhongPaperTrinomial(_)) && c.s > ap::TRINOMIAL_MAX_SHININESS
            {
                row += " n/a (s > 1000) |";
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

/// Median f32 relative error of the trinomial expansion (vs the stable
/// evaluation of the same integral in f64) over `count` configurations at
/// `d^2/A = 4`, for shininess `s`.
pub fn trinomial_f32_median_error(s: u32, count: usize) -> f64 {
    let mut errs: Vec<f64> = cases_at(4.0, s, count, 77)
        .iter()
        .map(|c| {
            let want = mean_kernel::<f64>(AreaMethod::PhongPaperStable(DistanceModel::Mean), c);
            let got =
                mean_kernel::<f32>(AreaMethod::PhongPaperTrinomial(DistanceModel::Mean), c) as f64;
            rel_err(got, want)
        })
        .collect();
    median(&mut errs)
}

/// The first integer shininess at which the f32 trinomial's median error passes 1%.
pub fn trinomial_f32_threshold(count: usize) -> Option<u32> {
    (0..=ap::TRINOMIAL_MAX_SHININESS).find(|&s| trinomial_f32_median_error(s, count) > 0.01)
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
    #[error("the validation layer reported {0} message(s); the first: {1}")]
    Validation(usize, String),
    #[error("report gpu-error needs --out DIR")]
    MissingOut,
    #[error(
        "unknown report table {0:?} (expected area-error, stiff, trinomial-f32, env-error, gpu-timings, gpu-stiff, gpu-error, all)"
    )]
    UnknownTable(String),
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
        }
    }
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
        let timing = gpu::TimingOptions {
            width: 1024,
            height: 1024,
            frames: count.clamp(1, 100),
            json: options.json,
            rows: options.rows.clone(),
            rounds: options.rounds,
        };
        gpu::gpu_timings_table(&timing, out)?;
        any = true;
    }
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
        gpu_error::gpu_error_report(&o, out)?;
        any = true;
    }
    if !any {
        return Err(ReportError::UnknownTable(which.to_string()));
    }
    Ok(())
}
