//! `closedlight report gpu-error`: error against GPU time for every GPU
//! method, measured in one run on one device (docs/math.md section 10.1).
//!
//! Every scene reads its G-buffer AOVs back once (they do not depend on
//! the method); every (scene, method) row renders a warm-up frame and
//! `frames` timed frames (shadows off, the HDR image read back). The
//! compared image is the last timed frame's; the G-buffer is what the
//! lighting pass read, from which the reference is computed in f64 by the
//! exact method of the same quantity (`lambert-exact`, `phong-exact`,
//! `env-reference`, `env-phong-reference`), never by the method under
//! test. Glossy rows render the glossy environment term alone (diffuse
//! environment method off) at a quarter of the report's size (each side),
//! the reference's cost. Every timed image is checked to equal the
//! warm-up's bit for bit (`timed_image_identical`: the measured image is
//! the one that was timed, seeds included). Environment rows are also
//! compared with `env-reference-source` (the equirect's own texels) on a
//! subsample of pixels, since that sum costs ~20 ms per normal.
//!
//! Outputs in the directory: `report.md`, `results.json` (one object per
//! scene x method), `pareto.json`, `pareto.svg`, `pareto.png`, `paper.json`,
//! `errors/<scene>__<method>.png` and `scenes/<scene>__<reference>.png`
//! (each reference image, tone-mapped: what the scene looks like).
//!
//! Files: `panels` (the scenes), [`scenes`] (the families and the rows each renders), [`run`] (the
//! measurement), [`markdown`] (the outputs), [`paper`] (the paper's
//! experiments), `verdicts` (the paper's claims, one a function), [`plot`]
//! (Pareto fronts and the chart), `silhouette` (a glossy row's error at
//! the silhouette), `picture` (the picture panel, `--panels picture`: the
//! accumulated frame against its footprint reference, its own outputs).

mod markdown;
mod panels;
pub mod paper;
mod picture;
pub mod plot;
mod run;
pub mod scenes;
mod silhouette;
mod verdicts;

pub use markdown::LEVELS;
pub use picture::{PICTURE_FOOTPRINT, PICTURE_SIZE, picture_panel};
pub use run::gpu_error_report;
pub use scenes::{
    ErrScene, Family, PHONG_S, PLANE_D2A, RefKind, Row, lambert_sphere_scene, phong_sphere_scene,
    plane_scene, rows, scene_rows, scenes, skip_reason,
};

use crate::reference::image::ErrorSummary;
use std::path::PathBuf;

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
    /// The subset a test runs (under two minutes on lavapipe).
    pub quick: bool,
    pub width: u32,
    pub height: u32,
    /// The Vulkan validation layer on; any message fails the report.
    pub validation: bool,
    /// The panels to run (empty: every one).
    pub panels: Vec<Family>,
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
            panels: Vec::new(),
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
    /// `area`, `env` or `glossy`.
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
    /// Environment rows: relative RMS against `env-reference-source` (glossy
    /// rows: `env-phong-reference-source`) on a pixel subsample (same
    /// per-pixel measure).
    pub rel_rms_source: Option<f64>,
    pub source_pixels: Option<usize>,
    /// Glossy rows: relative RMS over the silhouette's covered pixels
    /// (`n.v <= 0.25`), where the horizon clips the lobe, and their count.
    pub rel_rms_silhouette: Option<f64>,
    pub silhouette_pixels: Option<usize>,
    pub frames: usize,
    pub width: u32,
    pub height: u32,
    /// Relative to the output directory.
    pub error_image: String,
    /// Every timed frame's image equals the warm-up frame's, bit for bit.
    pub timed_image_identical: bool,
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
