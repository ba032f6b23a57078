//! `closedlight view`'s arguments and entry point: the scene and methods
//! as `render` takes them ([`ViewArgs::render_args`]), then the preview
//! window ([`crate::preview`]).

use super::{DEFAULT_ENV_PHONG, DEFAULT_TEXTURED, EnvArgs, LookArgs, RenderArgs, prepare};
use anyhow::{Result, bail};
use closedlight::methods::defaults::{self, VIEW_SHADOWS};
use std::path::PathBuf;

/// `closedlight view`'s arguments.
#[derive(clap::Args, Debug, Clone)]
pub struct ViewArgs {
    /// Scene file (TOML), or a glTF model; omit it for the built-in demo.
    pub scene: Option<PathBuf>,
    #[command(flatten)]
    pub light: EnvArgs,
    /// Window size WIDTHxHEIGHT.
    #[arg(long, default_value = "512x512")]
    pub size: String,
    /// Area-light method (as for render).
    #[arg(long, default_value = defaults::AREA, long_help = closedlight::methods::render_area_help())]
    pub area_method: String,
    /// Textured-light method (as for render).
    #[arg(long, default_value = DEFAULT_TEXTURED, long_help = closedlight::methods::render_textured_help())]
    pub textured_method: String,
    /// Environment method (as for render).
    #[arg(long, default_value = defaults::VIEW_ENV, long_help = closedlight::methods::render_env_help())]
    pub env_method: String,
    /// Glossy environment method (as for render).
    #[arg(long, default_value = DEFAULT_ENV_PHONG, long_help = closedlight::methods::render_env_phong_help())]
    pub env_phong_method: String,
    #[command(flatten)]
    pub look: LookArgs,
    /// Quit after this many frames (0: run until the window is closed); at exit, print one
    /// JSON line with frames_drawn, fps and max_rss_kb.
    #[arg(long, default_value_t = 0)]
    pub frames: usize,
    /// With --frames: the JSON line also lists each frame (`frames`: its GPU pass times in
    /// ms, size, samples a pixel and shadow mode), so a frame-time budget can be checked
    /// without a window.
    #[arg(long, requires = "frames")]
    pub json: bool,
    /// Turn the camera about its target by this many degrees per frame (about the up
    /// axis), so that every frame is rendered anew: a benchmark of the whole frame.
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    pub orbit: f64,
    /// Turn the environment about the up axis by this many degrees a second of wall-clock
    /// time, from --env-rotation (right-handed: +z toward +x; docs/math.md section 5.6):
    /// its light, reflections, shadow rays and background turn together, nothing is
    /// precomputed again, and the still view does not accumulate while it turns.
    #[arg(
        long,
        value_name = "DEG_PER_S",
        default_value_t = 0.0,
        allow_negative_numbers = true
    )]
    pub env_spin: f64,
    /// Cross-fade a sequence of maps, `--env a.exr,b.exr,...` (two or more, one cube size),
    /// from one to the next every SECONDS of wall-clock time, and back to the first: each
    /// frame mixes two neighbours and their precomputed data (every datum a frame reads is
    /// linear in the map: docs/math.md section 5.8), so nothing is precomputed while it plays;
    /// each map's data is made when the view starts. Budgeted methods (auto:EPS,
    /// dct-auto:EPS) are refused: they are measured on one map.
    #[arg(long, value_name = "SECONDS")]
    pub env_cycle: Option<f64>,
    /// The frame rate to hold while the view moves: moving frames render at a fraction
    /// of the window's size (at least 1/4 of each side) chosen from the GPU time of the
    /// frames before (their passes may take the period less the measured rest of a
    /// frame), stretched to the window bilinearly; a still view renders at full
    /// size and accumulates (docs/rendering.md, "The preview's frame budget"). 0: every
    /// frame at the window's size.
    #[arg(long, value_name = "F", default_value_t = 30.0)]
    pub target_fps: f64,
    /// The motion tier: the error level a moving frame may take, 0 or 1e-1 .. 1e-6. While
    /// the camera, the scene or the map moves, an exact area method (or a tighter budget) is
    /// shaded by its family's budget at this level (lambert-auto:EPS, phong-auto:EPS: within
    /// EPS of the exact method by their bounds; on a CPU device a light takes a cheaper form
    /// only where its bound holds over the whole view) and rt:N shadows by one ray; the
    /// still view keeps the methods given (docs/rendering.md, "The preview's frame
    /// budget"). 0, or --target-fps 0: moving frames keep them too.
    #[arg(long, value_name = "EPS", default_value = closedlight::render::budget::MOTION_ERROR)]
    pub motion_error: String,
    /// Enable the Vulkan validation layer; any message it reports ends the preview with an error.
    #[arg(long)]
    pub validation: bool,
    /// Keys to play, comma-separated, one a frame from the second frame on (as typed:
    /// `a,e,+,s,b,x,h`); for scripted runs and tests.
    #[arg(long, value_delimiter = ',')]
    pub keys: Vec<String>,
    /// Write each presented frame (the image with its overlays) to DIR/frame-NNN.png.
    #[arg(long, value_name = "DIR")]
    pub key_frames: Option<PathBuf>,
}

impl ViewArgs {
    /// The same scene and methods as `render` would take them.
    pub fn render_args(&self) -> RenderArgs {
        RenderArgs {
            scene: self.scene.clone(),
            light: self.light.clone(),
            out: PathBuf::new(),
            size: self.size.clone(),
            area_method: self.area_method.clone(),
            textured_method: self.textured_method.clone(),
            env_method: self.env_method.clone(),
            env_phong_method: self.env_phong_method.clone(),
            aov: false,
            timings: false,
            // The preview makes its maps on threads, on the CPU.
            precompute: "cpu".into(),
            error_vs: None,
            error_out: None,
            footprint: None,
            frames: self.frames,
            spp: 1,
            filter: "box".into(),
            quiet: true,
            look: LookArgs {
                shadows: self.look.shadows.clone().or(Some(VIEW_SHADOWS.into())),
                ..self.look.clone()
            },
            seed: 1,
            validation: self.validation,
        }
    }
}

/// `closedlight view`: the same scene in a window (see [`crate::preview`]).
pub fn view(v: &ViewArgs) -> Result<()> {
    let mut a = v.render_args();
    let cycled = match v.env_cycle {
        Some(s) => {
            let (first, rest) = cycle_maps(v, s)?;
            a.light.env = Some(first);
            Some((rest, s))
        }
        None => None,
    };
    let a = &a;
    let p = prepare(a, None)?;
    let env_cycle = match cycled {
        Some((paths, seconds)) => Some((cycle_envs(&p, &paths)?, seconds)),
        None => None,
    };
    let frames = (a.frames > 0).then_some(a.frames);
    if !(v.target_fps.is_finite() && v.target_fps >= 0.0) {
        bail!(
            "--target-fps must be a finite rate >= 0, got {}",
            v.target_fps
        );
    }
    if !v.env_spin.is_finite() {
        bail!(
            "--env-spin must be a finite number of degrees a second, got {}",
            v.env_spin
        );
    }
    if !v.orbit.is_finite() {
        bail!(
            "--orbit must be a finite number of degrees, got {}",
            v.orbit
        );
    }
    let motion_p = closedlight::render::budget::parse_motion_error(&v.motion_error)
        .map_err(|e| anyhow::anyhow!(e))?;
    let stats = crate::preview::run(
        p.scene,
        p.env,
        p.settings,
        crate::preview::PreviewOptions {
            frames,
            validation: a.validation,
            orbit_degrees: v.orbit,
            env_spin: v.env_spin,
            target_fps: v.target_fps,
            motion_p,
            keys: v.keys.clone(),
            key_frames: v.key_frames.clone(),
            record_frames: v.json,
            env_cycle,
            reload: a.scene.clone().map(|path| {
                let args = a.clone();
                crate::preview::Reload::new(
                    path,
                    Box::new(move || prepare(&args, None).map(|p| p.scene)),
                )
            }),
        },
    )?;
    if frames.is_some() {
        let mut line = serde_json::json!({
            "frames_drawn": stats.frames_drawn,
            "fps": stats.fps(),
            "max_rss_kb": crate::preview::max_rss_kb(),
        });
        if v.json {
            line["frames"] = serde_json::to_value(&stats.frames)?;
        }
        println!("{line}");
    }
    Ok(())
}

/// `--env-cycle`'s maps: `--env`'s comma-separated list, split into the
/// first and the rest, with the period checked.
fn cycle_maps(v: &ViewArgs, seconds: f64) -> Result<(PathBuf, Vec<PathBuf>)> {
    if !(seconds.is_finite() && seconds > 0.0) {
        bail!("--env-cycle must be a number of seconds > 0, got {seconds}");
    }
    let list = v
        .light
        .env
        .as_ref()
        .map(|p| p.to_string_lossy().into_owned())
        .unwrap_or_default();
    let mut paths: Vec<PathBuf> = list
        .split(',')
        .filter(|s| !s.is_empty())
        .map(PathBuf::from)
        .collect();
    if paths.len() < 2 {
        bail!("--env-cycle needs two or more maps: --env a.exr,b.exr,...");
    }
    let first = paths.remove(0);
    Ok((first, paths))
}

/// The maps after the first, loaded at the first's cube size and
/// intensity, each (and the first) with the data of the view's methods
/// made.
fn cycle_envs(
    p: &super::Prepared,
    paths: &[PathBuf],
) -> Result<Vec<closedlight::env::Environment>> {
    let s = &p.settings;
    if let Some(m) = s.env_method.filter(|m| m.is_budgeted()) {
        bail!(
            "--env-cycle: {m} is measured on each map, and a cross-fade has no map to measure; use a fixed method"
        );
    }
    let (Some(first), Some(env)) = (
        p.scene
            .environment
            .as_ref()
            .filter(|_| s.env_method.is_some()),
        p.env.as_ref(),
    ) else {
        bail!("--env-cycle needs an environment method (not --env-method none)");
    };
    // The first map's data too: a mix carries what both its maps hold.
    closedlight::technique::data::prepare_env(env, s.env_method, s.env_phong_method)?;
    paths
        .iter()
        .map(|path| {
            let r = closedlight::scene::EnvironmentRef {
                source: closedlight::env::EnvSource::Equirect(path.clone()),
                ..first.clone()
            };
            let env = r.load(closedlight::env::cache::Cache::from_env())?;
            closedlight::technique::data::prepare_env(&env, s.env_method, s.env_phong_method)?;
            Ok(env)
        })
        .collect()
}
