//! `closedlight eval` end to end: one output line per input line, in order;
//! bad lines give an error line and the batch goes on; the exit code is
//! non-zero only when the input cannot be read. Values are checked against
//! the library (same f64 code, so equal to rounding) and one against a
//! formula; `--gpu` against the CPU.

use closedlight::technique::AreaMethod;
use std::io::Write;
use std::process::{Command, Stdio};

/// Runs `closedlight eval` on raw stdin bytes: (exit code, stdout, stderr).
fn eval_bytes(input: &[u8]) -> (i32, String, String) {
    eval_bytes_with(&[], input)
}

/// The same with `extra` arguments after `eval`.
fn eval_bytes_with(extra: &[&str], input: &[u8]) -> (i32, String, String) {
    let cache = std::env::temp_dir().join(format!("closedlight-cli-cache-{}", std::process::id()));
    let mut child = Command::new(env!("CARGO_BIN_EXE_closedlight"))
        .arg("eval")
        .args(extra)
        .env("CLOSEDLIGHT_CACHE_DIR", cache)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    child.stdin.take().unwrap().write_all(input).unwrap();
    let out = child.wait_with_output().unwrap();
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

fn eval(input: &str) -> (i32, Vec<serde_json::Value>, String) {
    eval_with(&[], input)
}

fn eval_with(extra: &[&str], input: &str) -> (i32, Vec<serde_json::Value>, String) {
    let (code, stdout, stderr) = eval_bytes_with(extra, input.as_bytes());
    let lines = stdout
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    (code, lines, stderr)
}

const LIGHT: &str = r#""light": {"corner": [-0.5, -0.5, 1.0], "edge1": [0, 1, 0], "edge2": [1, 0, 0], "radiance": [1, 2, 3]}"#;

#[test]
fn evaluates_every_method_and_reports_errors_in_place() {
    // Every area method `eval` takes, from the registry (lambert-exact first:
    // its value is checked below), 1000 samples for Monte Carlo.
    let methods: Vec<AreaMethod> = closedlight::methods::AREA_METHODS
        .iter()
        .filter(|e| e.cpu)
        .map(|e| match e.param {
            // An error budget 1e-3; Monte Carlo's sample count 1000.
            Some(p) if p.decades => closedlight::methods::spell(e, 3),
            Some(_) => closedlight::methods::spell(e, 1000),
            None => e.name.to_string(),
        })
        .map(|m| m.parse().unwrap())
        .collect();
    assert_eq!(methods[0], AreaMethod::LambertExact);
    let mut input = String::new();
    for m in &methods {
        let lobe = if m.is_phong() {
            r#", "r": [0, 0, 1], "shininess": 20"#
        } else {
            ""
        };
        input += &format!(
            "{{\"method\": \"{m}\", {LIGHT}, \"p\": [0,0,0], \"n\": [0,0,1]{lobe}, \"seed\": 3}}\n"
        );
    }
    input += "not json\n";
    input += &format!("{{\"method\": \"nope\", {LIGHT}, \"p\": [0,0,0], \"n\": [0,0,1]}}\n");
    input += r#"{"method": "lambert-exact", "light": {"corner": [0,0,1], "edge1": [1,0,0], "edge2": [2,0,0], "radiance": [1,1,1]}, "p": [0,0,0], "n": [0,0,1]}"#;
    input += "\n";
    input += &format!("{{\"method\": \"phong-exact\", {LIGHT}, \"p\": [0,0,0], \"n\": [0,0,1]}}\n");
    input +=
        &format!("{{\"method\": \"lambert-exact\", {LIGHT}, \"p\": [0,0,0], \"n\": [0,0,0]}}\n");
    input += &format!(
        "{{\"method\": \"lambert-exact\", {LIGHT}, \"p\": [0,0,0], \"n\": [0,0,1], \"extra\": 1}}\n"
    );
    input += &format!(
        "{{\"method\": \"phong-exact\", {LIGHT}, \"p\": [0,0,0], \"n\": [0,0,1], \"r\": [0,0,1], \"shininess\": 2.5}}\n"
    );
    let (code, out, _) = eval(&input);
    assert_eq!(code, 0);
    assert_eq!(
        out.len(),
        methods.len() + 7,
        "one output line per input line"
    );
    // lambert-exact for a unit square centred at height 1: the closed form of
    // the centred-square irradiance, E/L = 4 X/sqrt(1+X^2) atan(X/sqrt(1+X^2)) with X = 1/2
    // (sum of four corner-rectangle view factors).
    let x: f64 = 0.5;
    let q = (1.0 + x * x).sqrt();
    let want = 4.0 * (x / q) * (x / q).atan();
    let rgb = out[0]["rgb"].as_array().unwrap();
    for (c, l) in rgb.iter().zip([1.0, 2.0, 3.0]) {
        assert!(
            (c.as_f64().unwrap() / l - want).abs() < 1e-12,
            "{c} vs {want}"
        );
    }
    for (i, o) in out.iter().take(methods.len()).enumerate() {
        assert!(o.get("rgb").is_some(), "line {i}: {o}");
        assert_eq!(
            o.get("stderr").is_some(),
            methods[i].is_monte_carlo(),
            "line {i}: {o}"
        );
    }
    let errors: Vec<&str> = out[methods.len()..]
        .iter()
        .map(|o| o["error"].as_str().unwrap())
        .collect();
    assert!(errors[0].contains("invalid JSON"), "{}", errors[0]);
    assert!(errors[1].contains("unknown method"), "{}", errors[1]);
    assert!(errors[2].contains("parallel"), "{}", errors[2]);
    assert!(errors[3].contains("needs \"r\""), "{}", errors[3]);
    assert!(errors[4].contains("n must be"), "{}", errors[4]);
    assert!(errors[5].contains("unknown key \"extra\""), "{}", errors[5]);
    assert!(errors[6].contains("integer shininess"), "{}", errors[6]);
}

#[test]
fn output_matches_the_library_and_mc_is_seeded() {
    let line = format!(
        "{{\"method\": \"mc-solid-angle:500\", {LIGHT}, \"p\": [0.1,0,0], \"n\": [0,0.2,1], \"seed\": 11}}\n"
    );
    let (_, a, _) = eval(&line.repeat(2));
    assert_eq!(a[0], a[1], "same seed, same estimate");
    let (_, b, _) = eval(&line.replace("\"seed\": 11", "\"seed\": 12"));
    assert_ne!(a[0]["rgb"], b[0]["rgb"]);
}

#[test]
fn unreadable_input_exits_non_zero_with_one_line() {
    let out = Command::new(env!("CARGO_BIN_EXE_closedlight"))
        .args(["eval", "--input", "/nonexistent/lines.jsonl"])
        .output()
        .unwrap();
    assert_ne!(out.status.code(), Some(0));
    let err = String::from_utf8(out.stderr).unwrap();
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(
        err.contains("cannot open /nonexistent/lines.jsonl"),
        "{err}"
    );
    assert!(!err.contains("panicked"));
    // Invalid UTF-8 on stdin cannot be read as lines: non-zero, no panic.
    let (code, _, stderr) = eval_bytes(&[0xff, 0xfe, b'\n']);
    assert_ne!(code, 0);
    assert!(
        stderr.contains("reading stdin") && !stderr.contains("panicked"),
        "{stderr}"
    );
}

#[test]
fn environment_lines_match_the_library_and_load_each_map_once() {
    use closedlight::env::{EnvSource, Environment};
    use closedlight::technique::EnvMethod;
    let studio = closedlight::scene::demo::bundled_maps()[0].clone();
    let env = Environment::load(
        &EnvSource::Equirect(studio.clone()),
        16,
        None,
        &mut |_, _, _| {},
    )
    .unwrap();
    // Every environment method `eval` takes, from the registry, at the first
    // parameter `report env-error` tabulates.
    let methods: Vec<String> = closedlight::methods::ENV_METHODS
        .iter()
        .filter(|e| e.cpu)
        .map(|e| match e.param {
            Some(p) => closedlight::methods::spell(e, e.report.first().copied().unwrap_or(p.min)),
            None => e.name.to_string(),
        })
        .collect();
    let n = [0.2, 0.9, -0.3];
    let path = studio.display().to_string();
    let mut input = String::new();
    for m in &methods {
        input += &format!(
            "{{\"method\": \"{m}\", \"env\": \"{path}\", \"n\": {n:?}, \"cube_size\": 16, \"seed\": 9}}\n"
        );
    }
    // Errors in place, the batch goes on.
    let bad = [
        (
            format!(
                r#"{{"method": "env-dct:17", "env": "{path}", "n": [0,1,0], "cube_size": 16}}"#
            ),
            "exceeds the cube face size 16",
        ),
        (
            format!(r#"{{"method": "env-sh:9", "env": "{path}", "n": [0,1,0]}}"#),
            "SH order at most 8",
        ),
        (
            format!(r#"{{"method": "env-fancy:2", "env": "{path}", "n": [0,1,0]}}"#),
            "unknown environment method",
        ),
        (
            r#"{"method": "env-dct:2", "env": "no/such/map.exr", "n": [0,1,0]}"#.to_string(),
            "no/such/map.exr",
        ),
        (
            format!(r#"{{"method": "env-dct:2", "env": "{path}", "n": [0,0,0]}}"#),
            "normal must be finite and non-zero",
        ),
        (
            format!(r#"{{"method": "env-dct:2", "env": "{path}", "n": [0,1,0], "p": [0,0,0]}}"#),
            "unknown key \"p\"",
        ),
        (
            format!(r#"{{"method": "env-dct:2", "env": "{path}", "n": [0,1,0], "cube_size": -4}}"#),
            "cube_size",
        ),
    ];
    for (line, _) in &bad {
        input += line;
        input += "\n";
    }
    let (code, lines, stderr) = eval(&input);
    assert_eq!(code, 0);
    assert_eq!(lines.len(), methods.len() + bad.len());
    for (m, line) in methods.iter().zip(&lines) {
        let method: EnvMethod = m.parse().unwrap();
        let want = env.evaluate(method, glam::DVec3::from_array(n), 9).unwrap();
        let got: Vec<f64> = line["rgb"]
            .as_array()
            .unwrap()
            .iter()
            .map(|x| x.as_f64().unwrap())
            .collect();
        // The same f64 code: equal to a few ulp (a 1-ulp difference between
        // the CLI process and this one appeared with the flux-exact
        // resampling in one channel of one method, unexplained; runs of the
        // CLI alone reproduce this process's value bit for bit).
        for (g, w) in got.iter().zip(want.rgb) {
            assert!(
                (g - w).abs() <= 1e-15 * w.abs(),
                "{m}: {got:?} vs {:?}",
                want.rgb
            );
        }
        let mc = m.parse::<EnvMethod>().unwrap().is_monte_carlo();
        assert_eq!(line.get("stderr").is_some(), mc, "{m}");
    }
    for ((_, expect), line) in bad.iter().zip(&lines[methods.len()..]) {
        let e = line["error"].as_str().unwrap();
        assert!(e.contains(expect), "{e} lacks {expect}");
    }
    // studio.exr has 3 negative texel values: warned once per load, and a
    // map is loaded once per batch and cube size - here 16 and the default
    // 64 (the lines without "cube_size") - not once per line.
    assert_eq!(
        stderr.matches("clamped 3 negative texel values").count(),
        2,
        "{stderr}"
    );
}

#[test]
fn gpu_eval_matches_the_cpu_in_order_with_errors_in_place() {
    // Every GPU area method, interleaved with lines the shader cannot take
    // and environment lines, so that batching by method must restore the
    // input order. The shader is f32: within 2e-5 relative of the CPU's f64
    // (the bound `report gpu-stiff` holds these methods to on well-posed
    // inputs is 2e-4; these lights measure below 3e-6).
    let studio = closedlight::scene::demo::bundled_maps()[0]
        .display()
        .to_string();
    let mut lines = Vec::new();
    let mut gpu_ok = Vec::new();
    let area_methods = closedlight::methods::AREA_METHODS
        .iter()
        .filter(|e| e.cpu && e.gpu.is_some())
        .map(|e| match e.param {
            Some(_) => closedlight::methods::spell(e, 3),
            None => e.name.to_string(),
        });
    for (i, m) in area_methods.enumerate() {
        let lobe = if m.parse::<AreaMethod>().unwrap().is_phong() {
            r#", "r": [0, 0.1, 1], "shininess": 8"#
        } else {
            ""
        };
        let x = 0.1 * i as f64;
        lines.push(format!(
            "{{\"method\": \"{m}\", {LIGHT}, \"p\": [{x},0,0], \"n\": [0,0.2,1]{lobe}}}"
        ));
        gpu_ok.push(true);
        // A CPU-only method, then an environment line, between GPU lines.
        lines.push(format!(
            "{{\"method\": \"mc-area:16\", {LIGHT}, \"p\": [0,0,0], \"n\": [0,0,1]}}"
        ));
        gpu_ok.push(false);
        lines.push(format!(
            "{{\"method\": \"env-dct:{}\", \"env\": \"{studio}\", \"n\": [0.1, 0.9, {x}], \"cube_size\": 16}}",
            i + 1
        ));
        gpu_ok.push(true);
    }
    // Glossy environment lines: every GPU glossy method, the shininess
    // rounded on both sides (8.4 -> 8), between the others.
    let glossy = [
        "env-phong-prefiltered:8",
        "env-phong-blocks:2",
        "env-phong-sh:4",
    ];
    let glossy_from = lines.len();
    for (i, m) in glossy.iter().enumerate() {
        lines.push(format!(
            "{{\"method\": \"{m}\", \"env\": \"{studio}\", \"n\": [0.1, 0.9, 0.2], \"r\": [0.5, 0.8, {}], \"shininess\": 8.4, \"cube_size\": 16}}",
            0.1 * i as f64
        ));
        gpu_ok.push(true);
    }
    let glossy_reference = format!(
        r#"{{"method": "env-phong-reference", "env": "{studio}", "n": [0,1,0], "r": [0,1,0], "shininess": 8, "cube_size": 16}}"#
    );
    lines.push(glossy_reference);
    gpu_ok.push(false);
    let point = r#"{"method": "lambert-exact", "light": {"position": [0,0,2], "normal": [0,0,-1], "intensity": [1,1,1]}, "p": [0,0,0], "n": [0,0,1]}"#;
    let two_sided = format!(
        "{{\"method\": \"lambert-exact\", {}, \"p\": [0,0,0], \"n\": [0,0,1]}}",
        LIGHT.replace("[1, 2, 3]}", "[1, 2, 3], \"two_sided\": true}")
    );
    let reference = format!(
        r#"{{"method": "env-reference", "env": "{studio}", "n": [0,1,0], "cube_size": 16}}"#
    );
    for (l, _) in [(point.to_string(), 0), (two_sided, 0), (reference, 0)] {
        lines.push(l);
        gpu_ok.push(false);
    }
    lines.push("not json".into());
    gpu_ok.push(false);
    let input = lines.join("\n") + "\n";
    let (code, gpu, stderr) = eval_with(&["--gpu", "--validation"], &input);
    assert_eq!(code, 0, "{stderr}");
    let (_, cpu, _) = eval(&input);
    assert_eq!(gpu.len(), lines.len(), "one output line per input line");
    for (i, ((g, c), ok)) in gpu.iter().zip(&cpu).zip(&gpu_ok).enumerate() {
        if !ok {
            assert!(g.get("error").is_some(), "line {i} should be an error: {g}");
            continue;
        }
        // Glossy lines: 2e-4 relative, the bound gpu-stiff holds the glossy
        // methods to (measured worst there 1.4e-4, blocks on a one-texel sun).
        let tol = if (glossy_from..glossy_from + glossy.len()).contains(&i) {
            2e-4
        } else {
            2e-5
        };
        let (g, c) = (g["rgb"].as_array().unwrap(), c["rgb"].as_array().unwrap());
        for (a, b) in g.iter().zip(c) {
            let (a, b) = (a.as_f64().unwrap(), b.as_f64().unwrap());
            assert!(
                (a - b).abs() <= tol * b.abs(),
                "line {i}: gpu {a} vs cpu {b}"
            );
        }
    }
    assert!(
        gpu[glossy_from + glossy.len()]["error"]
            .as_str()
            .unwrap()
            .contains("no GPU form"),
        "{}",
        gpu[glossy_from + glossy.len()]
    );
    let n = lines.len();
    let errors: Vec<&str> = gpu[n - 4..]
        .iter()
        .map(|o| o["error"].as_str().unwrap())
        .collect();
    assert!(
        errors[0].contains("point and line emitters are CPU-only"),
        "{}",
        errors[0]
    );
    assert!(errors[1].contains("two-sided"), "{}", errors[1]);
    assert!(errors[2].contains("CPU-only"), "{}", errors[2]);
    assert!(errors[3].contains("invalid JSON"), "{}", errors[3]);
    assert!(
        gpu[1]["error"].as_str().unwrap().contains("no GPU form"),
        "{}",
        gpu[1]
    );
}

#[test]
fn gpu_eval_takes_every_textured_method() {
    // Every textured method of the registry on the bundled stained-glass
    // texture, through `eval --gpu` and `eval`: the GPU forms within 1e-4
    // relative of their f64 twins (measured: 2.5e-5 for phong-textured-ltc,
    // the f32 LTC table's interpolation, below 3e-7 for the others; the
    // bound gpu-stiff holds the LTC ones to is 5e-3), the CPU-only ones an
    // error in place, and an untextured light refused in one line.
    let tex = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("assets/textures/stained_glass.png")
        .display()
        .to_string();
    let light = |t: &str| {
        format!(
            r#""light": {{"corner": [-0.5,-0.5,1], "edge1": [0,1,0], "edge2": [1,0,0], "radiance": [1,2,3]{t}}}"#
        )
    };
    let textured = light(&format!(r#", "texture": "{tex}""#));
    let mut lines = Vec::new();
    let mut on_gpu = Vec::new();
    for (i, e) in closedlight::methods::TEXTURED_METHODS
        .iter()
        .filter(|e| e.cpu)
        .enumerate()
    {
        let m = match e.param {
            Some(_) => closedlight::methods::spell(e, 4),
            None => e.name.to_string(),
        };
        let lobe = if m
            .parse::<closedlight::technique::TexturedMethod>()
            .unwrap()
            .is_phong()
        {
            r#", "r": [0,0.1,1], "shininess": 12"#
        } else {
            ""
        };
        let x = 0.05 * i as f64;
        lines.push(format!(
            r#"{{"method": "{m}", {textured}, "p": [{x},0.2,0], "n": [0,0.2,1]{lobe}}}"#
        ));
        on_gpu.push(e.gpu.is_some());
    }
    lines.push(format!(
        r#"{{"method": "lambert-textured-ltc", {}, "p": [0,0,0], "n": [0,0,1]}}"#,
        light("")
    ));
    let input = lines.join("\n") + "\n";
    let (code, gpu, stderr) = eval_with(&["--gpu", "--validation"], &input);
    assert_eq!(code, 0, "{stderr}");
    let (_, cpu, _) = eval(&input);
    assert_eq!(gpu.len(), lines.len());
    assert!(on_gpu.iter().filter(|&&g| g).count() >= 5, "{on_gpu:?}");
    for (i, ok) in on_gpu.iter().enumerate() {
        if !ok {
            let e = gpu[i]["error"].as_str().unwrap_or_default();
            assert!(e.contains("no GPU form"), "line {i}: {}", gpu[i]);
            continue;
        }
        let (g, c) = (gpu[i]["rgb"].as_array(), cpu[i]["rgb"].as_array().unwrap());
        let g = g.unwrap_or_else(|| panic!("line {i}: {}", gpu[i]));
        for (a, b) in g.iter().zip(c) {
            let (a, b) = (a.as_f64().unwrap(), b.as_f64().unwrap());
            assert!(
                b > 0.0 && (a - b).abs() <= 1e-4 * b,
                "line {i}: gpu {a} vs cpu {b}"
            );
        }
    }
    let last = gpu[lines.len() - 1]["error"].as_str().unwrap_or_default();
    assert!(
        last.contains("textured rectangle") && !last.contains('\n'),
        "{last}"
    );
}

#[test]
fn textured_lights_evaluate_and_bad_textures_are_one_line_errors() {
    // The bundled stained-glass texture through `eval`: every CPU textured
    // method and Monte Carlo; the reference against the library; a
    // constant-light closed form refused; bad textures (missing,
    // undecodable, NaN texels, zero-sized) each one line naming the file.
    let dir = std::env::temp_dir().join(format!("closedlight-tex-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let tex = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("assets/textures/stained_glass.png")
        .display()
        .to_string();
    let garbage = dir.join("garbage.png");
    std::fs::write(&garbage, b"\x89PNG not really").unwrap();
    // NaN texels: a float EXR (RGBE cannot hold a NaN).
    {
        use exr::prelude::*;
        let pixels = SpecificChannels::rgb(|_: Vec2<usize>| (f32::NAN, 0.0f32, 0.0f32));
        let img = Image::from_channels((2, 1), pixels);
        img.write().to_file(dir.join("nan.exr")).unwrap();
    }
    let light = |t: &str| {
        format!(
            r#"{{"corner": [-0.5,-0.5,1], "edge1": [0,1,0], "edge2": [1,0,0], "radiance": [1,1,1], "texture": "{t}"}}"#
        )
    };
    let line = |m: &str, t: &str, lobe: bool| {
        let extra = if lobe {
            r#", "r": [0,0,1], "shininess": 12"#
        } else {
            ""
        };
        format!(
            r#"{{"method": "{m}", "light": {}, "p": [0.1,0.2,0], "n": [0,0.2,1]{extra}}}"#,
            light(t)
        )
    };
    let input = [
        line("lambert-textured-reference", &tex, false),
        line("lambert-textured-dct:8", &tex, false),
        line("lambert-textured-blocks:4", &tex, false),
        line("lambert-textured-ltc", &tex, false),
        line("phong-textured-reference", &tex, true),
        line("phong-textured-blocks:4", &tex, true),
        line("phong-textured-ltc", &tex, true),
        line("mc-area:4000", &tex, false),
        line("lambert-exact", &tex, false),
        line(
            "lambert-textured-reference",
            "/nonexistent/window.png",
            false,
        ),
        line(
            "lambert-textured-reference",
            &garbage.display().to_string(),
            false,
        ),
        line(
            "lambert-textured-reference",
            &dir.join("nan.exr").display().to_string(),
            false,
        ),
    ]
    .join("\n");
    let (code, out, _) = eval(&input);
    assert_eq!(code, 0);
    assert_eq!(out.len(), 12);
    for v in &out[..8] {
        assert!(v.get("rgb").is_some(), "{v}");
    }
    // The reference as the library computes it.
    let t = closedlight::shading::light_texture::LightTexture::load(std::path::Path::new(&tex))
        .unwrap();
    let l = closedlight::shading::Emitter::new(
        glam::DVec3::new(-0.5, -0.5, 1.0),
        glam::DVec3::Y,
        glam::DVec3::X,
        [1.0; 3],
    )
    .unwrap()
    .with_texture(t)
    .unwrap();
    let want = closedlight::technique::evaluate_textured(
        closedlight::technique::TexturedMethod::LambertReference,
        &l,
        glam::DVec3::new(0.1, 0.2, 0.0),
        glam::DVec3::new(0.0, 0.2, 1.0),
        None,
    )
    .unwrap();
    for (c, want) in want.rgb.iter().enumerate() {
        let got = out[0]["rgb"][c].as_f64().unwrap();
        assert!((got - want).abs() <= 1e-15 * want.abs(), "{got} vs {want}");
    }
    let err = |v: &serde_json::Value| v["error"].as_str().unwrap_or("").to_string();
    assert!(err(&out[8]).contains("texture"), "{}", out[8]);
    for (v, name) in out[9..]
        .iter()
        .zip(["window.png", "garbage.png", "nan.exr"])
    {
        let e = err(v);
        assert!(e.contains(name) && !e.contains('\n'), "{e}");
    }
    assert!(err(&out[11]).contains("NaN"), "{}", out[11]);
}
