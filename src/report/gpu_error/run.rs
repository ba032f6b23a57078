//! One run of `report gpu-error`: every scene's baselines and rows, each
//! row timed, compared with its f64 reference from the same G-buffer, and
//! observed by the paper's experiments.

use super::super::{ReportError, spread};
use super::markdown::write_outputs;
use super::scenes::{ErrScene, RefKind, Row, env_ref, rows, scene_rows, scenes, skip_reason};
use super::silhouette::silhouette_error;
use super::{GpuErrorOptions, GpuErrorReport, ResultRow, SLOW_FRAMES, SLOW_MS, paper};
use crate::env::Environment;
use crate::env::cache::Cache;
use crate::gpu::Gpu;
use crate::reference::image::{
    EnvLight, error_image, frame_error, pixel_error, reference_image_textured,
};
use crate::reference::visibility::{Occluders, Occlusion};
use crate::render::{Frame, Readback, RenderSettings, Renderer};
use crate::scene::Scene;
use crate::technique::{AreaMethod, TexturedMethod};
use std::collections::HashMap;
use std::sync::Arc;

/// A scene's timing baselines.
#[derive(Clone, Copy, Debug)]
struct Baselines {
    trivial: (f64, f64, f64),
    point: (f64, f64, f64),
}

/// The frame settings of a row: the row's shadows (off but in the shadowed
/// panel: the other references are unshadowed), the HDR image read back
/// (`gbuffer`: the AOVs too).
fn settings(
    o: &GpuErrorOptions,
    s: &ErrScene,
    row: Option<&Row>,
    point: bool,
    gbuffer: bool,
) -> RenderSettings {
    let (width, height) = frame_size(o, s);
    RenderSettings {
        width,
        height,
        area_method: if point || row.is_some_and(|r| r.point) {
            Some(crate::technique::area::BASELINE)
        } else {
            row.and_then(|r| r.area)
        },
        textured_method: row.and_then(|r| r.textured),
        env_method: row.and_then(|r| r.env),
        env_phong_method: row.and_then(|r| r.glossy),
        shadows: row.map_or(crate::technique::shadows::UNSHADOWED, |r| r.shadows),
        readback: Readback {
            ldr: false,
            hdr: true,
            gbuffer,
        },
        ..RenderSettings::default()
    }
}

/// The frame size of scene `s`: the report's, divided by its family's
/// [`super::Family::size_divisor`].
fn frame_size(o: &GpuErrorOptions, s: &ErrScene) -> (u32, u32) {
    let d = s.family.size_divisor();
    ((o.width / d).max(1), (o.height / d).max(1))
}

/// A row's timed lighting-pass times, its last timed frame, and whether
/// every timed image equalled the warm-up's.
struct Measured {
    times: Vec<f64>,
    last: Frame,
    identical: bool,
}

/// The references of one scene (its G-buffer is read once), computed on
/// first use.
struct RefCache {
    images: HashMap<String, Vec<[f64; 3]>>,
}

impl RefCache {
    fn new() -> RefCache {
        RefCache {
            images: HashMap::new(),
        }
    }
    #[allow(clippy::too_many_arguments)]
    fn get(
        &mut self,
        key: &str,
        frame: &Frame,
        scene: &Scene,
        methods: (Option<AreaMethod>, Option<TexturedMethod>),
        env: Option<EnvLight<'_>>,
        shadow: Option<Occlusion<'_>>,
        pixels: Option<&[usize]>,
    ) -> &Vec<[f64; 3]> {
        self.images
            .entry(key.to_string())
            .or_insert_with(|| reference_image_textured(frame, scene, methods, env, shadow, pixels))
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

/// What a run holds while it measures, and what it has measured so far.
struct Run<'a> {
    o: &'a GpuErrorOptions,
    envs: Vec<Environment>,
    gpu: Arc<Gpu>,
    renderer: Renderer,
    bar: indicatif::ProgressBar,
    /// Pixels on which environment rows are compared with `env-reference-source`.
    source_count: usize,
    results: Vec<ResultRow>,
    reference_vs_source: Vec<(String, f64, usize)>,
    paper: paper::PaperResults,
    skipped: Vec<(String, String, String)>,
}

/// The images of one row's comparison, and the `env-reference-source`
/// sums of its scene (made for its first environment row).
struct SceneState {
    base: Baselines,
    /// The scene's G-buffer AOVs (its beauty the point baseline's).
    gbuffer: Frame,
    refs: RefCache,
    source: Option<(Vec<usize>, Vec<[f64; 3]>)>,
    /// The shadowed panel's: the scene's BVH and the map's sampler.
    occluders: Option<Occluders>,
}

/// The reference image a row is measured against: the row's own shading
/// with the exact visibility on the shadowed panel, else its reference
/// kind's methods (made once per scene and key).
fn row_reference(
    s: &ErrScene,
    row: &Row,
    st: &mut SceneState,
    frame: &Frame,
    env: Option<&Environment>,
) -> Result<Vec<[f64; 3]>, ReportError> {
    let reference = if row.reference == RefKind::Shadowed {
        // The row's own shading with the exact visibility.
        if st.occluders.is_none() {
            st.occluders = Some(Occluders::new(&s.scene, env).map_err(|e| {
                ReportError::Render(crate::render::RenderError::Unsupported(e.to_string()))
            })?);
        }
        let occlusion = st.occluders.as_ref().expect("made above").exact();
        st.refs
            .get(
                row.reference.name(),
                frame,
                &s.scene,
                (row.area, row.textured),
                env.zip(row.env).map(|(e, m)| EnvLight::diffuse(e, m)),
                Some(occlusion),
                None,
            )
            .clone()
    } else {
        let (area, _) = row.reference.methods();
        st.refs
            .get(
                row.reference.name(),
                frame,
                &s.scene,
                (area, row.reference.textured()),
                env.and_then(|e| row.reference.env_light(e)),
                None,
                None,
            )
            .clone()
    };
    Ok(reference)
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
    let mut scenes = scenes(&maps, o.quick)?;
    if !o.panels.is_empty() {
        scenes.retain(|s| o.panels.contains(&s.family));
    }
    let mut run = Run::new(o, &maps, &scenes)?;
    for s in &scenes {
        run.scene(s)?;
    }
    let report = run.finish();
    write_outputs(o, &report)?;
    writeln!(
        log,
        "report gpu-error: {} rows; wrote {}",
        report.results.len(),
        o.out.join("report.md").display()
    )?;
    Ok(report)
}

impl<'a> Run<'a> {
    fn new(
        o: &'a GpuErrorOptions,
        maps: &[std::path::PathBuf],
        scenes: &[ErrScene],
    ) -> Result<Run<'a>, ReportError> {
        let envs: Vec<Environment> = maps
            .iter()
            .map(|m| env_ref(m).load(Cache::from_env()))
            .collect::<Result<_, _>>()?;
        let (gpu, renderer) = crate::report::device(o.validation)?;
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
        Ok(Run {
            o,
            envs,
            gpu,
            renderer,
            bar,
            source_count: if o.quick { 16 } else { 200 },
            results: Vec::new(),
            reference_vs_source: Vec::new(),
            paper: paper::PaperResults::default(),
            skipped: Vec::new(),
        })
    }

    /// Renders a warm-up frame and `frames` timed ones: their lighting-pass
    /// times, the last timed frame, and whether every timed image equalled
    /// the warm-up's bit for bit.
    fn measure(
        &mut self,
        s: &ErrScene,
        row: Option<&Row>,
        point: bool,
    ) -> Result<Measured, ReportError> {
        let o = self.o;
        let env = s.map.map(|k| &self.envs[k]);
        let timed = settings(o, s, row, point, false);
        let warm = self.renderer.render(&s.scene, env, &timed)?;
        let slow = warm.timings.is_some_and(|t| t.lighting_ms > SLOW_MS);
        let frames = o.frames.max(1);
        let mut times = Vec::new();
        let mut identical = true;
        let mut last = None;
        for _ in 0..if slow {
            frames.min(SLOW_FRAMES)
        } else {
            frames
        } {
            let f = self.renderer.render(&s.scene, env, &timed)?;
            times.push(f.timings.map_or(f64::NAN, |t| t.lighting_ms));
            identical &= f.beauty == warm.beauty;
            last = Some(f);
        }
        self.check_validation()?;
        Ok(Measured {
            times,
            last: last.expect("at least one frame"),
            identical,
        })
    }

    /// The scene's G-buffer AOVs, read back once (they do not depend on
    /// the method: the point baseline's frame).
    fn gbuffer(&mut self, s: &ErrScene) -> Result<Frame, ReportError> {
        let env = s.map.map(|k| &self.envs[k]);
        let frame = self
            .renderer
            .render(&s.scene, env, &settings(self.o, s, None, true, true))?;
        self.check_validation()?;
        Ok(frame)
    }

    fn check_validation(&self) -> Result<(), ReportError> {
        super::super::validated(&self.gpu)
    }

    /// The scene's baselines, then each of its rows.
    fn scene(&mut self, s: &ErrScene) -> Result<(), ReportError> {
        self.bar.set_message(format!("{} baselines", s.name));
        let trivial = spread(self.measure(s, None, false)?.times);
        let point = spread(self.measure(s, None, true)?.times);
        let gbuffer = self.gbuffer(s)?;
        self.bar.inc(2);
        let mut state = SceneState {
            base: Baselines { trivial, point },
            gbuffer,
            refs: RefCache::new(),
            source: None,
            occluders: None,
        };
        for row in rows(s.family, self.o.quick) {
            if let Some(why) = skip_reason(s, &row) {
                self.skipped.push((s.name.clone(), row.method.clone(), why));
                continue;
            }
            // A budget the scene's map refuses (no candidate meets it).
            let map = s.map.map(|k| &self.envs[k]);
            if let (Some(env), Some(m)) = (map, row.env)
                && let Err(e) = env.budget_choice(m)
            {
                self.skipped
                    .push((s.name.clone(), row.method.clone(), e.to_string()));
                continue;
            }
            self.bar.set_message(format!("{} {}", s.name, row.method));
            self.row(s, &row, &mut state)?;
            self.bar.inc(1);
        }
        Ok(())
    }

    /// One row: timed, its error image and reference picture written, its
    /// error against the reference (and `env-reference-source`), observed
    /// by the paper's experiments.
    fn row(&mut self, s: &ErrScene, row: &Row, st: &mut SceneState) -> Result<(), ReportError> {
        let o = self.o;
        let Measured {
            times,
            last,
            identical,
        } = self.measure(s, Some(row), false)?;
        // The row's image over the scene's G-buffer.
        let mut frame = st.gbuffer.clone();
        frame.beauty = last.beauty;
        let env = s.map.map(|k| &self.envs[k]);
        let reference = row_reference(s, row, st, &frame, env)?;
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
        let silhouette = (row.reference == RefKind::EnvPhong)
            .then(|| silhouette_error(&frame, &s.scene, &per_pixel));
        let image_name = format!(
            "errors/{}__{}.png",
            file_safe(&s.name),
            file_safe(&row.method)
        );
        error_image(&per_pixel, frame.width, frame.height)
            .save(o.out.join(&image_name))
            .map_err(|e| std::io::Error::other(format!("{image_name}: {e}")))?;
        // The glossy source sum costs 0.3 to 0.5 s a pixel on the bundled
        // maps' source texels: a quarter of the pixels.
        let count = match row.reference {
            RefKind::EnvPhong => (self.source_count / 4).max(4),
            _ => self.source_count,
        };
        let (rel_rms_source, source_pixels) = match env.and_then(|e| row.reference.source_light(e))
        {
            Some(light) => {
                let (err, n) = source_error(
                    count,
                    &mut self.reference_vs_source,
                    s,
                    &frame,
                    &reference,
                    light,
                    &mut st.source,
                );
                (Some(err), Some(n))
            }
            None => (None, None),
        };
        let refs = &mut st.refs;
        self.paper
            .observe(s, row, &frame, &reference, env, &mut |key, area, env_m| {
                let light = env_m.map(|(e, m)| EnvLight::diffuse(e, m));
                refs.get(key, &frame, &s.scene, (area, None), light, None, None)
                    .clone()
            });
        let timed_frames = times.len();
        let (gpu_ms, gpu_ms_min, gpu_ms_max) = spread(times);
        let base = st.base;
        self.results.push(ResultRow {
            scene: s.name.clone(),
            scene_family: s.family,
            scene_param: s.param,
            method: row.method.clone(),
            method_family: row.family.to_string(),
            kind: row.reference.kind(),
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
            rel_rms_silhouette: silhouette.map(|x| x.0),
            silhouette_pixels: silhouette.map(|x| x.1),
            frames: timed_frames,
            width: frame.width,
            height: frame.height,
            error_image: image_name,
            timed_image_identical: identical,
        });
        Ok(())
    }

    fn finish(mut self) -> GpuErrorReport {
        self.bar.finish_and_clear();
        self.paper.finish(&self.results);
        GpuErrorReport {
            device: self.gpu.device_name.clone(),
            driver: self.gpu.driver.clone(),
            date: utc_now(),
            results: self.results,
            reference_vs_source: self.reference_vs_source,
            paper: self.paper,
            skipped: self.skipped,
        }
    }
}

/// The relative RMS error of `frame` against `env-reference-source` on
/// the scene's subsample (computed on the scene's first environment
/// row, when `env-reference` against it is recorded too), and the
/// subsample's size.
fn source_error(
    count: usize,
    log: &mut Vec<(String, f64, usize)>,
    s: &ErrScene,
    frame: &Frame,
    reference: &[[f64; 3]],
    light: EnvLight<'_>,
    source: &mut Option<(Vec<usize>, Vec<[f64; 3]>)>,
) -> (f64, usize) {
    let peak = reference.iter().flatten().fold(0.0f64, |a, &b| a.max(b));
    let (pix, src) = source.get_or_insert_with(|| {
        let pix = subsample(frame, count);
        let src =
            reference_image_textured(frame, &s.scene, (None, None), Some(light), None, Some(&pix));
        log.push((
            s.name.clone(),
            rel_rms_at(|i| reference[i], &pix, &src, peak),
            pix.len(),
        ));
        (pix, src)
    });
    let beauty = |i: usize| {
        let b = frame.beauty[i];
        [b[0] as f64, b[1] as f64, b[2] as f64]
    };
    (rel_rms_at(beauty, pix, src, peak), pix.len())
}
