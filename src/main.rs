//! The `closedlight` command line.

mod cli;
mod preview;

use anyhow::{Context, Result};
use clap::{Parser, Subcommand};
use std::io::{self, BufReader};
use std::path::PathBuf;

#[derive(Parser)]
#[command(
    name = "closedlight",
    version,
    about = "Closed-form light integrals for rectangle lights and HDR environments, their exact variants and baselines, on the CPU and in a Vulkan renderer",
    long_about = "closedlight evaluates the closed-form light integrals of Alnasser and Foroosh \
(\"A Closed-Form Model for Image-Based Distant Lighting\") for rectangle lights and HDR \
environment maps (per-face DCT), the exact variants (Lambert's polygon formula, Arvo's \
recurrence, the Jacobian-folded DCT), and the baselines (Monte Carlo, spherical harmonics, \
prefiltered irradiance maps); renders glTF and TOML scenes with them on Vulkan (lavapipe without \
a GPU); and reports how much error each method buys for how much time."
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Evaluate shading methods on JSON lines (stdin or --input), one result line per input line.
    #[command(long_about = eval_help())]
    Eval {
        /// Read input lines from this file instead of stdin.
        #[arg(long)]
        input: Option<PathBuf>,
        /// Evaluate through the renderer's lighting shader on the Vulkan device (f32), in batches:
        /// one frame per method (and map), one pixel per line. Methods without a GPU form, point,
        /// line and two-sided lights give a per-line error.
        #[arg(long)]
        gpu: bool,
        /// --gpu: enable the Vulkan validation layer; any message it reports is an error.
        #[arg(long)]
        validation: bool,
    },
    /// Precompute and cache an environment's DCT, SH and irradiance-map data.
    #[command(long_about = PRECOMPUTE_HELP)]
    Precompute {
        /// The environment: an equirect EXR or Radiance HDR (Mitsuba convention, +Y up).
        env: PathBuf,
        /// Cube face size M (texels per side) the map is resampled to.
        #[arg(long, default_value_t = closedlight::env::DEFAULT_CUBE_SIZE)]
        cube_size: usize,
        /// Prefiltered irradiance map sizes R to build (repeat the flag for several).
        #[arg(long = "irradiance-size", default_values_t = [16usize, 32])]
        irradiance_sizes: Vec<usize>,
    },
    /// Fit the linearly transformed cosines of `phong-ltc` to this project's Phong lobe and
    /// write the table (docs/math.md section 16), with its fit error; the checked-in table is
    /// this command's output.
    FitLtc {
        /// Where to write the table.
        #[arg(long, default_value = "assets/ltc/phong_ltc.txt")]
        out: PathBuf,
    },
    /// Render a scene (TOML; without one, the built-in demo) on Vulkan to a PNG or EXR.
    #[command(long_about = RENDER_HELP)]
    Render(cli::RenderArgs),
    /// Show a scene (TOML, glTF model, or the demo) in a window; drag to orbit, wheel to zoom.
    #[command(long_about = VIEW_HELP, after_help = preview::controls::keys_help())]
    View(cli::ViewArgs),
    /// Print error and run-time tables of every method (the CPU tables about a minute on 2 cores; the GPU ones as each says).
    Report {
        /// Which tables: `area-error` (error vs exact at several d^2/A and CPU time per
        /// evaluation), `stiff` (f32 error on the stiff cases), `trinomial-f32`, `env-error`
        /// (environment methods vs the exact texel sum on the bundled maps), `all` (those four), or
        /// `gpu-timings` (GPU time per pass of every method at 1024x1024 (--size) on the demo scene, median
        /// of --count frames; needs Vulkan, takes minutes on lavapipe), or `gpu-stiff` (every GPU
        /// closed form through the lighting shader on stiff and random inputs against its f64
        /// twin: worst and median error, NaN/Inf/negative counts per method and regime; needs
        /// Vulkan), or `gpu-error` (every GPU method on a fixed set of scenes: median GPU time of
        /// the lighting pass next to its image error against an f64 reference from the G-buffer,
        /// the paper's three experiments, Pareto chart and error images into --out; needs
        /// Vulkan, about 40 minutes on lavapipe, 22 of them the glossy panels, under two minutes
        /// with --quick), or `denoise` (the ray-traced shadows' ratio filtered and not, at
        /// several samples x rays, on the demo, the bundled model under the forest map and
        /// reflective.toml: time, seed-to-seed noise and error by region against 4 x rt:256;
        /// --size, default 128x128; needs Vulkan, minutes on lavapipe), or `preview` (the
        /// preview's frame budget on those three scenes at view's default methods: the moving
        /// frames' size, GPU time and error against the converged still picture, and the still
        /// view's time and error after 1, 4 and 16 samples; --size, default 512x512; needs
        /// Vulkan, a few minutes on lavapipe), or `dynamic-env` (each environment method when
        /// its map changes: the daylight sky at three hours, the cube, each method's own
        /// precompute (the SH projection, the DCT tables, an irradiance cube and a glossy bake
        /// also on the GPU, each a row of its own; the shadow rays' importance table on both
        /// routes, on stderr), the lighting pass and the error
        /// against that sky's env-reference, the frame's cost when the map changes every frame,
        /// every 10th and never, and the paper's model against Monte Carlo at each; the glossy
        /// methods on a sphere the same way; --size, default 128x128 (the glossy rows at half);
        /// with --out DIR, dynamic-env.svg/.png; --quick, one sky and two glossy rows; needs
        /// Vulkan, 2 minutes on lavapipe).
        #[arg(default_value = "all")]
        table: String,
        /// Random configurations per d^2/A bucket (area tables) or random normals (env-error);
        /// frames per row for gpu-timings (clamped to 1..=100).
        #[arg(long, default_value_t = 400)]
        count: usize,
        /// gpu-timings, gpu-stiff, denoise, preview, dynamic-env: one JSON object per row on stdout
        /// instead of the Markdown table (dynamic-env: one per method and rate, with method,
        /// change_every, precompute_ms = cube_ms + own_ms, shading_ms, frame_ms, error).
        #[arg(long)]
        json: bool,
        /// gpu-timings: only the rows whose label contains one of these (comma-separated); the
        /// trivial and point-light baselines always run.
        #[arg(long, value_delimiter = ',')]
        rows: Vec<String>,
        /// gpu-timings: rounds over all rows, interleaved (each row's frames pooled), so that
        /// the drift of a noisy machine spreads over every row.
        #[arg(long, default_value_t = 1)]
        rounds: usize,
        /// gpu-stiff, gpu-error, denoise, preview, dynamic-env: enable the Vulkan validation layer;
        /// any message it reports is an error.
        #[arg(long)]
        validation: bool,
        /// dynamic-env: the directory for dynamic-env.svg/.png. gpu-error: the directory to
        /// write report.md, results.json, pareto.svg/.png,
        /// pareto.json, paper.json, errors/<scene>__<method>.png and scenes/<scene>__<reference>.png
        /// into (created).
        #[arg(long, value_name = "DIR")]
        out: Option<PathBuf>,
        /// gpu-error: timed frames per (scene, method) after a warm-up frame (default 10; 3
        /// with --quick).
        #[arg(long)]
        frames: Option<usize>,
        /// dynamic-env: one sky and two glossy rows (a test's run). gpu-error: the subset a
        /// test runs (one scene per area family, the demo, the Lambertian
        /// sphere and the glossy sphere at s = 64 under the studio map, each method's gpu-timings
        /// parameters, 64x64): under two minutes on lavapipe.
        #[arg(long)]
        quick: bool,
        /// gpu-timings, gpu-error, denoise, preview, dynamic-env: image size WxH (gpu-timings:
        /// default 1024x1024; gpu-error: default 256x256,
        /// 64x64 with --quick; its picture panel 48x48; denoise and dynamic-env: 128x128;
        /// preview: 512x512). The glossy panels
        /// render at a quarter of it each way (their f64 reference is every cube texel at every
        /// pixel), the shadowed one and the textured planes at half (their references trace 1024 rays a light, and take most texels by quadrature).
        #[arg(long, value_parser = cli::parse_size_arg)]
        size: Option<(u32, u32)>,
        /// gpu-error: only these panels (comma-separated): demo-area, plane, phong-sphere,
        /// model-area, demo-env, sphere-env, model-env, phong-sphere-env, model-env-glossy,
        /// shadowed, textured-plane, or picture (not part of the default set: the picture a
        /// user keeps, render's accumulated frame at samples x rays x denoiser x method,
        /// against the f64 reference integrated over each pixel's footprint; writes
        /// picture.md, picture.json and picture.svg/.png; about 19 minutes at its 48x48).
        #[arg(long, value_delimiter = ',')]
        panels: Vec<String>,
    },
}

const EVAL_HELP: &str = "Evaluate shading methods on JSON lines.

Each input line is an object:
  {\"method\": \"lambert-exact\",
   \"light\": {\"corner\": [x,y,z], \"edge1\": [..], \"edge2\": [..], \"radiance\": [r,g,b]},
   \"p\": [..], \"n\": [..], \"r\": [..], \"shininess\": 20, \"seed\": 1}

light: a rectangle (corner, edge1, edge2, radiance), a point (position, normal, intensity) or a
line (start, edge, normal, intensity); optional \"two_sided\": true. It emits toward
edge1 x edge2. r (unit mirror direction) and shininess: for phong-* methods, and for mc-* methods
to estimate S instead of E. seed: Monte Carlo only.

Output per line: {\"rgb\": [..]} (lambert-*: irradiance E = integral L max(0, n.w) dw;
phong-*: lobe integral S = integral L max(0, R.w)^s dw over n.w >= 0; no material factors),
with \"stderr\" for Monte Carlo, or {\"error\": \"...\"} for a line that cannot be evaluated.
The exit code is non-zero only if the input cannot be read (with --gpu: or no Vulkan device opens).

--gpu evaluates the same lines through the renderer's lighting shader (f32, lavapipe without a
GPU): lines are read to the end, batched by method (and map), one frame per batch and one pixel
per line, and answered in input order. Only methods marked cpu+gpu below; rectangle lights only
(the shader's point lights are glTF's isotropic ones, not the cosine emitters here), and for a
textured method a textured light (batched by texture); env-mc
seeds by pixel and line seed, and gives no stderr. The values are f32: `closedlight report
gpu-stiff` measures how far they are from the f64 oracle.

Methods (the method registry; cpu: here, gpu: also in the renderer):
{AREA}

Textured lights: a rectangle light may take \"texture\": FILE (PNG decoded from sRGB, EXR or
Radiance HDR linear; docs/math.md section 17): its radiance at (u, v) is radiance x the texel
there, texel (row i from the top, column j from the left) covering u in [j/W, (j+1)/W] along
edge1 and v in [i/H, (i+1)/H] along edge2. The textured methods below (and mc-*) honour it; the
constant-light methods above refuse it; a light without one is the constant texture 1. Not
with --gpu (render and view run them on the GPU):
{TEXTURED}

Environment lines:
  {\"method\": \"env-dct:4\", \"env\": \"assets/env/studio.exr\", \"n\": [0,1,0], \"cube_size\": 64}

env: an equirect EXR/HDR (Mitsuba convention: u = atan2(d.x, -d.z)/(2 pi), v = acos(d.y)/pi,
+Y up) or an array of six face paths (+X, -X, +Y, -Y, +Z, -Z, Vulkan orientation). cube_size:
face size M (default 64). Output rgb: the irradiance E(n) in the map's radiance units. Each map
is loaded once per batch; precomputed data is cached (see `closedlight precompute --help`).

Environment methods (K <= M, the face size; env-mc takes seed and adds stderr):
{ENV}

Glossy environment lines (the map under a Phong lobe, docs/math.md section 14):
  {\"method\": \"env-phong-blocks:8\", \"env\": \"assets/env/studio.exr\", \"n\": [0,1,0],
   \"r\": [0.6,0.8,0], \"shininess\": 64, \"cube_size\": 64}

Output rgb: S_env = integral L max(0, R.w)^s dw over n.w >= 0, s rounded and clamped to 10000.
Not with --gpu yet (render and view run them on the GPU).

Glossy environment methods (K divides M; env-phong-mc takes seed and adds stderr):
{PHONG}";

fn eval_help() -> String {
    // The CPU methods of a registry table, one line each.
    let cpu_lines = |table| {
        closedlight::methods::help_lines(table, "", false)
            .lines()
            .filter(|l| !l.contains(" gpu "))
            .collect::<Vec<_>>()
            .join("\n")
    };
    EVAL_HELP
        .replace("{AREA}", &cpu_lines(closedlight::methods::AREA_METHODS))
        .replace("{ENV}", &cpu_lines(closedlight::methods::ENV_METHODS))
        .replace(
            "{PHONG}",
            &cpu_lines(closedlight::methods::ENV_PHONG_METHODS),
        )
        .replace(
            "{TEXTURED}",
            &cpu_lines(closedlight::methods::TEXTURED_METHODS),
        )
}

const RENDER_HELP: &str = "Render a scene on Vulkan (lavapipe without a GPU) to a PNG or EXR.

The deferred renderer writes a G-buffer (world position, normal, albedo, specular colour and
shininess, depth), then a fullscreen pass evaluates, per pixel, every area light with the area
method and the environment with the environment method (compiled into that pass only if the
scene has lights / an environment; shadows by --shadows: by default 16 ray-traced samples per
light and pixel through a BVH of the scene, scaling each light's exact closed form by the
visible fraction of its samples (rt:N for N, pcss for soft shadows from distance cubes, off),
then tonemaps (exposure 2^EV, --tonemap: PBR Neutral by default,
ACES fit, Reinhard or linear; sRGB).
Outgoing radiance: albedo/pi (E_area + intensity E_env) + specular (s+1)/(2 pi) (S_area +
intensity S_env); lambert-* methods shade the diffuse term only, phong-* methods add the lobe (E
from the matching Lambert method); the environment's glossy term S_env (the map reflected by
specular materials) is --env-phong-method's. .exr output is linear; --aov adds world-space
normal.XYZ, position.XYZ, albedo.RGB, occlusion.Y and emission.RGB (background: zero normal). Uncovered pixels show the
environment map along the camera ray (--background: env, env:BLUR, black, colour:R,G,B).

Without a SCENE: the built-in demo (a sphere on a floor, one area light, the bundled studio
map). Needs a Vulkan driver: on Debian/Ubuntu without a GPU, `apt-get install mesa-vulkan-drivers`.";

const VIEW_HELP: &str = "Show a scene in a window (X11), rendered by the same passes as `render`.

Each frame is rendered offscreen exactly as `render` would write it and its tonemapped image is
copied into the window's swapchain (FIFO), so the preview shows what capture writes. An overlay
shows the area and environment methods, each pass's GPU ms and the frame rate; the keys below
switch methods and parameters live, step the shadow mode (off, pcss, rt:1, rt:4, rt:16; pcss by
default, the mode that keeps interactive rates on lavapipe), toggle the background, and show the
error view (each pixel's relative error against the f64 exact reference, with the frame's
shadows and glossy term, computed at most 128 pixels on a side, 64 with a glossy term, and
enlarged). While nothing moves, each frame after the first adds one sample of `render --spp`'s
sequence (a sub-pixel offset, box filter, a new seed) to a running mean: a still view converges
to `render --spp N`'s picture, anti-aliased and its shadows converged (with rt shadows and
--denoise on, filtered with each frame's own jittered G-buffer as the guide, so close to it but
not equal). Left-drag orbits the camera about its target, the mouse wheel dollies, Escape or
closing the window quits. The window resizes; the scene file is reloaded when it changes on disk
(the camera is kept). Without a display, run it under `xvfb-run -a`. With --frames N it quits
after N frames and prints {\"frames_drawn\": N, \"fps\": ..., \"max_rss_kb\": ...} (with --json also
\"frames\": each frame's GPU pass times, size, samples a pixel and shadow mode); --keys plays
keys, one a frame, and --key-frames writes each presented frame.";

const PRECOMPUTE_HELP: &str = "Precompute and cache an environment's data.

Decodes the map, resamples it to a cubemap of M x M texels per face, computes the full M x M
DCT-II of every face and channel (radiance, Jacobian-folded radiance and its residual: every
truncation K <= M is then available), the SH projection to order 8, and the prefiltered
irradiance maps of the sizes asked for. Everything is stored in the cache directory
($CLOSEDLIGHT_CACHE_DIR, else $XDG_CACHE_HOME/closedlight, else ~/.cache/closedlight) under
the file's SHA-256 and the parameters, so later runs on the same map skip this work. Delete the
directory to clear the cache.";

fn main() {
    if let Err(e) = run() {
        eprintln!("closedlight: {e:#}");
        std::process::exit(1);
    }
}

fn run() -> Result<()> {
    let cli = Cli::parse();
    match cli.command {
        Command::Eval {
            input,
            gpu,
            validation,
        } => {
            let stdout = io::stdout().lock();
            let (reader, what): (Box<dyn io::BufRead>, String) = match &input {
                Some(path) => {
                    let f = std::fs::File::open(path)
                        .with_context(|| format!("cannot open {}", path.display()))?;
                    (
                        Box::new(BufReader::new(f)),
                        format!("reading {}", path.display()),
                    )
                }
                None => (Box::new(io::stdin().lock()), "reading stdin".to_string()),
            };
            if gpu {
                let device = closedlight::gpu::Gpu::new(&closedlight::gpu::GpuOptions {
                    validation,
                    ..Default::default()
                })?;
                closedlight::eval::gpu::eval_stream_gpu(&device, reader, stdout).context(what)?;
                let messages = device.validation_messages();
                if !messages.is_empty() {
                    anyhow::bail!(
                        "the validation layer reported {} message(s); the first: {}",
                        messages.len(),
                        messages[0].replace('\n', " ")
                    );
                }
            } else {
                closedlight::eval::eval_stream(reader, stdout).context(what)?;
            }
        }
        Command::Precompute {
            env,
            cube_size,
            irradiance_sizes,
        } => precompute(env, cube_size, &irradiance_sizes)?,
        Command::FitLtc { out } => fit_ltc(&out)?,
        Command::Render(args) => cli::run(&args)?,
        Command::View(args) => cli::view(&args)?,
        Command::Report {
            table,
            count,
            json,
            rows,
            rounds,
            validation,
            out,
            frames,
            quick,
            size,
            panels,
        } => {
            let options = closedlight::report::ReportOptions {
                count,
                json,
                rows,
                rounds,
                validation,
                out,
                frames,
                quick,
                size,
                panels,
            };
            closedlight::report::run(&table, &options, &mut io::stdout().lock())?;
        }
    }
    Ok(())
}

fn fit_ltc(out: &std::path::Path) -> Result<()> {
    use closedlight::shading::ltc::{NS, NT, format};
    use closedlight::shading::ltc_fit::fit_table;
    let t0 = std::time::Instant::now();
    let table = fit_table(&|done| eprint!("\rfit-ltc: {done}/{NS} rows"));
    eprintln!();
    std::fs::write(out, format(&table)).with_context(|| format!("{}", out.display()))?;
    let mut l1 = table.l1.clone();
    l1.sort_by(f64::total_cmp);
    let worst = table
        .l1
        .iter()
        .enumerate()
        .max_by(|a, b| a.1.total_cmp(b.1))
        .map(|(k, e)| (k / NT, k % NT, *e))
        .expect("a table has nodes");
    println!(
        "{}: {} nodes in {:.1} s; fit error integral |D_ltc - D| dw: median {:.3e}, 90th percentile {:.3e}, worst {:.3e} at s = {:.4}, theta = {:.2} deg",
        out.display(),
        NS * NT,
        t0.elapsed().as_secs_f64(),
        l1[l1.len() / 2],
        l1[l1.len() * 9 / 10],
        worst.2,
        closedlight::shading::ltc::s_of(worst.0),
        closedlight::shading::ltc::theta_of(worst.1).to_degrees()
    );
    Ok(())
}

fn precompute(path: PathBuf, cube_size: usize, irradiance_sizes: &[usize]) -> Result<()> {
    use closedlight::env::{EnvSource, Environment, cache::Cache};
    use indicatif::{ProgressBar, ProgressStyle};
    let cache =
        Cache::from_env().context("no cache directory: set CLOSEDLIGHT_CACHE_DIR or HOME")?;
    let bar = ProgressBar::new(1);
    bar.set_style(
        ProgressStyle::with_template("{msg:>26} [{bar:40}] {pos}/{len} {elapsed}")
            .expect("static template")
            .progress_chars("=> "),
    );
    let mut progress = |stage: &str, done: u64, total: u64| {
        bar.set_message(stage.to_string());
        bar.set_length(total);
        bar.set_position(done);
    };
    let t0 = std::time::Instant::now();
    let env = Environment::load(
        &EnvSource::Equirect(path),
        cube_size,
        Some(cache),
        &mut progress,
    )?;
    let t_env = t0.elapsed();
    for &r in irradiance_sizes {
        env.irradiance_map(r, &mut progress)?;
    }
    bar.finish_and_clear();
    for w in &env.warnings {
        eprintln!("closedlight: warning: {w}");
    }
    println!("environment  {}", env.source);
    println!("sha256       {}", env.hash);
    println!(
        "cubemap      {cube_size} x {cube_size} x 6 texels ({})",
        if env.from_cache {
            "read from the cache"
        } else {
            "computed"
        }
    );
    println!(
        "dct          {cube_size} x {cube_size} coefficients x 6 faces x 3 channels x 3 images (radiance, folded, folded residual): every K <= {cube_size}"
    );
    println!("sh           order 8 (81 coefficients x 3 channels)");
    println!("irradiance   maps of size {irradiance_sizes:?}");
    println!(
        "time         {:.2} s (cubemap, DCT, SH), {:.2} s in all",
        t_env.as_secs_f64(),
        t0.elapsed().as_secs_f64()
    );
    for (p, size) in env.cache_files() {
        println!(
            "stored       {} ({:.1} KiB)",
            p.display(),
            size as f64 / 1024.0
        );
    }
    Ok(())
}
