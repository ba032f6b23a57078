//! The picture panel of `report gpu-error` (`--panels picture`): the error
//! of the pixel value a user keeps against the time it took, over samples
//! per pixel x shadow rays x the ratio's denoiser x method (docs/math.md
//! section 10.2; docs/results.md, "The picture"). Each scene's reference
//! is its footprint reference ([`crate::reference::footprint`]: `M x M`
//! rays a pixel through the scene's triangles, `(4M)^2` on silhouettes,
//! each shaded by the exact methods with exact shadows), computed once;
//! each row is `render`'s accumulated frame at that configuration (box
//! filter), timed by the wall clock of the whole accumulation after a
//! warm-up render of the same variant (the better of two). A row is on a
//! scene's front when no other row is both faster and closer.
//!
//! Outputs in the report's directory: `picture.md`, `picture.json` (one
//! object per scene x row) and `picture.svg` / `picture.png` (one chart per
//! scene, time against `rel_rms`, grouped by samples per pixel).

use super::GpuErrorOptions;
use super::plot::{Panel, PanelPoint, draw};
use crate::env::Environment;
use crate::env::cache::Cache;
use crate::reference::footprint::{
    Footprint, FootprintImage, Lights, PictureError, Region, footprint_image, picture_error,
};
use crate::reference::image::EnvLight;
use crate::reference::surface::SceneSurfaces;
use crate::reference::visibility::Occluders;
use crate::render::background::background_along;
use crate::render::{
    Accumulation, Denoise, PixelFilter, RenderSettings, Shadows, render_accumulated,
};
use crate::report::ReportError;
use crate::scene::Scene;
use crate::technique::{AreaMethod, EnvMethod, EnvPhongMethod, TexturedMethod};
use std::io::Write;
use std::time::Instant;

/// The footprint reference's `M` for the panel: 4 x 4 rays a pixel, 16 x
/// 16 on silhouettes. Each ray costs the exact references' time (the
/// map's glossy sum over every texel, 1024 shadow rays a light and 4096
/// for the map: about 10 ms a ray on one core of this machine).
pub const PICTURE_FOOTPRINT: u32 = 4;
/// The panel's image size unless `--size` says otherwise (19 minutes on
/// this machine, 18 of them the two references).
pub const PICTURE_SIZE: (u32, u32) = (48, 48);

/// One configuration: samples a pixel, rays a light and sample, the
/// denoiser, and the methods that differ from `render`'s defaults.
struct Config {
    spp: u32,
    rays: u32,
    denoise: Denoise,
    /// `(flag, method)` overrides, as on the CLI.
    method: Option<(&'static str, &'static str)>,
}

impl Config {
    fn label(&self) -> String {
        let base = format!("{} x rt:{}, {}", self.spp, self.rays, self.denoise);
        match self.method {
            Some((flag, m)) => format!("{base}, {flag} {m}"),
            None => base,
        }
    }
}

/// At about the same total rays (16 a light and pixel) the split between
/// samples and rays, each with and without the filter; then more of both;
/// then the default with a cheaper or a costlier method for one term.
fn configs() -> Vec<Config> {
    let c = |spp, rays, denoise, method| Config {
        spp,
        rays,
        denoise,
        method,
    };
    let (off, on) = (Denoise::Off, Denoise::ON);
    vec![
        c(1, 16, off, None),
        c(1, 16, on, None),
        c(4, 4, off, None),
        c(4, 4, on, None),
        c(16, 1, off, None),
        c(16, 1, on, None),
        c(4, 16, on, None),
        c(16, 4, on, None),
        c(4, 4, on, Some(("--area-method", "phong-ltc"))),
        c(4, 4, on, Some(("--env-method", "sh:3"))),
        c(4, 4, on, Some(("--env-phong-method", "sh:8"))),
    ]
}

/// The panel's scenes: the demo, and the bundled model under a map.
fn scenes() -> Result<Vec<(&'static str, Scene)>, ReportError> {
    let mut all = crate::report::default_scenes()?;
    all.truncate(2);
    Ok(all)
}

/// A configuration's settings (its methods are the panel's own: they parse).
fn settings(base: &RenderSettings, c: &Config) -> RenderSettings {
    let mut s = RenderSettings {
        shadows: Shadows::Rt(c.rays),
        denoise: c.denoise,
        ..base.clone()
    };
    let ok = "the panel's methods parse";
    match c.method {
        Some(("--area-method", m)) => s.area_method = AreaMethod::parse_frame(m).expect(ok),
        Some(("--env-method", m)) => s.env_method = EnvMethod::parse_frame(m).expect(ok),
        Some((_, m)) => s.env_phong_method = EnvPhongMethod::parse_frame(m).expect(ok),
        None => {}
    }
    s
}

/// The footprint reference of `scene` by the exact methods of `base`'s
/// quantities, shadows exact, on `render`'s background.
fn reference(
    scene: &Scene,
    env: Option<&Environment>,
    base: &RenderSettings,
    fp: Footprint,
) -> Result<FootprintImage, ReportError> {
    let occluders = Occluders::new(scene, env)?;
    let lights = Lights {
        area: base.area_method.map(AreaMethod::reference),
        textured: base.textured_method.map(TexturedMethod::reference),
        env: env.map(|e| EnvLight {
            env: e,
            diffuse: base.env_method.map(EnvMethod::reference),
            glossy: base.env_phong_method.map(EnvPhongMethod::reference),
            turn: crate::env::rotation::UNTURNED,
        }),
        shadow: Some(occluders.exact()),
    };
    let scale = scene.environment.as_ref().map_or(1.0, |e| e.intensity);
    let background = background_along(base.background, env.map(|e| &e.cube), scale);
    let surfaces = SceneSurfaces::new(scene)?;
    let size = (base.width, base.height);
    Ok(footprint_image(
        scene,
        &surfaces,
        size,
        fp,
        lights,
        &background,
    ))
}

/// One measured row.
struct Measured {
    label: String,
    spp: u32,
    seconds: f64,
    error: PictureError,
}

/// Runs the panel and writes its outputs into `o.out`.
pub fn picture_panel(o: &GpuErrorOptions, log: &mut dyn Write) -> Result<(), ReportError> {
    std::fs::create_dir_all(&o.out)?;
    let (gpu, mut renderer) = crate::report::device(o.validation)?;
    let base = crate::report::render_defaults((o.width, o.height));
    let fp = Footprint {
        grid: PICTURE_FOOTPRINT,
        filter: PixelFilter::Box,
    };
    let mut md = String::new();
    let mut json = String::new();
    let mut panels = Vec::new();
    for (name, scene) in scenes()? {
        let env = match &scene.environment {
            Some(e) => Some(e.load(Cache::from_env())?),
            None => None,
        };
        let env = env.as_ref();
        let t = Instant::now();
        let refs = reference(&scene, env, &base, fp)?;
        let reference_s = t.elapsed().as_secs_f64();
        writeln!(log, "picture: {name}: reference {reference_s:.0} s")?;
        let mut rows = Vec::new();
        for c in configs() {
            let s = settings(&base, &c);
            let a = Accumulation {
                spp: c.spp,
                filter: fp.filter,
                progress: false,
            };
            render_accumulated(&mut renderer, &scene, env, &s, &a)?;
            let mut seconds = f64::INFINITY;
            let mut frame = None;
            for _ in 0..2 {
                let t = Instant::now();
                let f = render_accumulated(&mut renderer, &scene, env, &s, &a)?;
                seconds = seconds.min(t.elapsed().as_secs_f64());
                frame = Some(f);
            }
            let frame = frame.expect("two timed renders");
            let (_, error) = picture_error(&frame.beauty, &refs, fp, "footprint");
            rows.push(Measured {
                label: c.label(),
                spp: c.spp,
                seconds,
                error,
            });
        }
        super::super::validated(&gpu)?;
        write_scene(&mut md, &mut json, name, reference_s, &refs, &rows);
        panels.push(panel(name, &rows));
    }
    std::fs::write(o.out.join("picture.md"), md)?;
    std::fs::write(o.out.join("picture.json"), json)?;
    draw(
        &panels,
        &o.out.join("picture.svg"),
        &o.out.join("picture.png"),
    )?;
    writeln!(
        log,
        "report gpu-error, picture panel: wrote {}",
        o.out.join("picture.md").display()
    )?;
    Ok(())
}

/// Whether row `k` is on the front: no other row both faster and closer.
fn on_front(rows: &[Measured], k: usize) -> bool {
    let (t, e) = (rows[k].seconds, rows[k].error.all.rel_rms);
    !rows.iter().any(|m| {
        let (mt, me) = (m.seconds, m.error.all.rel_rms);
        mt <= t && me <= e && (mt < t || me < e)
    })
}

fn write_scene(
    md: &mut String,
    json: &mut String,
    name: &str,
    reference_s: f64,
    refs: &FootprintImage,
    rows: &[Measured],
) {
    use std::fmt::Write;
    let count = |r: Region| refs.region.iter().filter(|&&x| x == r).count();
    let _ = writeln!(
        md,
        "### {name}\n\nFootprint reference: {} rays, {reference_s:.0} s; pixels: silhouette {}, penumbra {}, interior {}.\n",
        refs.rays,
        count(Region::Silhouette),
        count(Region::Penumbra),
        count(Region::Interior)
    );
    let _ = writeln!(
        md,
        "| samples x rays, filter, method | time (s) | rel_rms | silhouette | penumbra | interior | on the front |\n|---|---|---|---|---|---|---|"
    );
    if let Some(m) = rows.first() {
        let n = |k: &str| m.error.reference_noise[k];
        let _ = writeln!(
            md,
            "| the reference's own noise (bound) | | {:.4} | {:.4} | {:.4} | {:.4} | |",
            n("all"),
            n("silhouette"),
            n("penumbra"),
            n("interior")
        );
    }
    for (k, m) in rows.iter().enumerate() {
        let front = on_front(rows, k);
        // An empty region has no error, not a zero one.
        let region = |r: Region| {
            let e = &m.error.regions[r.name()];
            if e.pixels == 0 {
                "-".to_string()
            } else {
                format!("{:.4}", e.rel_rms)
            }
        };
        let _ = writeln!(
            md,
            "| {} | {:.2} | {:.4} | {} | {} | {} | {} |",
            m.label,
            m.seconds,
            m.error.all.rel_rms,
            region(Region::Silhouette),
            region(Region::Penumbra),
            region(Region::Interior),
            if front { "yes" } else { "" }
        );
        let _ = writeln!(
            json,
            "{}",
            serde_json::json!({"scene": name, "row": m.label, "spp": m.spp, "seconds": m.seconds, "error": m.error, "on_front": front})
        );
    }
    let _ = writeln!(md);
}

/// A scene's chart: each row a point, grouped by samples per pixel.
fn panel(name: &str, rows: &[Measured]) -> Panel {
    let point_s = rows[0].seconds;
    let mut points: Vec<PanelPoint> = rows
        .iter()
        .enumerate()
        .map(|(k, m)| PanelPoint {
            method: m.label.clone(),
            family: format!("{} spp", m.spp),
            gpu_ms: m.seconds * 1e3,
            ratio_to_point: m.seconds / point_s,
            rel_rms: m.error.all.rel_rms,
            on_front: on_front(rows, k),
        })
        .collect();
    // By time, as the chart draws its front.
    points.sort_by(|a, b| a.gpu_ms.total_cmp(&b.gpu_ms));
    let front = points
        .iter()
        .filter(|p| p.on_front)
        .map(|p| p.method.clone())
        .collect();
    Panel {
        family: None,
        title: format!("the picture: {name}"),
        scenes: 1,
        points,
        front,
        x_desc: "accumulated render, wall ms".into(),
        y_desc: "rel_rms against the footprint reference".into(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every row's overrides name a method of the right kind (so that
    /// `settings` cannot panic) and change the setting they name.
    #[test]
    fn every_configuration_parses_and_differs_from_the_default() {
        let base = crate::report::render_defaults((8, 8));
        for c in configs() {
            let s = settings(&base, &c);
            let changed = match c.method {
                Some(("--area-method", _)) => s.area_method != base.area_method,
                Some(("--env-method", _)) => s.env_method != base.env_method,
                Some(("--env-phong-method", _)) => s.env_phong_method != base.env_phong_method,
                Some((flag, _)) => panic!("{flag}: no such override"),
                None => true,
            };
            assert!(changed, "{}", c.label());
        }
    }
}
