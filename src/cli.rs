//! `closedlight render` and `view`: their arguments, the scene they share
//! (file, model or the built-in demo), and writing the outputs.

use anyhow::{Context, Result, bail};
use closedlight::env::cache::Cache;
use closedlight::env::sky::Sky;
use closedlight::env::{EnvSource, Environment};
use closedlight::methods::defaults::{self, RENDER_SHADOWS};
use closedlight::render::capture::{write_exr, write_png};
use closedlight::render::{Accumulation, Readback, RenderSettings, Renderer, render_accumulated};
use closedlight::scene::Scene;
use closedlight::technique::AreaMethod;
use closedlight::technique::{EnvMethod, EnvPhongMethod, Shadows, TexturedMethod};
use std::path::{Path, PathBuf};

mod error_vs;
mod precompute;
mod view;
use error_vs::error_vs;
pub use view::{ViewArgs, view};

/// The environment in place of the scene's: a map or the sky (`render`
/// and `view`).
#[derive(clap::Args, Debug, Clone)]
pub struct EnvArgs {
    /// Environment map (equirect EXR/HDR) to use instead of the scene's.
    #[arg(long, conflicts_with = "sky")]
    pub env: Option<PathBuf>,
    /// Light the scene with a procedural daylight sky at this local solar time, hours (12 is
    /// solar noon): Preetham, Shirley and Smits 1999, with its sun, in kcd/m^2 (so a sunlit
    /// white floor is near 30: try --exposure -5); +y up, +x east, +z south; black below the
    /// horizon. Instead of the scene's map (docs/math.md section 18).
    #[arg(long, value_name = "HOUR")]
    pub sky: Option<f64>,
    /// The sky's atmospheric turbidity (2 very clear .. 10 hazy).
    #[arg(long, default_value_t = 3.0, requires = "sky")]
    pub sky_turbidity: f64,
    /// The sky's latitude, degrees north.
    #[arg(
        long,
        default_value_t = 45.0,
        requires = "sky",
        allow_hyphen_values = true
    )]
    pub sky_latitude: f64,
    /// The sky's day of the year (1..=365; 172 is the June solstice).
    #[arg(long, default_value_t = 172, requires = "sky")]
    pub sky_day: u32,
}

/// `closedlight render`'s arguments (also built by `view`).
#[derive(clap::Args, Debug, Clone)]
pub struct RenderArgs {
    /// Scene file (TOML, see docs/scene-format.md), or a glTF model (.glb/.gltf: framed by the camera,
    /// with a default area light and floor). Omit it to render the built-in demo.
    pub scene: Option<PathBuf>,
    #[command(flatten)]
    pub light: EnvArgs,
    /// Output: `.png` (tonemapped) or `.exr` (linear float RGB).
    #[arg(long)]
    pub out: PathBuf,
    /// Image size WIDTHxHEIGHT.
    #[arg(long, default_value = "512x512")]
    pub size: String,
    /// Area-light method (a GPU method of the registry, `none`, or the `point` baseline).
    #[arg(long, default_value = defaults::AREA, long_help = closedlight::methods::render_area_help())]
    pub area_method: String,
    /// Method of the textured rectangle lights (a GPU textured method of the registry, or none).
    #[arg(long, default_value = DEFAULT_TEXTURED, long_help = closedlight::methods::render_textured_help())]
    pub textured_method: String,
    /// Environment method without the `env-` prefix (dct:4, sh:2, ...), or none.
    #[arg(long, default_value = defaults::RENDER_ENV, long_help = closedlight::methods::render_env_help())]
    pub env_method: String,
    /// Glossy environment method, the map reflected by specular materials, without the
    /// `env-phong-` prefix (prefiltered:32, blocks:8, sh:8, mc:64), or none; off with
    /// `--env-method none` (no environment).
    #[arg(long, default_value = DEFAULT_ENV_PHONG, long_help = closedlight::methods::render_env_phong_help())]
    pub env_phong_method: String,
    /// With an .exr output, also write normal.XYZ, position.XYZ, albedo.RGB, occlusion.Y and
    /// emission.RGB.
    #[arg(long)]
    pub aov: bool,
    /// Where a new map's precomputes run (docs/math.md sections 7.1 and
    /// 14.2.1): `auto` makes its cube on the GPU and bakes
    /// `env-phong-prefiltered` there unless the device is the CPU
    /// (lavapipe, where the CPU's bake is the faster), `gpu` both on the
    /// GPU, `cpu` neither (the flux-exact cube and the CPU's bake, what
    /// `eval`, `view` and the references use). With `gpu`,
    /// `env-irradiance-map:R`'s cube is made on the GPU by direct sum
    /// (section 5.7; 1.7e-4 of the RMS texel below the exact one on the
    /// forest), kept in memory only and so made again every run; `auto`
    /// and `cpu` take the exact cube, cached. `gpu` also makes the tables
    /// the frame reads there, in memory: the DCT tables, the SH
    /// coefficients (`env-sh`, `env-phong-sh`; not beside a budget, which
    /// measures on the CPU's), and with `rt:N` the shadow rays' importance
    /// table (section 12.3.1). Each route's data is cached
    /// apart, and a map's flux-exact cube, once cached, is used by every
    /// route. The CPU makes what the GPU's passes do not take: cubes below
    /// 57 a side for the bake (its Gauss rule), cubes over 836 a side and
    /// maps over the device's largest storage buffer for the cube, and on
    /// lavapipe (its loop limit, section 14.2.1) maps not 2:1 or wider than
    /// 2048 or 32 times the cube size.
    #[arg(long, default_value = "auto", value_parser = ["auto", "gpu", "cpu"])]
    pub precompute: String,
    /// Print one JSON line with the GPU time of each pass (ms), the scene + environment
    /// load time (`load_ms`, CPU) and the triangle count.
    #[arg(long)]
    pub timings: bool,
    /// Render this many frames and report the median time of each pass (the first
    /// frame includes the driver's shader compilation on lavapipe; with --spp, each frame's
    /// last sample).
    #[arg(long, default_value_t = 1)]
    pub frames: usize,
    /// Samples per pixel: render N frames, each with the camera moved by a sub-pixel offset
    /// (the R2 sequence through --filter) and its own seed (new shadow rays and Monte Carlo
    /// samples), and average them in linear radiance before the tonemap: anti-aliased
    /// silhouettes and texture detail, and the grain of rt:N and mc:N averaged down (rt's
    /// ratio is then filtered once, over the mean: --denoise). The last frame is sample 0, at
    /// pixel centres: the AOVs are its G-buffer and the filter's guide. --error-vs
    /// measures one frame at pixel centres (filtered, with --denoise), not the average;
    /// with --footprint, the average.
    /// --spp 1: one frame, unjittered.
    #[arg(long, default_value_t = defaults::RENDER_SPP, value_parser = clap::value_parser!(u32).range(1..=65536))]
    pub spp: u32,
    /// The reconstruction filter --spp draws its offsets from: box (uniform over the pixel)
    /// or tent (radius one pixel, reaching the neighbours' centres: smoother edges).
    #[arg(long, default_value = "box")]
    pub filter: String,
    /// Print no progress (--spp renders longer than two seconds show it on stderr).
    #[arg(long)]
    pub quiet: bool,
    #[command(flatten)]
    pub look: LookArgs,
    /// Monte Carlo seed (env method mc:N).
    #[arg(long, default_value_t = 1)]
    pub seed: u32,
    /// Enable the Vulkan validation layer; any message it reports fails the render.
    #[arg(long)]
    pub validation: bool,
    /// Compare the render with a reference computed in f64 from the G-buffer the lighting pass
    /// read (docs/math.md section 10) and print {"rel_rms", "rel_p99", "rel_max", "psnr_db",
    /// "reference", "pixels"} as one JSON line: `exact` (lambert-exact, or phong-exact for a
    /// phong-* render, and env-reference), or comma-separated methods of `closedlight eval`
    /// (an area method and/or an env-* method; a light kind not named uses its exact method).
    /// Against `exact` with shadows on, the frame keeps them and the reference is the exact
    /// shadowed one (rays through the scene's BVH, 1024 a light and 2048 per map term at each
    /// pixel: slow); against named methods shadows are left out of the compared frame.
    /// With --footprint, the picture instead: see there.
    #[arg(long, value_name = "REF")]
    pub error_vs: Option<String>,
    /// With --error-vs exact: measure the picture, the mean of the --spp samples through
    /// --filter, against the f64 reference integrated over each pixel's footprint with the
    /// same filter (docs/math.md section 10.2): M x M stratified rays through the scene's
    /// triangles (not the G-buffer) per pixel, (4M)^2 on silhouette pixels, each shaded
    /// by the exact reference. Adds "regions" (silhouette, penumbra, interior),
    /// "reference_noise" (the reference's own standard error, a bound), "footprint", "filter"
    /// and "rays" to the JSON line. It costs M^2 reference evaluations a pixel, 16 M^2 on
    /// silhouettes (at M = 4, 69 s for the demo at 16x16 on two cores).
    #[arg(long, value_name = "M", requires = "error_vs", value_parser = clap::value_parser!(u32).range(1..=64))]
    pub footprint: Option<u32>,
    /// With --error-vs: write the per-pixel relative error as a false-colour PNG (log scale
    /// 1e-7..1, colour bar below the image).
    #[arg(long, value_name = "FILE", requires = "error_vs")]
    pub error_out: Option<PathBuf>,
}

/// How a frame looks, shared by `render` and `view`.
#[derive(clap::Args, Debug, Clone)]
pub struct LookArgs {
    /// Exposure in EV stops: the HDR image is scaled by 2^EV before tone mapping (PNG
    /// only; the EXR stays linear).
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    pub exposure: f32,
    /// Turn the environment about the up axis (+y) by DEG degrees, its light, reflections,
    /// shadow rays and the background alike (right-handed: a positive angle turns +z
    /// toward +x; docs/math.md section 5.6). Nothing is precomputed again: the frame looks
    /// the map up along turned directions.
    #[arg(
        long,
        value_name = "DEG",
        default_value_t = 0.0,
        allow_negative_numbers = true
    )]
    pub env_rotation: f64,
    /// Tone-mapping operator for the PNG: pbr-neutral (Khronos PBR Neutral, the glTF
    /// Sample Viewer's default), aces (Narkowicz's ACES filmic fit), reinhard
    /// (c/(1+c) per channel) or linear (a clamp). The EXR stays linear.
    #[arg(long, default_value = "pbr-neutral")]
    pub tonemap: String,
    /// What pixels no surface covers show: env (the environment map itself, the default;
    /// black without a map), env:BLUR (the map box-filtered to 1/2^BLUR of its face
    /// size, BLUR <= 8), black, or colour:R,G,B (linear radiance).
    #[arg(long, default_value = "env")]
    pub background: String,
    /// Shadows: rt:N (N ray-traced samples per light and pixel through a BVH of the
    /// scene, the ratio estimator keeping each light's closed form: exact as N grows;
    /// rt alone is rt:16), pcss (percentage-closer soft shadows from distance cubes, an
    /// approximation) or off (the unshadowed closed forms alone). Default: rt:4 for
    /// render (with its default --spp 4: 16 rays a light and pixel), pcss for view.
    #[arg(long)]
    pub shadows: Option<String>,
    /// With rt shadows: filter each pixel's shadow ratio with its neighbours' (an a-trous
    /// filter guided by depth, normals and the unshadowed radiance; the unshadowed closed
    /// form times the filtered ratio, so fully lit and fully shadowed regions stay exact and
    /// only penumbrae are smoothed; docs/math.md section 12.4). on (atrous:2: two levels,
    /// reaching 6 pixels), atrous:K (K in 1..=5 levels, reaching 2 (2^K - 1) pixels) or off
    /// (each pixel's own ratio: the consistent estimator with its grain).
    #[arg(long, default_value = "on")]
    pub denoise: String,
}

/// `--shadows` (see [`Shadows::parse_frame`]).
pub fn parse_shadows(s: &str) -> Result<Shadows> {
    Shadows::parse_frame(s).map_err(|e| anyhow::anyhow!("--shadows {s}: {e}"))
}

/// `--area-method` (see [`AreaMethod::parse_frame`]).
pub fn parse_area_method(s: &str) -> Result<Option<AreaMethod>> {
    AreaMethod::parse_frame(s).map_err(|e| anyhow::anyhow!("--area-method {s}: {e}"))
}

/// `--textured-method`'s default (README: why this one).
pub const DEFAULT_TEXTURED: &str = defaults::TEXTURED;

/// `--textured-method` (see [`TexturedMethod::parse_frame`]).
pub fn parse_textured_method(s: &str) -> Result<Option<TexturedMethod>> {
    TexturedMethod::parse_frame(s).map_err(|e| anyhow::anyhow!("--textured-method {s}: {e}"))
}

/// `--env-phong-method`'s default (README: why this one).
pub const DEFAULT_ENV_PHONG: &str = defaults::ENV_PHONG;

/// `--env-phong-method` (see [`EnvPhongMethod::parse_frame`]).
pub fn parse_env_phong_method(s: &str) -> Result<Option<EnvPhongMethod>> {
    EnvPhongMethod::parse_frame(s).map_err(|e| anyhow::anyhow!("--env-phong-method {s}: {e}"))
}

/// `--env-method` (see [`EnvMethod::parse_frame`]).
pub fn parse_env_method(s: &str) -> Result<Option<EnvMethod>> {
    EnvMethod::parse_frame(s).map_err(|e| anyhow::anyhow!("--env-method {s}: {e}"))
}

/// [`parse_size`] for clap's `value_parser` (its error as a string).
pub fn parse_size_arg(s: &str) -> std::result::Result<(u32, u32), String> {
    parse_size(s).map_err(|e| e.to_string())
}

pub fn parse_size(s: &str) -> Result<(u32, u32)> {
    let (w, h) = s
        .split_once('x')
        .with_context(|| format!("--size {s}: expected WIDTHxHEIGHT, e.g. 512x512"))?;
    let w: u32 = w
        .parse()
        .with_context(|| format!("--size {s}: bad width"))?;
    let h: u32 = h
        .parse()
        .with_context(|| format!("--size {s}: bad height"))?;
    if w == 0 || h == 0 || w > 8192 || h > 8192 {
        bail!("--size {s}: each side must be 1..=8192");
    }
    Ok((w, h))
}

/// The environment `--env` or `--sky` names in place of the scene's, if any.
pub fn env_source(a: &EnvArgs) -> Result<Option<EnvSource>> {
    Ok(match (&a.env, a.sky) {
        (Some(p), _) => Some(EnvSource::Equirect(p.clone())),
        (None, Some(hour)) => Some(EnvSource::Sky(
            Sky::new(hour, a.sky_turbidity, a.sky_latitude, a.sky_day)
                .map_err(|e| anyhow::anyhow!("--sky: {e}"))?,
        )),
        (None, None) => None,
    })
}

/// What `render` and `view` share: the scene (file, model or demo), its
/// environment loaded (if the method uses one) and the frame settings.
pub struct Prepared {
    pub scene: Scene,
    pub env: Option<Environment>,
    pub settings: RenderSettings,
    /// Scene and environment load time (CPU).
    pub load_ms: f64,
}

/// `gather`, where given, makes a new equirect's cube (the GPU's pass; see
/// `Environment::load_with`).
pub fn prepare(a: &RenderArgs, gather: Option<closedlight::env::Gather>) -> Result<Prepared> {
    if !(a.look.exposure.is_finite() && a.look.exposure.abs() <= 64.0) {
        bail!(
            "--exposure {}: EV stops must be finite, within +-64",
            a.look.exposure
        );
    }
    if !a.look.env_rotation.is_finite() {
        bail!(
            "--env-rotation {}: degrees must be finite",
            a.look.env_rotation
        );
    }
    let (width, height) = parse_size(&a.size)?;
    let area_method = parse_area_method(&a.area_method)?;
    let textured_method = parse_textured_method(&a.textured_method)?;
    let env_method = parse_env_method(&a.env_method)?;
    // `--env-method none` turns the environment off, its reflections too:
    // said, where the user named a glossy method.
    let env_phong_method = parse_env_phong_method(&a.env_phong_method)?;
    if env_method.is_none() && env_phong_method.is_some() && a.env_phong_method != DEFAULT_ENV_PHONG
    {
        eprintln!(
            "closedlight: warning: --env-phong-method {} is off with --env-method none (no environment light)",
            a.env_phong_method
        );
    }
    let env_phong_method = env_phong_method.filter(|_| env_method.is_some());
    let t_load = std::time::Instant::now();
    let is_model = |p: &Path| {
        matches!(
            p.extension()
                .and_then(|e| e.to_str())
                .map(str::to_ascii_lowercase)
                .as_deref(),
            Some("glb") | Some("gltf")
        )
    };
    let mut scene = match &a.scene {
        Some(p) if is_model(p) => Scene::from_model(p, a.light.env.as_deref())?,
        Some(p) => Scene::load(p)?,
        None => closedlight::scene::demo::scene()?,
    };
    if let Some(source) = env_source(&a.light)? {
        let cube_size = scene
            .environment
            .as_ref()
            .map_or(closedlight::env::DEFAULT_CUBE_SIZE, |e| e.cube_size);
        let intensity = scene.environment.as_ref().map_or(1.0, |e| e.intensity);
        scene.environment = Some(closedlight::scene::EnvironmentRef {
            source,
            intensity,
            cube_size,
        });
    }
    for w in &scene.warnings {
        eprintln!("closedlight: warning: {w}");
    }
    // (No glossy term without an environment method: see above.)
    let env = match (&scene.environment, env_method) {
        (Some(e), Some(_)) => {
            let env = e.load_with(Cache::from_env(), gather)?;
            for w in &env.warnings {
                eprintln!("closedlight: warning: {w}");
            }
            Some(env)
        }
        _ => None,
    };
    let load_ms = t_load.elapsed().as_secs_f64() * 1e3;
    let settings = RenderSettings {
        width,
        height,
        area_method,
        textured_method,
        env_method,
        env_phong_method,
        exposure_ev: a.look.exposure,
        env_rotation_deg: a.look.env_rotation,
        tonemap: a
            .look
            .tonemap
            .parse()
            .map_err(|e: String| anyhow::anyhow!("--tonemap: {e}"))?,
        background: a
            .look
            .background
            .parse()
            .map_err(|e: String| anyhow::anyhow!("--background: {e}"))?,
        shadows: parse_shadows(a.look.shadows.as_deref().unwrap_or(RENDER_SHADOWS))?,
        seed: a.seed,
        readback: readback_for(&a.out, a.aov),
        omit: Default::default(),
        budgets_per_pixel: false,
        accumulate: None,
        jitter: [0.0; 2],
        denoise: a
            .look
            .denoise
            .parse()
            .map_err(|e: String| anyhow::anyhow!("--denoise: {e}"))?,
    };
    Ok(Prepared {
        scene,
        env,
        settings,
        load_ms,
    })
}

/// What a capture to `out` reads back: the LDR image for PNG, the HDR
/// image for EXR, the G-buffer too for `--aov`; nothing for the preview
/// (an empty path: it presents the GPU image itself).
fn readback_for(out: &Path, aov: bool) -> Readback {
    let ext = out
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase);
    Readback {
        ldr: ext.as_deref() == Some("png"),
        hdr: ext.as_deref() == Some("exr"),
        gbuffer: aov,
    }
}

pub fn run(a: &RenderArgs) -> Result<()> {
    let ext = a
        .out
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase);
    if !matches!(ext.as_deref(), Some("png") | Some("exr")) {
        bail!(
            "--out {}: the extension must be .png or .exr",
            a.out.display()
        );
    }
    if a.aov && ext.as_deref() != Some("exr") {
        bail!("--aov needs an .exr output");
    }
    if a.footprint.is_some() && a.error_vs.as_deref() != Some("exact") {
        bail!("--footprint measures against --error-vs exact");
    }
    if a.frames == 0 {
        bail!("--frames must be at least 1");
    }
    let accumulation = Accumulation {
        spp: a.spp,
        filter: a
            .filter
            .parse()
            .map_err(|e: String| anyhow::anyhow!("--filter: {e}"))?,
        progress: !a.quiet,
    };
    let (
        Prepared {
            scene,
            env,
            settings,
            load_ms: scene_ms,
        },
        gpu,
    ) = precompute::prepare_on(a)?;
    let (width, height) = (settings.width, settings.height);
    let mut renderer = Renderer::new(&gpu)?;

    let mut all = Vec::new();
    let mut frame = None;
    for _ in 0..a.frames {
        let f = render_accumulated(
            &mut renderer,
            &scene,
            env.as_ref(),
            &settings,
            &accumulation,
        )?;
        all.push(f.timings);
        frame = Some(f);
    }
    let frame = frame.expect("--frames is at least 1");
    let median = |f: fn(&closedlight::render::Timings) -> f64| {
        let mut v: Vec<f64> = all.iter().flatten().map(f).collect();
        v.sort_by(|a, b| a.total_cmp(b));
        v.get(v.len() / 2).copied().unwrap_or(f64::NAN)
    };
    if let Some(w) = black_frame_warning(
        &scene,
        env.is_some(),
        &frame,
        settings.area_method.is_some(),
    ) {
        eprintln!("closedlight: warning: {w}");
    }
    let messages = gpu.validation_messages();
    if !messages.is_empty() {
        bail!(
            "the validation layer reported {} message(s); the first: {}",
            messages.len(),
            messages[0].replace('\n', " ")
        );
    }
    match ext.as_deref() {
        Some("png") => write_png(&frame, &a.out)?,
        _ => write_exr(&frame, &a.out, a.aov)?,
    }
    if let Some(reference) = &a.error_vs {
        error_vs(
            &mut renderer,
            &scene,
            env.as_ref(),
            &settings,
            reference,
            a.error_out.as_deref(),
            a.footprint.map(|grid| {
                let fp = closedlight::reference::footprint::Footprint {
                    grid,
                    filter: accumulation.filter,
                };
                (fp, &accumulation)
            }),
        )?;
    }
    if a.timings {
        println!(
            "{}",
            serde_json::json!({"device": gpu.device_name, "width": width, "height": height, "frames": a.frames, "spp": a.spp, "area_method": a.area_method, "env_method": a.env_method, "shadow_ms": median(|t| t.shadow_ms), "gbuffer_ms": median(|t| t.gbuffer_ms), "lighting_ms": median(|t| t.lighting_ms), "denoise_ms": median(|t| t.denoise_ms), "tonemap_ms": median(|t| t.tonemap_ms), "total_ms": median(|t| t.total_ms), "load_ms": scene_ms, "triangles": scene.objects.iter().map(|o| o.mesh.indices.len() / 3).sum::<usize>(), "shadows": settings.shadows.to_string(), "bvh": renderer.stats().bvh})
        );
    }
    Ok(())
}

/// A warning when a frame that should show light is entirely black: the
/// likely causes, so that a user is not left with a silent black image.
fn black_frame_warning(
    scene: &Scene,
    has_env: bool,
    frame: &closedlight::render::Frame,
    area_on: bool,
) -> Option<String> {
    // Lights only count when the frame shades them (not --area-method none).
    let lights = if area_on {
        scene.lights.len() + scene.punctual_lights.len()
    } else {
        0
    };
    if lights == 0 && !has_env {
        return None;
    }
    let black = frame.ldr.iter().all(|p| p[..3] == [0, 0, 0])
        && frame.beauty.iter().all(|p| p[..3] == [0.0, 0.0, 0.0]);
    black.then(|| {
        format!(
            "the image is entirely black although the scene has {lights} light(s){}: a light may face away from the scene (a rectangle emits toward edge1 x edge2 only), sit behind every visible surface, or the exposure may be too low",
            if has_env { " and an environment" } else { "" }
        )
    })
}
