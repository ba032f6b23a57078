//! Scene files: the documented example parses, and bad input gives one
//! clear line naming the file and the problem (and, through the CLI, a
//! non-zero exit and no panic).

use closedlight::scene::{Projection, Scene};
use std::path::Path;

const EXAMPLE: &str = r#"
[camera]
kind = "perspective"
position = [0.0, 1.0, 4.0]
target = [0.0, 0.0, 0.0]
up = [0.0, 1.0, 0.0]
fov_y_degrees = 40.0

[environment]
path = "env/studio.exr"
intensity = 1.0
cube_size = 64

[[object]]
shape = "sphere"
center = [0.0, 0.0, 0.0]
radius = 1.0
albedo = [0.8, 0.8, 0.8]
specular = [0.0, 0.0, 0.0]
shininess = 0.0

[[object]]
shape = "plane"
point = [0.0, -1.0, 0.0]
normal = [0.0, 1.0, 0.0]
size = 10.0

[[area_light]]
corner = [-0.5, 2.0, -0.5]
edge1 = [1.0, 0.0, 0.0]
edge2 = [0.0, 0.0, 1.0]
radiance = [10.0, 10.0, 10.0]

[[spot_light]]
position = [2.0, 3.0, 1.0]
direction = [-0.5, -1.0, -0.3]
intensity = [20.0, 20.0, 20.0]
inner_cone_degrees = 15.0
outer_cone_degrees = 30.0

[[directional_light]]
direction = [0.3, -1.0, -0.2]
irradiance = [0.5, 0.5, 0.5]

[[point_light]]
position = [-2.0, 1.0, 2.0]
intensity = [3.0, 3.0, 3.0]
"#;

fn err(text: &str) -> String {
    let e = Scene::parse(text, Path::new("scenes/s.toml"))
        .unwrap_err()
        .to_string();
    assert!(!e.contains('\n'), "one line: {e}");
    assert!(e.starts_with("scenes/s.toml"), "names the file: {e}");
    e
}

#[test]
fn the_documented_example_parses() {
    let s = Scene::parse(EXAMPLE, Path::new("scenes/s.toml")).unwrap();
    assert_eq!(s.objects.len(), 2);
    assert_eq!(s.lights.len(), 1);
    assert_eq!(s.punctual_lights.len(), 3);
    assert!(s.punctual_lights.iter().any(|l| matches!(
        l.kind,
        closedlight::scene::Punctual::Spot { inner_cone, outer_cone, direction }
            if (inner_cone - 15f64.to_radians()).abs() < 1e-12
                && (outer_cone - 30f64.to_radians()).abs() < 1e-12
                && (direction.length() - 1.0).abs() < 1e-12
    )));
    assert!(
        matches!(s.camera.projection, Projection::Perspective { fov_y_degrees } if fov_y_degrees == 40.0)
    );
    // Relative to the scene file's directory.
    assert_eq!(
        s.environment.unwrap().source,
        closedlight::env::EnvSource::Equirect("scenes/env/studio.exr".into())
    );
    // The sphere's vertices lie on the sphere, normals unit and radial.
    for v in &s.objects[0].mesh.vertices {
        let r = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
        assert!((r - 1.0).abs() < 1e-6 && (v[3] - v[0]).abs() < 1e-6);
    }
}

#[test]
fn bad_scenes_give_one_line_errors() {
    let e = err("[camera\nkind = 1");
    assert!(e.contains(":1:8:"), "line and column: {e}");
    let e = err(&EXAMPLE.replace("radius = 1.0", "radius = 1.0\nradiu = 2.0"));
    assert!(e.contains("unknown field `radiu`"), "{e}");
    let e = err(&EXAMPLE.replace("edge2 = [0.0, 0.0, 1.0]", "edge2 = [2.0, 0.0, 0.0]"));
    assert!(e.contains("area_light 1"), "degenerate light: {e}");
    let e = err(&EXAMPLE.replace(
        "radiance = [10.0, 10.0, 10.0]",
        "radiance = [nan, 10.0, 10.0]",
    ));
    assert!(
        e.contains("area_light 1") && e.contains("radiance"),
        "NaN radiance: {e}"
    );
    let e = err(&EXAMPLE.replace("corner = [-0.5, 2.0, -0.5]", "corner = [-0.5, inf, -0.5]"));
    assert!(e.contains("area_light 1"), "{e}");
    let e = err(&EXAMPLE.replace("radius = 1.0", "radius = -1.0"));
    assert!(e.contains("object 1"), "{e}");
    let e = err(&EXAMPLE.replace("kind = \"perspective\"", "kind = \"fisheye\""));
    assert!(e.contains("fisheye"), "{e}");
    let e = err(&EXAMPLE.replace("target = [0.0, 0.0, 0.0]", "target = [0.0, 1.0, 4.0]"));
    assert!(e.contains("camera"), "{e}");
    let e = err(&EXAMPLE.replace("shape = \"plane\"", "shape = \"torus\""));
    assert!(e.contains("torus"), "{e}");
    let e = err(&EXAMPLE.replace("shininess = 0.0", "shininess = -3.0"));
    assert!(e.contains("shininess"), "{e}");
    let e = err(&EXAMPLE.replace("outer_cone_degrees = 30.0", "outer_cone_degrees = 10.0"));
    assert!(e.contains("spot_light 1") && e.contains("cone"), "{e}");
    let e = err(&EXAMPLE.replace(
        "direction = [0.3, -1.0, -0.2]",
        "direction = [0.0, 0.0, 0.0]",
    ));
    assert!(
        e.contains("directional_light 1") && e.contains("direction"),
        "{e}"
    );
    let e = err(&EXAMPLE.replace(
        "intensity = [3.0, 3.0, 3.0]",
        "intensity = [3.0, -1.0, 3.0]",
    ));
    assert!(
        e.contains("point_light 1") && e.contains("intensity"),
        "{e}"
    );
}

#[test]
fn the_cli_reports_bad_inputs_in_one_line_without_panicking() {
    let dir = std::env::temp_dir().join(format!("closedlight-scene-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    // An environment map with a NaN texel.
    exr::prelude::write_rgb_file(dir.join("nan.exr"), 2, 1, |x, _| {
        if x == 0 {
            (f32::NAN, 0.0f32, 0.0f32)
        } else {
            (1.0, 1.0, 1.0)
        }
    })
    .unwrap();
    let cases = [
        (
            "missing-map.toml",
            EXAMPLE.replace("env/studio.exr", "no/such/map.exr"),
            "no/such/map.exr",
        ),
        (
            "nan-map.toml",
            EXAMPLE.replace("env/studio.exr", "nan.exr"),
            "NaN or infinite",
        ),
        ("syntax.toml", "[camera\n".to_string(), "syntax.toml:1:"),
        (
            "unknown.toml",
            EXAMPLE.replace("size = 10.0", "size = 10.0\ncolour = 1"),
            "unknown field `colour`",
        ),
        (
            "zero-light.toml",
            EXAMPLE.replace("edge1 = [1.0, 0.0, 0.0]", "edge1 = [0.0, 0.0, 0.0]"),
            "area_light 1",
        ),
    ];
    for (name, text, expect) in cases {
        let path = dir.join(name);
        std::fs::write(&path, text).unwrap();
        let out = std::process::Command::new(env!("CARGO_BIN_EXE_closedlight"))
            .arg("render")
            .arg(&path)
            .arg("--out")
            .arg(dir.join("x.png"))
            .env("CLOSEDLIGHT_CACHE_DIR", dir.join("cache"))
            .output()
            .unwrap();
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(1), "{name}: {stderr}");
        assert!(!stderr.contains("panicked"), "{name}: {stderr}");
        let last = stderr.lines().last().unwrap_or("");
        assert!(
            last.starts_with("closedlight: ") && last.contains(expect),
            "{name}: {stderr}"
        );
        assert_eq!(
            stderr.lines().filter(|l| !l.contains("warning")).count(),
            1,
            "{name}: one line: {stderr}"
        );
    }
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn no_vulkan_driver_is_a_one_line_error_naming_the_fix() {
    let dir = std::env::temp_dir().join(format!("closedlight-novk-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let studio = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/env/studio.exr");
    // Without a map, and with a new map that would be made on the GPU: the
    // missing driver is one line, before any of the map is made on the CPU
    // instead (the flux-exact resample alone takes 5.5 s here).
    for args in [
        vec!["--env-method".into(), "none".into()],
        vec!["--env".into(), studio.into_os_string()],
    ] {
        let t = std::time::Instant::now();
        let out = std::process::Command::new(env!("CARGO_BIN_EXE_closedlight"))
            .arg("render")
            .args(&args)
            .arg("--out")
            .arg(dir.join("x.png"))
            .env("VK_ICD_FILENAMES", dir.join("no-such-icd.json"))
            .env("VK_DRIVER_FILES", dir.join("no-such-icd.json"))
            .env("CLOSEDLIGHT_CACHE_DIR", dir.join("cache"))
            .output()
            .unwrap();
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(1), "{args:?}: {stderr}");
        assert_eq!(stderr.lines().count(), 1, "{args:?}: {stderr}");
        assert!(
            stderr.contains("mesa-vulkan-drivers") && !stderr.contains("panicked"),
            "{args:?}: {stderr}"
        );
        assert!(
            t.elapsed().as_secs_f64() < 3.0,
            "{args:?}: {:?}",
            t.elapsed()
        );
    }
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn a_light_facing_away_from_everything_is_a_warning_not_a_silent_black_frame() {
    let dir = std::env::temp_dir().join(format!("closedlight-away-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let scene = dir.join("away.toml");
    // edge1 x edge2 = +X x -Z = +Y: the light emits upward, away from the sphere.
    std::fs::write(
        &scene,
        r#"[camera]
kind = "perspective"
position = [0.0, 1.0, 4.0]
target = [0.0, 0.0, 0.0]
[[object]]
shape = "sphere"
center = [0.0, 0.0, 0.0]
radius = 1.0
[[area_light]]
corner = [-0.5, 2.0, -0.5]
edge1 = [1.0, 0.0, 0.0]
edge2 = [0.0, 0.0, -1.0]
radiance = [10.0, 10.0, 10.0]
"#,
    )
    .unwrap();
    let render = |scene: &std::path::Path| {
        let out = std::process::Command::new(env!("CARGO_BIN_EXE_closedlight"))
            .arg("render")
            .arg(scene)
            .args(["--size", "32x32", "--out"])
            .arg(dir.join("away.png"))
            .output()
            .unwrap();
        assert!(out.status.success());
        String::from_utf8_lossy(&out.stderr).into_owned()
    };
    let stderr = render(&scene);
    assert!(
        stderr.contains("entirely black") && stderr.contains("face away"),
        "{stderr}"
    );
    // Control: the same light turned to face the sphere gives no warning.
    let facing = dir.join("facing.toml");
    std::fs::write(
        &facing,
        std::fs::read_to_string(&scene)
            .unwrap()
            .replace("edge2 = [0.0, 0.0, -1.0]", "edge2 = [0.0, 0.0, 1.0]"),
    )
    .unwrap();
    let stderr = render(&facing);
    assert!(!stderr.contains("entirely black"), "{stderr}");
}

/// Every bundled scene loads (its meshes, textures and map paths resolve),
/// so a scene added to `assets/scenes` cannot ship broken.
#[test]
fn every_bundled_scene_loads() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/scenes");
    let mut n = 0;
    for e in std::fs::read_dir(&dir).unwrap().flatten() {
        let p = e.path();
        if p.extension().is_some_and(|x| x == "toml") {
            let s = closedlight::scene::Scene::load(&p)
                .unwrap_or_else(|e| panic!("{}: {e}", p.display()));
            assert!(
                !s.objects.is_empty() && !s.lights.is_empty(),
                "{}",
                p.display()
            );
            n += 1;
        }
    }
    assert!(n >= 4, "{n} scenes");
}
