//! `closedlight report gpu-error`: error against GPU time for every GPU
//! method, measured in one run on one device (docs/math.md section 10.1).
//!
//! Every (scene, method) row renders a warm-up frame and `frames` timed
//! frames (shadows off, the HDR image read back), then one more frame with
//! the G-buffer AOVs read back. The compared image is the last timed
//! frame's; the AOV frame gives the G-buffer the lighting pass read, from
//! which the reference is computed in f64 by the exact method of the same
//! quantity (`lambert-exact`, `phong-exact`, `env-reference`), never by the
//! method under test. The AOV frame's image is checked to be bit-identical
//! to the timed one (`timed_image_identical`). Environment rows are also
//! compared with `env-reference-source` (the equirect's own texels) on a
//! subsample of pixels, since that sum costs ~20 ms per normal.
//!
//! Outputs in the directory: `report.md`, `results.json` (one object per
//! scene x method), `pareto.json`, `pareto.svg`, `pareto.png`, `paper.json`,
//! `errors/<scene>__<method>.png` and `scenes/<scene>__<reference>.png`
//! (each reference image, tone-mapped: what the scene looks like).

pub mod paper;
pub mod plot;

use super::{ReportError, spread};
use crate::env::cache::Cache;
use crate::env::{EnvMethod, Environment};
use crate::gpu::{Gpu, GpuOptions};
use crate::methods::{self, ENV_METHODS};
use crate::render::error::{ErrorSummary, error_image, frame_error, pixel_error, reference_image};
use crate::render::{Frame, Readback, RenderSettings, Renderer};
use crate::scene::{EnvironmentRef, Scene};
use crate::shading::{AreaMethod, closed_form_methods};
use std::collections::HashMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// A row whose warm-up frame's lighting pass takes longer than this (ms)
/// is timed over at most [`SLOW_FRAMES`] frames (its `frames` says so).
pub const SLOW_MS: f64 = 1000.0;
pub const SLOW_FRAMES: usize = 3;

/// What `report gpu-error` renders.
#[derive(Clone, Debug)]
pub struct GpuErrorOptions {
    /// The output directory (created).
    pub out: PathBuf,
    /// Timed frames per row, after one warm-up frame.
    pub frames: usize,
    /// The subset a test runs (under a minute on lavapipe).
    pub quick: bool,
    pub width: u32,
    pub height: u32,
    /// The Vulkan validation layer on; any message fails the report.
    pub validation: bool,
}

impl GpuErrorOptions {
    /// The defaults: 10 frames at 256x256, or 3 frames at 64x64 with `quick`.
    pub fn new(out: PathBuf, quick: bool) -> GpuErrorOptions {
        let (size, frames) = if quick { (64, 3) } else { (256, 10) };
        GpuErrorOptions {
            out,
            frames,
            quick,
            width: size,
            height: size,
            validation: false,
        }
    }
}

/// A panel of the Pareto chart: scenes that differ in one parameter.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Family {
    /// The demo (glossy sphere on a floor) under its rectangle light.
    DemoArea,
    /// A Lambertian plane under two square lights (warm, cool) at `d^2/A`.
    Plane,
    /// A purely specular Phong sphere under a rectangle light, per `s`.
    PhongSphere,
    /// The bundled glTF model under its default rectangle light.
    ModelArea,
    /// The demo under each bundled map.
    DemoEnv,
    /// A Lambertian sphere under each bundled map (the paper's Table II).
    SphereEnv,
    /// The bundled glTF model under each bundled map.
    ModelEnv,
}

impl Family {
    pub const ALL: [Family; 7] = [
        Family::DemoArea,
        Family::Plane,
        Family::PhongSphere,
        Family::ModelArea,
        Family::DemoEnv,
        Family::SphereEnv,
        Family::ModelEnv,
    ];
    pub fn title(self) -> &'static str {
        match self {
            Family::DemoArea => "demo, rectangle light",
            Family::Plane => "Lambertian plane, d^2/A 0.25..64",
            Family::PhongSphere => "Phong sphere, s 1..1000",
            Family::ModelArea => "glTF model, rectangle light",
            Family::DemoEnv => "demo, environment maps",
            Family::SphereEnv => "Lambertian sphere, environment maps",
            Family::ModelEnv => "glTF model, environment maps",
        }
    }
    pub fn is_env(self) -> bool {
        matches!(self, Family::DemoEnv | Family::SphereEnv | Family::ModelEnv)
    }
}

/// One scene of the report.
pub struct ErrScene {
    /// File-name safe: `plane-d2a-0.25`, `demo-studio`.
    pub name: String,
    pub family: Family,
    pub scene: Scene,
    /// Index into the loaded maps (environment families).
    pub map: Option<usize>,
    /// `d^2/A` (plane) or `s` (Phong sphere).
    pub param: Option<f64>,
}

/// The exact method a row is compared against.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum RefKind {
    /// `lambert-exact` (E only: Lambert methods and the point baseline).
    Lambert,
    /// `lambert-exact` for E and `phong-exact` for S.
    Phong,
    /// `env-reference`, the cube's exact texel sum.
    Env,
}

impl RefKind {
    fn methods(self) -> (Option<AreaMethod>, Option<EnvMethod>) {
        match self {
            RefKind::Lambert => (Some(AreaMethod::LambertExact), None),
            RefKind::Phong => (Some(AreaMethod::PhongExact), None),
            RefKind::Env => (None, Some(EnvMethod::Reference)),
        }
    }
    fn name(self) -> &'static str {
        match self {
            RefKind::Lambert => "lambert-exact",
            RefKind::Phong => "phong-exact",
            RefKind::Env => "env-reference",
        }
    }
}

/// One method as a row renders it.
#[derive(Clone, Debug)]
pub struct Row {
    /// As on the render CLI (`lambert-exact`, `point`, `dct:4`).
    pub method: String,
    /// The registry entry's name (`env-dct`): the chart's colour.
    pub family: &'static str,
    pub area: Option<AreaMethod>,
    pub env: Option<EnvMethod>,
    pub point: bool,
    pub reference: RefKind,
}

impl Row {
    fn area(m: AreaMethod) -> Row {
        Row {
            method: m.to_string(),
            family: m.entry().name,
            area: Some(m),
            env: None,
            point: false,
            reference: if m.is_phong() {
                RefKind::Phong
            } else {
                RefKind::Lambert
            },
        }
    }
    fn point() -> Row {
        Row {
            method: "point".into(),
            family: "point",
            area: Some(AreaMethod::LambertExact),
            env: None,
            point: true,
            reference: RefKind::Lambert,
        }
    }
    fn env(m: EnvMethod) -> Row {
        let name = m.to_string();
        Row {
            method: name.strip_prefix("env-").unwrap_or(&name).to_string(),
            family: m.entry().name,
            area: None,
            env: Some(m),
            point: false,
            reference: RefKind::Env,
        }
    }
}

/// One (scene, method) result: what `results.json` holds.
#[derive(Clone, Debug, serde::Serialize)]
pub struct ResultRow {
    pub scene: String,
    pub scene_family: Family,
    /// `d^2/A` (plane) or `s` (Phong sphere).
    pub scene_param: Option<f64>,
    /// As on the render CLI.
    pub method: String,
    /// The registry entry.
    pub method_family: String,
    /// `area` or `env`.
    pub kind: &'static str,
    /// Median lighting-pass GPU time over the timed frames, and its spread.
    pub gpu_ms: f64,
    pub gpu_ms_min: f64,
    pub gpu_ms_max: f64,
    /// The same scene's trivial pass (G-buffer read, no light) and point-light pass.
    pub trivial_ms: f64,
    pub point_ms: f64,
    pub ratio_to_point: f64,
    pub ratio_to_trivial: f64,
    /// `rel_rms`, `rel_p99`, `rel_max`, `psnr_db`, `reference`, `pixels`
    /// (flattened into the row, as `render --error-vs` prints them).
    #[serde(flatten)]
    pub error: ErrorSummary,
    /// Environment rows: relative RMS against `env-reference-source` on a
    /// pixel subsample (same per-pixel measure).
    pub rel_rms_source: Option<f64>,
    pub source_pixels: Option<usize>,
    pub frames: usize,
    pub width: u32,
    pub height: u32,
    /// Relative to the output directory.
    pub error_image: String,
    /// The AOV frame's image equals the last timed frame's, bit for bit.
    pub timed_image_identical: bool,
}

/// A scene's timing baselines.
#[derive(Clone, Copy, Debug)]
struct Baselines {
    trivial: (f64, f64, f64),
    point: (f64, f64, f64),
}

/// Map names (`studio`) from their paths.
fn map_name(p: &Path) -> String {
    p.file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "map".into())
}

fn env_ref(path: &Path) -> EnvironmentRef {
    EnvironmentRef {
        path: path.to_path_buf(),
        intensity: 1.0,
        cube_size: crate::env::DEFAULT_CUBE_SIZE,
    }
}

/// A number as TOML writes it.
fn v3(v: [f64; 3]) -> String {
    format!("[{:?}, {:?}, {:?}]", v[0], v[1], v[2])
}

/// A Lambertian plane (albedo 0.8) under two unit squares facing down at
/// height `h = sqrt(d2a)`, 1.5 apart, one orange and one teal: with one
/// light a Lambert render's hue and saturation would not depend on the
/// kernel at all (a scalar), so the paper's HSI measures need two colours,
/// chosen so that the saturation depends on the ratio of the two lights'
/// irradiance everywhere (the least channel's weights are not in the
/// proportion of the channel sums: with orange (1, 0.6, 0) and teal
/// (0.3, 0.75, 0.6), `dS/dt` is about 1 at equal irradiance).
pub fn plane_scene(d2a: f64) -> Result<Scene, ReportError> {
    let h = d2a.sqrt();
    // Irradiance about L A / h^2 far away: keep the image's scale near 1.
    let k = 2.0 * d2a.max(1.0);
    let light = |x: f64, c: [f64; 3]| {
        format!(
            "[[area_light]]\ncorner = {}\nedge1 = [1.0, 0.0, 0.0]\nedge2 = [0.0, 0.0, 1.0]\nradiance = {}\n",
            v3([x - 0.5, h, -0.5]),
            v3(c.map(|c| c * k))
        )
    };
    let toml = format!(
        "[camera]\nkind = \"perspective\"\nposition = [0.0, 3.0, 3.5]\ntarget = [0.0, 0.0, 0.0]\nfov_y_degrees = 50.0\n\n\
         [[object]]\nshape = \"plane\"\npoint = [0.0, 0.0, 0.0]\nnormal = [0.0, 1.0, 0.0]\nsize = 12.0\nalbedo = [0.8, 0.8, 0.8]\n\n{}\n{}",
        light(-0.75, [1.0, 0.6, 0.0]),
        light(0.75, [0.3, 0.75, 0.6]),
    );
    Ok(Scene::parse(&toml, Path::new("plane.toml"))?)
}

/// A unit sphere with albedo 0 and specular 1 (only the lobe integral `S`
/// shows) under a 1.5 x 1 light above and in front of it, facing it.
pub fn phong_sphere_scene(s: u32) -> Result<Scene, ReportError> {
    // d = (0, 0.6, 0.8): centre 3 d; e1 = 1.5 x, e2 = x cross d (so that
    // e1 x e2 = -1.5 d: toward the sphere).
    let centre = [0.0, 1.8, 2.4];
    let (e1, e2) = ([1.5, 0.0, 0.0], [0.0, -0.8, 0.6]);
    let corner = std::array::from_fn(|c| centre[c] - 0.5 * (e1[c] + e2[c]));
    let toml = format!(
        "[camera]\nkind = \"perspective\"\nposition = [0.0, 0.3, 4.0]\ntarget = [0.0, 0.0, 0.0]\nfov_y_degrees = 35.0\n\n\
         [[object]]\nshape = \"sphere\"\ncenter = [0.0, 0.0, 0.0]\nradius = 1.0\nalbedo = [0.0, 0.0, 0.0]\nspecular = [1.0, 1.0, 1.0]\nshininess = {s}.0\n\n\
         [[area_light]]\ncorner = {}\nedge1 = {}\nedge2 = {}\nradiance = [4.0, 4.0, 4.0]\n",
        v3(corner),
        v3(e1),
        v3(e2)
    );
    Ok(Scene::parse(&toml, Path::new("phong-sphere.toml"))?)
}

/// A Lambertian sphere (albedo 0.8) filling most of the frame, with the
/// demo's rectangle light (used only by the point-light baseline).
pub fn lambert_sphere_scene(map: &Path) -> Result<Scene, ReportError> {
    let toml = "[camera]\nkind = \"perspective\"\nposition = [0.0, 0.0, 3.2]\ntarget = [0.0, 0.0, 0.0]\nfov_y_degrees = 40.0\n\n\
         [[object]]\nshape = \"sphere\"\ncenter = [0.0, 0.0, 0.0]\nradius = 1.0\nalbedo = [0.8, 0.8, 0.8]\n\n\
         [[area_light]]\ncorner = [-0.75, 2.5, -0.5]\nedge1 = [1.5, 0.0, 0.0]\nedge2 = [0.0, 0.0, 1.0]\nradiance = [12.0, 11.0, 10.0]\n";
    let mut scene = Scene::parse(toml, Path::new("sphere.toml"))?;
    scene.environment = Some(env_ref(map));
    Ok(scene)
}

/// The `d^2/A` values of the plane and the shininesses of the Phong sphere.
pub const PLANE_D2A: [f64; 9] = [0.25, 0.5, 1.0, 2.0, 4.0, 8.0, 16.0, 32.0, 64.0];
pub const PHONG_S: [u32; 5] = [1, 8, 24, 100, 1000];

/// The report's scenes under `maps` (`quick`: one of each area family but
/// the model's, the demo and the Lambertian sphere under each map).
pub fn scenes(maps: &[PathBuf], quick: bool) -> Result<Vec<ErrScene>, ReportError> {
    let demo = crate::scene::demo::scene()?;
    let model = crate::scene::demo::bundled_model();
    let mut v = vec![ErrScene {
        name: "demo".into(),
        family: Family::DemoArea,
        scene: demo.clone(),
        map: None,
        param: None,
    }];
    let d2as: &[f64] = if quick { &[1.0] } else { &PLANE_D2A };
    for &d in d2as {
        v.push(ErrScene {
            name: format!("plane-d2a-{d}"),
            family: Family::Plane,
            scene: plane_scene(d)?,
            map: None,
            param: Some(d),
        });
    }
    let ss: &[u32] = if quick { &[24] } else { &PHONG_S };
    for &s in ss {
        v.push(ErrScene {
            name: format!("phong-sphere-s{s}"),
            family: Family::PhongSphere,
            scene: phong_sphere_scene(s)?,
            map: None,
            param: Some(s as f64),
        });
    }
    if !quick {
        let mut m = Scene::from_model(&model, None)?;
        m.environment = None;
        v.push(ErrScene {
            name: "model".into(),
            family: Family::ModelArea,
            scene: m,
            map: None,
            param: None,
        });
    }
    for (k, map) in maps.iter().enumerate() {
        let name = map_name(map);
        let mut d = demo.clone();
        d.environment = Some(env_ref(map));
        v.push(ErrScene {
            name: format!("demo-{name}"),
            family: Family::DemoEnv,
            scene: d,
            map: Some(k),
            param: None,
        });
        v.push(ErrScene {
            name: format!("sphere-{name}"),
            family: Family::SphereEnv,
            scene: lambert_sphere_scene(map)?,
            map: Some(k),
            param: None,
        });
        if !quick {
            let mut m = Scene::from_model(&model, Some(map))?;
            m.environment = Some(env_ref(map));
            v.push(ErrScene {
                name: format!("model-{name}"),
                family: Family::ModelEnv,
                scene: m,
                map: Some(k),
                param: None,
            });
        }
    }
    Ok(v)
}

/// The rows of a scene: on the plane the Lambert methods and the point
/// baseline, on the Phong sphere the Phong methods, on the demo and the
/// model every closed form and the point baseline; under a map every
/// environment method at each parameter of its registry `sweep` (`quick`:
/// of its `timing` list).
pub fn rows(family: Family, quick: bool) -> Vec<Row> {
    if family.is_env() {
        let mut v = Vec::new();
        for e in ENV_METHODS.iter().filter(|e| e.gpu.is_some() && e.cpu) {
            let params: Vec<Option<usize>> = match e.param {
                None => vec![None],
                Some(_) => {
                    let list = if quick { e.timing } else { e.sweep };
                    list.iter().map(|&p| Some(p)).collect()
                }
            };
            for p in params {
                let name = p.map_or(e.name.to_string(), |p| methods::spell(e, p));
                if let Ok(m) = name.parse::<EnvMethod>() {
                    v.push(Row::env(m));
                }
            }
        }
        return v;
    }
    let closed = closed_form_methods();
    let mut v: Vec<Row> = match family {
        Family::Plane => closed
            .into_iter()
            .filter(|m| !m.is_phong())
            .map(Row::area)
            .collect(),
        Family::PhongSphere => closed
            .into_iter()
            .filter(|m| m.is_phong())
            .map(Row::area)
            .collect(),
        _ => closed.into_iter().map(Row::area).collect(),
    };
    if family != Family::PhongSphere {
        v.push(Row::point());
    }
    v
}

/// The largest shininess at which the report renders the paper's trinomial
/// expansion: it costs O(s^2) terms per fan triangle (a frame at s = 1000
/// would take minutes on lavapipe), and in f32 it is already wholly wrong
/// by s = 100 (`report gpu-stiff`: median relative error 1.0).
pub const TRINOMIAL_REPORT_MAX_S: f64 = 100.0;

/// Why `row` is not rendered on `s`, if it is not.
pub fn skip_reason(s: &ErrScene, row: &Row) -> Option<String> {
    let trinomial = row.family.starts_with("phong-paper-trinomial");
    (trinomial && s.param.is_some_and(|p| p > TRINOMIAL_REPORT_MAX_S)).then(|| {
        format!(
            "the trinomial expansion is O(s^2) per fan triangle; not rendered above s = {TRINOMIAL_REPORT_MAX_S} (in f32 it is wholly wrong from s ~ 48 on, see report gpu-stiff)"
        )
    })
}

/// The rows `s` renders (those without a [`skip_reason`]).
pub fn scene_rows(s: &ErrScene, quick: bool) -> Vec<Row> {
    rows(s.family, quick)
        .into_iter()
        .filter(|r| skip_reason(s, r).is_none())
        .collect()
}

/// The frame settings of a row: shadows off (the reference is unshadowed),
/// the HDR image read back (`gbuffer`: the AOVs too).
fn settings(o: &GpuErrorOptions, row: Option<&Row>, point: bool, gbuffer: bool) -> RenderSettings {
    RenderSettings {
        width: o.width,
        height: o.height,
        area_method: row
            .and_then(|r| r.area)
            .or(point.then_some(AreaMethod::LambertExact)),
        env_method: row.and_then(|r| r.env),
        shadows: false,
        point_baseline: point || row.is_some_and(|r| r.point),
        readback: Readback {
            ldr: false,
            hdr: true,
            gbuffer,
        },
        ..RenderSettings::default()
    }
}

/// The references of one scene, computed on first use and checked to come
/// from the same G-buffer.
/// A G-buffer's positions and normals.
type GbufferKey = (Vec<[f32; 4]>, Vec<[f32; 4]>);

/// A row's timed lighting-pass times, and (if asked) the AOV frame holding
/// the last timed image, with whether the two images were identical.
type Measured = (Vec<f64>, Option<(Frame, bool)>);

struct RefCache {
    gbuffer: Option<GbufferKey>,
    images: HashMap<String, Vec<[f64; 3]>>,
}

impl RefCache {
    fn new() -> RefCache {
        RefCache {
            gbuffer: None,
            images: HashMap::new(),
        }
    }
    /// Forgets every image if `frame`'s G-buffer differs from the one they
    /// were computed on.
    fn check(&mut self, frame: &Frame) {
        let same = self
            .gbuffer
            .as_ref()
            .is_some_and(|(p, n)| *p == frame.position && *n == frame.normal);
        if !same {
            self.images.clear();
            self.gbuffer = Some((frame.position.clone(), frame.normal.clone()));
        }
    }
    fn get(
        &mut self,
        key: &str,
        frame: &Frame,
        scene: &Scene,
        area: Option<AreaMethod>,
        env: Option<(&Environment, EnvMethod)>,
        pixels: Option<&[usize]>,
    ) -> &Vec<[f64; 3]> {
        self.images
            .entry(key.to_string())
            .or_insert_with(|| reference_image(frame, scene, area, env, pixels))
    }
}

/// Up to `count` covered pixels, evenly spaced in scan order.
fn subsample(frame: &Frame, count: usize) -> Vec<usize> {
    let covered: Vec<usize> = (0..frame.position.len())
        .filter(|&i| frame.position[i][3] == 1.0)
        .collect();
    let step = (covered.len() / count.max(1)).max(1);
    covered.into_iter().step_by(step).take(count).collect()
}

/// `sqrt(mean e_i^2)` of the per-pixel relative error ([`pixel_error`],
/// docs/math.md section 10) of `value(i)` at `pixels` against `reference`
/// (one value per pixel in `pixels`), the floor `1e-3 peak`.
fn rel_rms_at(
    value: impl Fn(usize) -> [f64; 3],
    pixels: &[usize],
    reference: &[[f64; 3]],
    peak: f64,
) -> f64 {
    let sum: f64 = pixels
        .iter()
        .zip(reference)
        .map(|(&i, r)| pixel_error(value(i), r, 1e-3 * peak).powi(2))
        .sum();
    (sum / pixels.len().max(1) as f64).sqrt()
}

/// The reference image as the PNG capture shows it (PBR Neutral, 0 EV;
/// background black): what the scene looks like.
fn reference_picture(frame: &Frame, reference: &[[f64; 3]]) -> image::RgbImage {
    image::RgbImage::from_fn(frame.width, frame.height, |x, y| {
        let i = (y * frame.width + x) as usize;
        let c = crate::render::tonemap::display_transform(
            reference[i],
            1.0,
            crate::render::Tonemap::PbrNeutral,
        );
        image::Rgb(c.map(|v| (v * 255.0).round() as u8))
    })
}

/// A name safe in file names: `:` becomes `_`.
fn file_safe(s: &str) -> String {
    s.replace(':', "_")
}

/// Today in UTC, `YYYY-MM-DD HH:MM UTC` (days to civil date: Hinnant's
/// algorithm).
fn utc_now() -> String {
    let secs = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |d| d.as_secs()) as i64;
    let (days, rem) = (secs.div_euclid(86400), secs.rem_euclid(86400));
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z - era * 146_097;
    let yoe = (doe - doe / 1460 + doe / 36524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let d = doy - (153 * mp + 2) / 5 + 1;
    let m = if mp < 10 { mp + 3 } else { mp - 9 };
    let y = yoe + era * 400 + i64::from(m <= 2);
    format!(
        "{y:04}-{m:02}-{d:02} {:02}:{:02} UTC",
        rem / 3600,
        rem % 3600 / 60
    )
}

/// Everything a run measured.
pub struct GpuErrorReport {
    pub device: String,
    pub driver: String,
    pub date: String,
    pub results: Vec<ResultRow>,
    /// Per environment scene: `env-reference` against `env-reference-source`
    /// on the subsample (relative RMS, pixels).
    pub reference_vs_source: Vec<(String, f64, usize)>,
    pub paper: paper::PaperResults,
    /// (scene, method, why) of rows not rendered.
    pub skipped: Vec<(String, String, String)>,
}

/// Runs the report and writes its files into `o.out`; a one-line summary
/// of where they are goes to `log`.
pub fn gpu_error_report(
    o: &GpuErrorOptions,
    log: &mut dyn std::io::Write,
) -> Result<GpuErrorReport, ReportError> {
    for dir in ["errors", "scenes"] {
        let path = o.out.join(dir);
        // Files of an earlier run would be taken for this one's.
        if path.exists() {
            std::fs::remove_dir_all(&path)?;
        }
        std::fs::create_dir_all(&path)?;
    }
    let mut maps = crate::scene::demo::bundled_maps();
    if o.quick {
        // Only the first map's data are computed (~11 s each, uncached).
        maps.truncate(1);
    }
    let envs: Vec<Environment> = maps
        .iter()
        .map(|m| Environment::load_scene_map(&env_ref(m), Cache::from_env()))
        .collect::<Result<_, _>>()?;
    let scenes = scenes(&maps, o.quick)?;
    let gpu = Gpu::new(&GpuOptions {
        validation: o.validation,
        ..Default::default()
    })?;
    let mut renderer = Renderer::new(&gpu)?;
    let frames = o.frames.max(1);
    let total: usize = scenes
        .iter()
        .map(|s| scene_rows(s, o.quick).len() + 2)
        .sum();
    let bar = indicatif::ProgressBar::new(total as u64);
    bar.set_style(
        indicatif::ProgressStyle::with_template(
            "{msg:>40} [{bar:40}] {pos}/{len} {elapsed}/{duration}",
        )
        .expect("static template")
        .progress_chars("=> "),
    );
    let source_count = if o.quick { 16 } else { 200 };
    let mut results = Vec::new();
    let mut reference_vs_source = Vec::new();
    let mut paper = paper::PaperResults::default();
    let mut skipped = Vec::new();
    // Renders a warm-up frame, `frames` timed ones and the AOV frame; the
    // last timed image in the AOV frame's G-buffer.
    let measure = |renderer: &mut Renderer,
                   s: &ErrScene,
                   row: Option<&Row>,
                   point: bool,
                   aov: bool|
     -> Result<Measured, ReportError> {
        let env = s.map.map(|k| &envs[k]);
        let timed = settings(o, row, point, false);
        let warm = renderer.render(&s.scene, env, &timed)?;
        let slow = warm.timings.is_some_and(|t| t.lighting_ms > SLOW_MS);
        let mut times = Vec::new();
        let mut last = None;
        for _ in 0..if slow {
            frames.min(SLOW_FRAMES)
        } else {
            frames
        } {
            let f = renderer.render(&s.scene, env, &timed)?;
            times.push(f.timings.map_or(f64::NAN, |t| t.lighting_ms));
            last = Some(f);
        }
        let frame = if aov {
            Some(renderer.render(&s.scene, env, &settings(o, row, point, true))?)
        } else {
            None
        };
        let messages = gpu.validation_messages();
        if !messages.is_empty() {
            return Err(ReportError::Validation(
                messages.len(),
                messages[0].replace('\n', " "),
            ));
        }
        let Some(mut frame) = frame else {
            return Ok((times, None));
        };
        let last = last.expect("at least one frame");
        let identical = frame.beauty == last.beauty;
        frame.beauty = last.beauty;
        Ok((times, Some((frame, identical))))
    };
    for s in &scenes {
        let env = s.map.map(|k| &envs[k]);
        bar.set_message(format!("{} baselines", s.name));
        let trivial = spread(measure(&mut renderer, s, None, false, false)?.0);
        let point = spread(measure(&mut renderer, s, None, true, false)?.0);
        bar.inc(2);
        let base = Baselines { trivial, point };
        let mut refs = RefCache::new();
        let mut source: Option<(Vec<usize>, Vec<[f64; 3]>)> = None;
        for row in rows(s.family, o.quick) {
            if let Some(why) = skip_reason(s, &row) {
                skipped.push((s.name.clone(), row.method.clone(), why));
                continue;
            }
            bar.set_message(format!("{} {}", s.name, row.method));
            let (times, frame) = measure(&mut renderer, s, Some(&row), false, true)?;
            let (frame, identical) = frame.expect("asked for the AOV frame");
            refs.check(&frame);
            if refs.images.is_empty() {
                source = None;
            }
            let (area, env_m) = row.reference.methods();
            let reference = refs
                .get(
                    row.reference.name(),
                    &frame,
                    &s.scene,
                    area,
                    env.zip(env_m),
                    None,
                )
                .clone();
            let picture = format!(
                "scenes/{}__{}.png",
                file_safe(&s.name),
                row.reference.name()
            );
            if !o.out.join(&picture).exists() {
                reference_picture(&frame, &reference)
                    .save(o.out.join(&picture))
                    .map_err(|e| std::io::Error::other(format!("{picture}: {e}")))?;
            }
            let (per_pixel, summary) = frame_error(&frame, &reference, row.reference.name());
            let image_name = format!(
                "errors/{}__{}.png",
                file_safe(&s.name),
                file_safe(&row.method)
            );
            error_image(&per_pixel, frame.width, frame.height)
                .save(o.out.join(&image_name))
                .map_err(|e| std::io::Error::other(format!("{image_name}: {e}")))?;
            let peak = reference.iter().flatten().fold(0.0f64, |a, &b| a.max(b));
            let (rel_rms_source, source_pixels) = match (row.reference, env) {
                (RefKind::Env, Some(e)) => {
                    let (pix, src) = source.get_or_insert_with(|| {
                        let pix = subsample(&frame, source_count);
                        let src = reference_image(
                            &frame,
                            &s.scene,
                            None,
                            Some((e, EnvMethod::ReferenceSource)),
                            Some(&pix),
                        );
                        reference_vs_source.push((
                            s.name.clone(),
                            rel_rms_at(|i| reference[i], &pix, &src, peak),
                            pix.len(),
                        ));
                        (pix, src)
                    });
                    (
                        Some(rel_rms_at(
                            |i| {
                                let b = frame.beauty[i];
                                [b[0] as f64, b[1] as f64, b[2] as f64]
                            },
                            pix,
                            src,
                            peak,
                        )),
                        Some(pix.len()),
                    )
                }
                _ => (None, None),
            };
            paper.observe(s, &row, &frame, &reference, env, &mut |key, area, env_m| {
                refs.get(key, &frame, &s.scene, area, env_m, None).clone()
            });
            let timed_frames = times.len();
            let (gpu_ms, gpu_ms_min, gpu_ms_max) = spread(times);
            results.push(ResultRow {
                scene: s.name.clone(),
                scene_family: s.family,
                scene_param: s.param,
                method: row.method.clone(),
                method_family: row.family.to_string(),
                kind: if row.reference == RefKind::Env {
                    "env"
                } else {
                    "area"
                },
                gpu_ms,
                gpu_ms_min,
                gpu_ms_max,
                trivial_ms: base.trivial.0,
                point_ms: base.point.0,
                ratio_to_point: gpu_ms / base.point.0,
                ratio_to_trivial: gpu_ms / base.trivial.0,
                error: summary,
                rel_rms_source,
                source_pixels,
                frames: timed_frames,
                width: o.width,
                height: o.height,
                error_image: image_name,
                timed_image_identical: identical,
            });
            bar.inc(1);
        }
    }
    bar.finish_and_clear();
    paper.finish(&results);
    let report = GpuErrorReport {
        device: gpu.device_name.clone(),
        driver: gpu.driver.clone(),
        date: utc_now(),
        results,
        reference_vs_source,
        paper,
        skipped,
    };
    write_outputs(o, &report)?;
    writeln!(
        log,
        "report gpu-error: {} rows; wrote {}",
        report.results.len(),
        o.out.join("report.md").display()
    )?;
    Ok(report)
}

/// Writes `results.json`, `pareto.*`, `paper.json` and `report.md`.
fn write_outputs(o: &GpuErrorOptions, r: &GpuErrorReport) -> Result<(), ReportError> {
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
        "`closedlight report gpu-error --out {}{}` on **{}** ({}), {}. {}x{} pixels, lighting-pass GPU time: median of {} frames after a warm-up frame (timestamps around the pass; shadows off, HDR output; rows whose warm-up pass took over {SLOW_MS} ms: {SLOW_FRAMES} frames, see `frames`). Errors: per covered pixel `e = max_c |x - r| / (|r| + 1e-3 peak)` of the last timed frame against an f64 reference computed from the G-buffer that pass read, by the exact method of the same quantity (docs/math.md section 10); `rel_rms = sqrt(mean e^2)`; PSNR with the reference's peak.\n",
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
        "The AOV frame's image equalled the last timed frame's bit for bit in {identical} of {} rows.\n",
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
        "Per panel, each method's median GPU time over the panel's scenes against its worst `rel_rms` over them; the front is the methods no other method beats in both. Chart: `pareto.svg`, `pareto.png`.\n"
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
        "`env-reference` (the exact sum over the 64^2 cube's texels) against `env-reference-source` (over the equirect map's own texels), on evenly spaced covered pixels: the part of every environment row's error that is the cube's resampling.\n"
    );
    let _ = writeln!(m, "| scene | pixels | rel_rms |\n|---|---|---|");
    for (s, e, n) in &r.reference_vs_source {
        let _ = writeln!(m, "| {s} | {n} | {e:.2e} |");
    }
    m.push('\n');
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
                "| method | frames | GPU ms (min-max) | vs point | vs trivial | rel_rms | rel_p99 | rel_max | PSNR dB | vs source |\n|---|---|---|---|---|---|---|---|---|---|"
            );
        }
        let _ = writeln!(
            m,
            "| {} | {} | {:.2} ({:.2}-{:.2}) | {:.2} | {:.2} | {:.2e} | {:.2e} | {:.2e} | {:.1} | {} |",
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
            x.rel_rms_source.map_or("-".into(), |e| format!("{e:.2e}"))
        );
    }
    m
}
