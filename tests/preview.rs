//! The windowed preview under Xvfb (CI installs xvfb): frames are drawn,
//! presented and pass the validation layer; scripted keys switch methods
//! and toggles; the scene file is reloaded when it changes; the keys are
//! in `--help`; without a display the error is one line that names the fix.

mod map_cache;

use std::process::Command;

/// The binary under Xvfb (CI installs xvfb), arguments to follow.
fn xvfb_closedlight() -> Command {
    let mut c = Command::new("xvfb-run");
    c.args(["-a", "-s", "-screen 0 640x480x24"])
        .arg(env!("CARGO_BIN_EXE_closedlight"));
    c
}

/// The map cache every preview here shares, filled before the first one
/// starts: the default map's cube and glossy bake take ~20 s cold, and
/// tests running side by side each made them while the other did.
fn cache_dir() -> std::path::PathBuf {
    static WARM: std::sync::OnceLock<std::path::PathBuf> = std::sync::OnceLock::new();
    WARM.get_or_init(|| {
        let dir = map_cache::dir();
        let out = xvfb_closedlight()
            .args(["view", "--frames", "1", "--size", "16x16"])
            .env("CLOSEDLIGHT_CACHE_DIR", &dir)
            .output()
            .expect("xvfb-run (Debian package xvfb; .ci/run installs it)");
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(out.status.success(), "warming the cache: {stderr}");
        dir
    })
    .clone()
}

/// `closedlight view ARGS` under Xvfb with the shared cache, which must
/// succeed: its JSON line (`--frames N --json`) and its stdout.
fn view_json(args: &[&str]) -> (serde_json::Value, String) {
    let out = xvfb_closedlight()
        .arg("view")
        .args(args)
        .env("CLOSEDLIGHT_CACHE_DIR", cache_dir())
        .output()
        .expect("xvfb-run (Debian package xvfb; .ci/run installs it)");
    let stdout = String::from_utf8_lossy(&out.stdout).into_owned();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    (serde_json::from_str(stdout.trim()).unwrap(), stdout)
}

#[test]
fn preview_draws_frames_under_xvfb_with_validation() {
    let out = xvfb_closedlight()
        .args([
            "view",
            "--frames",
            "3",
            "--size",
            "96x64",
            "--validation",
            "--json",
        ])
        .env("CLOSEDLIGHT_CACHE_DIR", cache_dir())
        .output()
        .expect("xvfb-run (Debian package xvfb; .ci/run installs it)");
    let stdout = String::from_utf8_lossy(&out.stdout);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{stderr}");
    assert!(stdout.contains("\"frames_drawn\":3"), "{stdout} {stderr}");
    // --json: each frame's size, GPU pass times and samples a pixel; the
    // view is still, so the second frame is sample 0 of its mean and the
    // third averages two.
    let line: serde_json::Value = serde_json::from_str(stdout.trim()).unwrap();
    let frames = line["frames"].as_array().expect("frames");
    assert_eq!(frames.len(), 3, "{line}");
    for (f, samples) in frames.iter().zip([1, 1, 2]) {
        assert_eq!(
            (f["width"].as_u64(), f["height"].as_u64()),
            (Some(96), Some(64)),
            "{f}"
        );
        assert_eq!(f["samples"].as_u64(), Some(samples), "{f}");
        assert_eq!(f["shadows"], "pcss", "{f}");
        let t = &f["timings"];
        let total = t["total_ms"].as_f64().expect("timestamps");
        let parts: f64 = ["shadow_ms", "gbuffer_ms", "lighting_ms", "tonemap_ms"]
            .iter()
            .map(|k| t[k].as_f64().unwrap())
            .sum();
        assert!(total > 0.0 && parts <= total * 1.001, "{t}");
    }
}

#[test]
fn preview_without_a_display_is_a_one_line_error() {
    let out = Command::new(env!("CARGO_BIN_EXE_closedlight"))
        .args(["view", "--frames", "1", "--env-method", "none"])
        .env_remove("DISPLAY")
        .env_remove("WAYLAND_DISPLAY")
        .env("CLOSEDLIGHT_CACHE_DIR", cache_dir())
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    assert_eq!(stderr.lines().count(), 1, "{stderr}");
    assert!(
        stderr.contains("xvfb-run") && !stderr.contains("panicked"),
        "{stderr}"
    );
}

#[test]
fn keys_switch_methods_live_and_every_frame_passes_validation() {
    // Scripted keys, one a frame: previous area method, next environment
    // method, its parameter up, shadows off, error view; then two frames
    // without a key. Each presented frame is written out (the image with
    // its overlays). Below the overlay (rows 110..160 of 160; the overlay
    // is 16 px a line, 5 lines here) a switch must change the image, and a
    // frame without a key must repeat the one before it exactly: the error
    // view, made once for its camera and methods, covers the frame (the
    // still samples under it are a_still_view_converges_to_render_spp's).
    // Without a frame budget: each frame after a key would be a moving one,
    // rendered smaller (the_frame_budget_shrinks_moving_frames_only).
    let dir = cache_dir().with_extension("keys");
    let _ = std::fs::remove_dir_all(&dir);
    let env = concat!(env!("CARGO_MANIFEST_DIR"), "/assets/env/studio.exr");
    let out = xvfb_closedlight()
        .args(["view", "--frames", "8", "--size", "160x160", "--validation"])
        .args([
            "--env",
            env,
            "--keys",
            "A,e,+,s,x",
            "--target-fps",
            "0",
            "--key-frames",
        ])
        .arg(&dir)
        .env("CLOSEDLIGHT_CACHE_DIR", cache_dir())
        .output()
        .expect("xvfb-run (Debian package xvfb; .ci/run installs it)");
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{stderr}");
    let frames: Vec<image::RgbaImage> = (0..8)
        .map(|i| {
            image::open(dir.join(format!("frame-{i:03}.png")))
                .unwrap()
                .to_rgba8()
        })
        .collect();
    let diff = |a: &image::RgbaImage, b: &image::RgbaImage| -> f64 {
        let mut sum = 0.0;
        for y in 110..160 {
            for x in 0..160 {
                let (p, q) = (a.get_pixel(x, y), b.get_pixel(x, y));
                sum += (0..3)
                    .map(|c| (p[c] as f64 - q[c] as f64).abs())
                    .sum::<f64>();
            }
        }
        sum / (50.0 * 160.0 * 3.0)
    };
    for (i, key) in ["A", "e", "+", "s", "x"].iter().enumerate() {
        let d = diff(&frames[i], &frames[i + 1]);
        assert!(d > 0.02, "key {key}: mean change {d} (8-bit levels)");
    }
    for i in 6..8 {
        assert_eq!(
            diff(&frames[i - 1], &frames[i]),
            0.0,
            "frame {i} without a key changed"
        );
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

/// A still view converges to `render --spp N`'s picture: after a first
/// frame at pixel centres, N still frames are `render --spp N`'s samples,
/// so its frame N + 1 equals render's PNG of the same camera and settings
/// below the overlay within one 8-bit level, 0.05 levels on average (the
/// two running means add the same samples in another order: f32
/// rounding); and it differs from the first frame (the samples did
/// arrive: rt:2's grain and the silhouettes). The first still frame
/// repeats the frame before it exactly: it is sample 0 again (the still
/// view spends one frame on it). The ratio's filter is off here: with it,
/// each still frame filters the accumulated pair with its own sample's
/// G-buffer as the guide (jittered), render with sample 0's (pixel
/// centres), so the two differ in penumbrae and at silhouettes (measured
/// on this crop: 0.12 levels on average, 57 at worst).
#[test]
fn a_still_view_converges_to_render_spp() {
    let n = 4;
    let dir = cache_dir().with_extension("still");
    let _ = std::fs::remove_dir_all(&dir);
    let look = [
        "--size",
        "160x160",
        "--env-method",
        "sh:2",
        "--shadows",
        "rt:2",
        "--denoise",
        "off",
    ];
    let view = xvfb_closedlight()
        .args(["view", "--frames", &(n + 1).to_string(), "--validation"])
        .args(look)
        .arg("--key-frames")
        .arg(&dir)
        .env("CLOSEDLIGHT_CACHE_DIR", cache_dir())
        .output()
        .expect("xvfb-run (Debian package xvfb; .ci/run installs it)");
    assert!(
        view.status.success(),
        "{}",
        String::from_utf8_lossy(&view.stderr)
    );
    let png = dir.join("render.png");
    let render = Command::new(env!("CARGO_BIN_EXE_closedlight"))
        .args(["render", "--spp", &n.to_string(), "--quiet", "--validation"])
        .args(look)
        .arg("--out")
        .arg(&png)
        .env("CLOSEDLIGHT_CACHE_DIR", cache_dir())
        .output()
        .unwrap();
    assert!(
        render.status.success(),
        "{}",
        String::from_utf8_lossy(&render.stderr)
    );
    let open = |p: std::path::PathBuf| image::open(p).unwrap().to_rgba8();
    let (first, last, want) = (
        open(dir.join("frame-000.png")),
        open(dir.join(format!("frame-{n:03}.png"))),
        open(png),
    );
    let (mut worst, mut sum, mut moved) = (0i32, 0.0, 0.0);
    for y in 110..160 {
        for x in 0..160 {
            let (p, q, f) = (
                last.get_pixel(x, y),
                want.get_pixel(x, y),
                first.get_pixel(x, y),
            );
            for c in 0..3 {
                let d = (p[c] as i32 - q[c] as i32).abs();
                worst = worst.max(d);
                sum += d as f64;
                moved += (p[c] as f64 - f[c] as f64).abs();
            }
        }
    }
    let count = 50.0 * 160.0 * 3.0;
    assert!(
        worst <= 1 && sum / count < 0.05,
        "worst {worst}, mean {}",
        sum / count
    );
    // The first still frame is sample 0, the frame before it again
    // (pixel centres, the same seed), through the separate tonemap pass in
    // place of the fused one: the same image, as the frames are
    // deterministic.
    let second = open(dir.join("frame-001.png"));
    for y in 110..160 {
        for x in 0..160 {
            assert_eq!(first.get_pixel(x, y), second.get_pixel(x, y), "({x}, {y})");
        }
    }
    assert!(
        moved / count > 0.05,
        "the still frames changed nothing: {}",
        moved / count
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn view_help_lists_the_keys() {
    let out = Command::new(env!("CARGO_BIN_EXE_closedlight"))
        .args(["view", "--help"])
        .output()
        .unwrap();
    let help = String::from_utf8_lossy(&out.stdout);
    for (key, what) in [
        ("a / A", "area method"),
        ("e / E", "environment method"),
        ("t / T", "textured-light method"),
        ("+ / -", "parameter"),
        ("s", "shadows"),
        ("b", "background"),
        ("x", "error view"),
        ("h", "key list"),
    ] {
        assert!(
            help.lines()
                .any(|l| l.trim_start().starts_with(key) && l.contains(what)),
            "{key}: {help}"
        );
    }
}

#[test]
fn the_scene_file_is_reloaded_when_it_changes() {
    // A sphere under a light, in a scene file; once the preview has drawn
    // its first frames the file's sphere turns from red to blue. Later
    // frames must show blue where earlier ones showed red at the image
    // centre (the sphere, below the overlay's reach on a 160x320 window).
    let dir = cache_dir().with_extension("reload");
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let scene = |rgb: &str| {
        format!(
            r#"
[camera]
kind = "perspective"
position = [0.0, 0.0, 4.0]
target = [0.0, 0.0, 0.0]
[[object]]
shape = "sphere"
center = [0.0, 0.0, 0.0]
radius = 1.0
albedo = {rgb}
[[area_light]]
corner = [-1.0, 1.0, 3.0]
edge1 = [0.0, 2.0, 0.0]
edge2 = [2.0, 0.0, 0.0]
radiance = [4.0, 4.0, 4.0]
"#
        )
    };
    let file = dir.join("scene.toml");
    std::fs::write(&file, scene("[0.9, 0.1, 0.1]")).unwrap();
    // Dated in the past, so that the rewrite below is seen as a change on
    // any file system's timestamp resolution without waiting.
    std::fs::File::options()
        .write(true)
        .open(&file)
        .unwrap()
        .set_modified(std::time::SystemTime::now() - std::time::Duration::from_secs(60))
        .unwrap();
    let frames = dir.join("frames");
    let child = xvfb_closedlight()
        .arg("view")
        .arg(&file)
        .args([
            "--frames",
            "150",
            "--size",
            "160x320",
            "--validation",
            "--key-frames",
        ])
        .arg(&frames)
        .env("CLOSEDLIGHT_CACHE_DIR", cache_dir())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .expect("xvfb-run (Debian package xvfb; .ci/run installs it)");
    let frame = |i: usize| frames.join(format!("frame-{i:03}.png"));
    let wait_for = |i: usize| {
        let t = std::time::Instant::now();
        while !frame(i).exists() {
            assert!(t.elapsed().as_secs() < 120, "frame {i} not drawn in 120 s");
            std::thread::sleep(std::time::Duration::from_millis(50));
        }
    };
    wait_for(3);
    std::fs::write(&file, scene("[0.1, 0.1, 0.9]")).unwrap();
    let out = child.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{stderr}");
    let centre = |i: usize| {
        let img = image::open(frame(i)).unwrap().to_rgba8();
        let p = img.get_pixel(80, 160);
        [p[0], p[1], p[2]]
    };
    let (before, after) = (centre(2), centre(149));
    assert!(before[0] > 2 * before[2].max(1), "red at first: {before:?}");
    assert!(
        after[2] > 2 * after[0].max(1),
        "blue after the reload: {after:?}"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn memory_stays_flat_over_frames() {
    // Peak RSS after 5 and after 45 frames of the same small lighting
    // variant (point baseline, no map). lavapipe recompiles a small shader
    // at every draw when its branches read uniform-block values, keeping
    // each copy: the lighting pass's per-frame data once lived in one, and
    // the peak grew by 92 MB over these 40 frames (measured with that
    // build; 0.5 MB now). The limit, 40 MB, is far above allocator noise.
    let rss = |frames: &str| -> i64 {
        let out = xvfb_closedlight()
            .args([
                "view",
                "--frames",
                frames,
                "--size",
                "256x256",
                "--validation",
            ])
            .args(["--area-method", "point", "--env-method", "none"])
            .env("CLOSEDLIGHT_CACHE_DIR", cache_dir())
            .output()
            .expect("xvfb-run (Debian package xvfb; .ci/run installs it)");
        let stdout = String::from_utf8_lossy(&out.stdout);
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let v: serde_json::Value = serde_json::from_str(stdout.trim()).unwrap();
        v["max_rss_kb"].as_i64().unwrap()
    };
    let (few, many) = (rss("5"), rss("45"));
    assert!(
        many - few < 40 * 1024,
        "peak RSS {few} KB after 5 frames, {many} KB after 45"
    );
}

/// `--env-spin`: the map turns with wall-clock time from `--env-rotation`
/// (every frame's turn in its JSON record), and the still view does not
/// accumulate while it turns (each frame one sample).
#[test]
fn the_environment_spins_and_the_view_does_not_accumulate() {
    let out = xvfb_closedlight()
        .args([
            "view",
            "--frames",
            "3",
            "--size",
            "64x48",
            "--validation",
            "--json",
            "--env-rotation",
            "10",
            "--env-spin",
            "3600",
        ])
        .env("CLOSEDLIGHT_CACHE_DIR", cache_dir())
        .output()
        .expect("xvfb-run (Debian package xvfb; .ci/run installs it)");
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let line: serde_json::Value = serde_json::from_str(stdout.trim()).unwrap();
    let frames = line["frames"].as_array().expect("frames");
    let turns: Vec<f64> = frames
        .iter()
        .map(|f| f["env_rotation_deg"].as_f64().unwrap())
        .collect();
    let samples: Vec<u64> = frames
        .iter()
        .map(|f| f["samples"].as_u64().unwrap())
        .collect();
    // The first frame at the start; each later one turned by 3600 degrees
    // a second times the time between them (a frame takes milliseconds).
    assert_eq!(turns[0], 10.0, "{turns:?}");
    assert!(turns[1] != turns[0] && turns[2] != turns[1], "{turns:?}");
    assert_eq!(samples, [1, 1, 1], "{line}");
}

/// `--target-fps`: a moving view renders smaller once a frame is over
/// the budget (here 100000 fps, 0.008 ms of passes, which no device meets
/// at 128x96: down to the floor, a quarter of each side, after the first
/// frame), a still view at the window's size whatever the budget, and
/// `--target-fps 0` always at the window's size.
#[test]
fn the_frame_budget_shrinks_moving_frames_only() {
    let run = |extra: &[&str]| {
        let out = xvfb_closedlight()
            .args(["view", "--frames", "4", "--size", "128x96", "--validation"])
            .args(["--json", "--env-method", "sh:2", "--shadows", "off"])
            .args(extra)
            .env("CLOSEDLIGHT_CACHE_DIR", cache_dir())
            .output()
            .expect("xvfb-run (Debian package xvfb; .ci/run installs it)");
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let line: serde_json::Value =
            serde_json::from_str(String::from_utf8_lossy(&out.stdout).trim()).unwrap();
        line["frames"]
            .as_array()
            .expect("frames")
            .iter()
            .map(|f| {
                let size = (f["width"].as_u64().unwrap(), f["height"].as_u64().unwrap());
                (size, f["tier"].as_str().map(str::to_string))
            })
            .collect::<Vec<_>>()
    };
    let sizes = |frames: &[((u64, u64), Option<String>)]| -> Vec<(u64, u64)> {
        frames.iter().map(|f| f.0).collect()
    };
    let tiers = |frames: &[((u64, u64), Option<String>)]| -> Vec<Option<String>> {
        frames.iter().map(|f| f.1.clone()).collect()
    };
    let full = (128, 96);
    // Moving: the first frame at full size and the given methods, the
    // rest at the floor and the motion tier (view's default, 1e-2).
    let moving = run(&["--orbit", "5", "--target-fps", "100000"]);
    assert_eq!(moving[0], (full, None), "no frame measured yet: {moving:?}");
    assert!(
        moving[1..]
            .iter()
            .all(|f| *f == ((32, 24), Some("1e-2".into()))),
        "{moving:?}"
    );
    let still = run(&["--target-fps", "100000"]);
    assert!(still.iter().all(|f| *f == (full, None)), "{still:?}");
    // No budget: neither the size nor the tier.
    let unbudgeted = run(&["--orbit", "5", "--target-fps", "0"]);
    assert!(
        unbudgeted.iter().all(|f| *f == (full, None)),
        "{unbudgeted:?}"
    );
    // `m` steps the tier (1e-2 to 1e-3) from the frame after it.
    let stepped = run(&["--orbit", "5", "--target-fps", "100000", "--keys", "m"]);
    assert_eq!(sizes(&stepped)[1..], [(32, 24); 3]);
    let want: Vec<Option<String>> = [None, Some("1e-3"), Some("1e-3"), Some("1e-3")]
        .iter()
        .map(|t| t.map(str::to_string))
        .collect();
    assert_eq!(tiers(&stepped), want, "{stepped:?}");
}

/// `report preview` (offscreen, no window): one row a bundled scene, the
/// moving size between a quarter of the window and the window, every
/// figure finite, and the still view closer to converged after 4 samples
/// than after 1.
#[test]
fn report_preview_prints_its_rows() {
    let out = Command::new(env!("CARGO_BIN_EXE_closedlight"))
        .args([
            "report",
            "preview",
            "--size",
            "32x32",
            "--json",
            "--validation",
        ])
        .env("CLOSEDLIGHT_CACHE_DIR", cache_dir())
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let rows: Vec<serde_json::Value> = String::from_utf8_lossy(&out.stdout)
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    assert_eq!(rows.len(), 3, "{rows:?}");
    for r in &rows {
        let w = r["moving_width"].as_u64().unwrap();
        assert!((8..=32).contains(&w), "{r}");
        for k in [
            "moving_passes_ms",
            "moving_error",
            "full_frame_ms",
            "still_s",
        ] {
            let v = r[k].as_f64().unwrap_or(f64::NAN);
            assert!(v.is_finite() && v > 0.0, "{k}: {r}");
        }
        let (one, four) = (
            r["error_after_1"].as_f64().unwrap(),
            r["error_after_4"].as_f64().unwrap(),
        );
        assert!(four < one, "{r}");
    }
}

/// Starting returns before the data is made, and polling gives it once
/// it is, after which a frame's data for the same methods is a lookup.
#[test]
fn a_slow_precompute_does_not_block_its_caller() {
    let texels = (0..6 * 16 * 16)
        .map(|i| [(i % 7) as f64, (i % 5) as f64, 1.0])
        .collect();
    let env = std::sync::Arc::new(closedlight::env::Environment::from_cubemap(
        closedlight::env::cubemap::Cubemap::from_texels(16, texels),
        "test",
    ));
    let settings = closedlight::render::RenderSettings {
        env_method: Some(closedlight::technique::EnvMethod::IrradianceMap(16)),
        env_phong_method: Some(closedlight::technique::EnvPhongMethod::Prefiltered(8)),
        ..closedlight::render::RenderSettings::default()
    };
    let t = std::time::Instant::now();
    let mut job =
        closedlight::render::precompute::EnvJob::start(vec![env.clone()], settings.clone());
    let started = t.elapsed().as_secs_f64();
    assert!(job.serves(&settings));
    let first_poll = job.poll();
    let outcome = loop {
        if let Some(r) = job.poll() {
            break r;
        }
        std::thread::sleep(std::time::Duration::from_millis(5));
    };
    let made = t.elapsed().as_secs_f64();
    outcome.unwrap();
    assert!(job.poll().is_none(), "given once");
    let t = std::time::Instant::now();
    closedlight::technique::data::prepare_env(&env, settings.env_method, settings.env_phong_method)
        .unwrap();
    let again = t.elapsed().as_secs_f64();
    eprintln!("start {started:.4} s, made after {made:.3} s, again {again:.4} s");
    // The data takes a tenth of a second or more here; starting it
    // takes a thread's start.
    assert!(
        first_poll.is_none() && made > 10.0 * started,
        "{started} {made}"
    );
    assert!(again < 0.5 * made, "{again} against {made}");
}

#[test]
fn the_sky_keys_step_the_hour_beside_the_frames() {
    // June at 45 N: the sun rises near 4.3h. `]` makes the sky at 5h, `[`
    // the one at 4.5h again, and a second `[` (4h, the sun down) is
    // refused in the overlay and changes nothing. Each new sky restarts
    // the still view's mean; the refused key does not.
    let (line, stdout) = view_json(&[
        "--sky",
        "4.5",
        "--keys",
        "],[,[",
        "--frames",
        "5",
        "--json",
        "--size",
        "48x48",
        "--env-phong-method",
        "none",
        "--validation",
    ]);
    let frames = line["frames"].as_array().expect("frames");
    let hours: Vec<f64> = frames
        .iter()
        .map(|f| f["sky_hour"].as_f64().unwrap())
        .collect();
    assert_eq!(hours, [4.5, 5.0, 4.5, 4.5, 4.5], "{stdout}");
    let samples: Vec<u64> = frames
        .iter()
        .map(|f| f["samples"].as_u64().unwrap())
        .collect();
    assert_eq!(samples, [1, 1, 1, 1, 2], "{stdout}");
}

#[test]
fn maps_cross_fade_over_time_without_accumulating() {
    // Two maps, a long period: every frame mixes the first and the second
    // at a weight that grows with the wall clock, and none accumulates.
    let maps = format!(
        "{0}/assets/env/studio.exr,{0}/assets/env/forest.exr",
        env!("CARGO_MANIFEST_DIR")
    );
    let (line, stdout) = view_json(&[
        "--env",
        &maps,
        "--env-cycle",
        "1000",
        "--frames",
        "4",
        "--json",
        "--size",
        "48x48",
        "--validation",
    ]);
    let frames = line["frames"].as_array().expect("frames");
    let mix: Vec<(u64, f64)> = frames
        .iter()
        .map(|f| {
            (
                f["env_mix"][0].as_u64().unwrap(),
                f["env_mix"][1].as_f64().unwrap(),
            )
        })
        .collect();
    assert_eq!(mix[0], (0, 0.0), "{stdout}");
    assert!(
        mix.windows(2).all(|w| w[0].0 == 0 && w[1].1 > w[0].1),
        "{mix:?}"
    );
    assert!(frames.iter().all(|f| f["samples"] == 1), "{stdout}");
    // While maps cycle, a key that steps to a budgeted method is refused
    // and undone: `E` from view's sh:2 is env-auto; the `a` after it
    // changes the area method and leaves the environment's.
    let (line, _) = view_json(&[
        "--env",
        &maps,
        "--env-cycle",
        "1000",
        "--frames",
        "3",
        "--json",
        "--size",
        "32x32",
        "--keys",
        "E,a",
    ]);
    let frames = line["frames"].as_array().unwrap();
    let env: Vec<&str> = frames
        .iter()
        .map(|f| f["env_method"].as_str().unwrap())
        .collect();
    let area: Vec<&str> = frames
        .iter()
        .map(|f| f["area_method"].as_str().unwrap())
        .collect();
    assert!(
        env.iter().all(|m| *m == env[0]) && !env[0].contains("auto"),
        "{env:?}"
    );
    assert!(
        area[2] != area[1],
        "the key after a refused one works: {area:?}"
    );
    // One map, or a budgeted method, is refused in one line.
    for (env, method, says) in [
        (
            format!("{}/assets/env/studio.exr", env!("CARGO_MANIFEST_DIR")),
            "sh:2",
            "two or more",
        ),
        (maps.clone(), "auto:1e-2", "measured on each map"),
    ] {
        let out = xvfb_closedlight()
            .args([
                "view",
                "--env",
                &env,
                "--env-cycle",
                "2",
                "--env-method",
                method,
            ])
            .args(["--frames", "1"])
            .env("CLOSEDLIGHT_CACHE_DIR", cache_dir())
            .output()
            .expect("xvfb-run");
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(1), "{err}");
        assert!(err.contains(says), "{err}");
    }
}
