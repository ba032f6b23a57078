//! glTF import: the bundled model (triangles, bounds, a lavapipe render
//! against the oracle), a textured quad's G-buffer albedo against its
//! sRGB-decoded texels, node transforms against hand-computed matrices,
//! and a corpus of broken files through the CLI (one line, exit 1, never a
//! panic).

#![allow(clippy::needless_range_loop)] // per-channel loops over parallel arrays

mod gpu_common;

mod map_cache;

use closedlight::env::Environment;
use closedlight::scene::gltf_import::{MAX_TEXTURE_SIDE, import};
use closedlight::scene::{Scene, placement_matrix};
use closedlight::technique::AreaMethod;
use closedlight::technique::EnvMethod;
use glam::{DMat4, DQuat, DVec3};
use gpu_common::{EnvLight, compare, oracle, render};
use serde_json::{Value, json};
use std::path::{Path, PathBuf};

fn model() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/models/suzanne.glb")
}

fn temp_dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("closedlight-gltf-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn base64(data: &[u8]) -> String {
    const A: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let mut s = String::new();
    for c in data.chunks(3) {
        let v = (c[0] as u32) << 16
            | (*c.get(1).unwrap_or(&0) as u32) << 8
            | *c.get(2).unwrap_or(&0) as u32;
        for i in 0..4 {
            if i <= c.len() {
                s.push(A[(v >> (18 - 6 * i) & 63) as usize] as char);
            } else {
                s.push('=');
            }
        }
    }
    s
}

/// A one-mesh glTF: positions, optional UVs and indices in one data-URI
/// buffer; `extra` is merged into the document.
fn gltf_doc(
    positions: &[[f32; 3]],
    uvs: Option<&[[f32; 2]]>,
    indices: &[u32],
    extra: Value,
) -> Value {
    gltf_doc_with(positions, uvs, indices, &[], extra)
}

/// [`gltf_doc`] with more float vertex attributes: `(semantic, type, values)`.
fn gltf_doc_with(
    positions: &[[f32; 3]],
    uvs: Option<&[[f32; 2]]>,
    indices: &[u32],
    more: &[(&str, &str, Vec<f32>)],
    extra: Value,
) -> Value {
    let mut bin: Vec<u8> = Vec::new();
    let mut views = vec![];
    let mut push = |bytes: Vec<u8>, bin: &mut Vec<u8>| {
        views.push(json!({"buffer": 0, "byteOffset": bin.len(), "byteLength": bytes.len()}));
        bin.extend(bytes);
        views.len() - 1
    };
    let pos_view = push(
        positions
            .iter()
            .flatten()
            .flat_map(|x| x.to_le_bytes())
            .collect(),
        &mut bin,
    );
    let idx_view = push(
        indices.iter().flat_map(|x| x.to_le_bytes()).collect(),
        &mut bin,
    );
    let uv_view = uvs.map(|u| {
        push(
            u.iter().flatten().flat_map(|x| x.to_le_bytes()).collect(),
            &mut bin,
        )
    });
    // min/max are required for POSITION; from the finite values only, so
    // the NaN/Inf cases reach the position check.
    let bound = |f: fn(f32, f32) -> f32, init: f32| -> Vec<f32> {
        (0..3)
            .map(|c| {
                positions
                    .iter()
                    .map(|p| p[c])
                    .filter(|x| x.is_finite())
                    .fold(init, f)
            })
            .collect()
    };
    let (lo, hi) = (bound(f32::min, f32::MAX), bound(f32::max, f32::MIN));
    let mut accessors = vec![
        json!({"bufferView": pos_view, "componentType": 5126, "count": positions.len(), "type": "VEC3", "min": lo, "max": hi}),
        json!({"bufferView": idx_view, "componentType": 5125, "count": indices.len(), "type": "SCALAR"}),
    ];
    let mut attributes = json!({"POSITION": 0});
    if let Some(v) = uv_view {
        accessors.push(json!({"bufferView": v, "componentType": 5126, "count": positions.len(), "type": "VEC2"}));
        attributes["TEXCOORD_0"] = json!(2);
    }
    for (semantic, ty, values) in more {
        let v = push(
            values.iter().flat_map(|x| x.to_le_bytes()).collect(),
            &mut bin,
        );
        accessors.push(
            json!({"bufferView": v, "componentType": 5126, "count": positions.len(), "type": ty}),
        );
        attributes[*semantic] = json!(accessors.len() - 1);
    }
    let mut doc = json!({
        "asset": {"version": "2.0"},
        "buffers": [{"byteLength": bin.len(), "uri": format!("data:application/octet-stream;base64,{}", base64(&bin))}],
        "bufferViews": views,
        "accessors": accessors,
        "meshes": [{"primitives": [{"attributes": attributes, "indices": 1, "material": 0}]}],
        "materials": [{"pbrMetallicRoughness": {"baseColorFactor": [1.0, 1.0, 1.0, 1.0], "metallicFactor": 0.0, "roughnessFactor": 1.0}}],
        "nodes": [{"mesh": 0}],
        "scenes": [{"nodes": [0]}],
        "scene": 0
    });
    merge(&mut doc, extra);
    doc
}

fn merge(a: &mut Value, b: Value) {
    match (a, b) {
        (Value::Object(a), Value::Object(b)) => {
            for (k, v) in b {
                merge(a.entry(k).or_insert(Value::Null), v);
            }
        }
        (a, b) => *a = b,
    }
}

#[test]
fn bundled_model_imports_with_its_triangles_and_bounds() {
    let m = import(&model(), DMat4::IDENTITY, None).unwrap();
    // From the decoded Draco mesh (assets/tools/decode_suzi.py) and the
    // package's accessor min/max.
    assert_eq!(m.triangles, 14842);
    let (lo, hi) = m.bounds;
    let want_lo = DVec3::new(-0.9297301, -0.6697948, -0.5447863);
    let want_hi = DVec3::new(0.9297301, 0.66824925, 0.57613355);
    assert!(
        (lo - want_lo).abs().max_element() < 1e-6 && (hi - want_hi).abs().max_element() < 1e-6,
        "{lo} {hi}"
    );
    assert!(m.warnings.is_empty(), "{:?}", m.warnings);
    // Default material: base colour 0.8, metallic 0, roughness 0.5.
    let mat = &m.objects[0].material;
    assert!(
        mat.albedo.iter().all(|&a| (a - 0.8).abs() < 1e-7),
        "{:?}",
        mat.albedo
    );
    assert!((mat.specular[0] - 0.04).abs() < 1e-12);
    assert_eq!(mat.shininess, 30.0); // 2/alpha^2 - 2, alpha = 0.25
}

/// Renders the model at `path` framed with its default light under the
/// forest map (phong-exact, sh:2, 64x64) and checks it against the oracle
/// on the read-back G-buffer: limits as for phong-exact in
/// tests/gpu_render.rs (f32 recurrence, no fallback), plus SH's 1e-6.
fn model_matches_the_oracle(path: &Path) -> (Scene, closedlight::render::Frame) {
    let scene = Scene::from_model(
        path,
        Some(&Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/env/forest.exr")),
    )
    .unwrap();
    let e = scene.environment.as_ref().unwrap();
    let env =
        Environment::load(&e.source, 16, Some(map_cache::cache()), &mut |_, _, _| {}).unwrap();
    let m = AreaMethod::PhongExact;
    let frame = render(
        &scene,
        Some(&env),
        Some(m),
        Some(EnvMethod::Sh(2)),
        (64, 64),
    );
    let (worst, p99, median, count) = compare(&frame, &|i| {
        oracle(
            &frame,
            i,
            &scene,
            Some(m),
            Some(EnvLight::diffuse(&env, EnvMethod::Sh(2))),
        )
    });
    assert!(count >= 1000, "{count}");
    assert!(
        worst < 2e-3 && p99 < 5e-4 && median < 1e-5,
        "worst {worst:.2e} p99 {p99:.2e} median {median:.2e}"
    );
    (scene, frame)
}

#[test]
fn bundled_model_renders_like_the_oracle() {
    model_matches_the_oracle(&model());
}

fn srgb_png(w: u32, h: u32, f: impl Fn(u32, u32) -> [u8; 3]) -> Vec<u8> {
    let mut img = image::RgbaImage::new(w, h);
    for (x, y, p) in img.enumerate_pixels_mut() {
        let c = f(x, y);
        *p = image::Rgba([c[0], c[1], c[2], 255]);
    }
    let mut out = Vec::new();
    img.write_to(&mut std::io::Cursor::new(&mut out), image::ImageFormat::Png)
        .unwrap();
    out
}

#[test]
fn textured_quad_albedo_is_the_srgb_decoded_texture() {
    // A 4x4 texture on a quad that fills an orthographic view, nearest
    // filtering: at each texel's centre the G-buffer albedo must be the
    // base colour factor times the texel decoded from sRGB. Tolerance 2e-3
    // absolute: the GPU decodes the sRGB format itself, and llvmpipe does
    // it by a polynomial approximation (measured against the exact EOTF:
    // 7.7e-5 at byte 10, 5.8e-4 at 80, 1.2e-3 at 220; relative <= 2.5%).
    let texel = |x: u32, y: u32| [(x * 80) as u8, (y * 70 + 10) as u8, ((x + y) * 30) as u8];
    let factor = [0.5, 1.0, 0.25];
    let clamp = json!({"magFilter": 9728, "minFilter": 9728, "wrapS": 33071, "wrapT": 33071});
    let material = json!({"pbrMetallicRoughness": {"baseColorFactor": [factor[0], factor[1], factor[2], 1.0], "baseColorTexture": {"index": 0}, "metallicFactor": 0.0}});
    let (scene, frame) = material_quad(
        "texture",
        4,
        clamp,
        &[("tex.png", &texel)],
        material,
        &[],
        &[],
    );
    let tex = scene.objects[0]
        .material
        .base_color_texture
        .clone()
        .expect("texture imported");
    let w = 64u32;
    for ty in 0..4 {
        for tx in 0..4 {
            // Texel (tx, ty) spans pixels [16 tx, 16 tx + 16) x [16 ty, 16 ty + 16).
            let (px, py) = (16 * tx + 8, 16 * ty + 8);
            let got = frame.albedo[(py * w + px) as usize];
            let lin = tex.linear_texel(tx, ty);
            for c in 0..3 {
                let want = factor[c] * lin[c];
                assert!(
                    (got[c] as f64 - want).abs() < 2e-3,
                    "texel ({tx},{ty}) channel {c}: {} vs {want}",
                    got[c]
                );
            }
        }
    }
    // And the texture itself decoded as written.
    assert_eq!(tex.levels[0].2[..3], texel(0, 0));
    assert_eq!(
        tex.levels.len(),
        1,
        "no mips for a nearest, non-mipmapped sampler"
    );
}

#[test]
fn node_transforms_compose_as_hand_computed_matrices() {
    // Parent: translation (1, 2, 3), 90 degrees about Y; child: scale 2,
    // translation (0, 1, 0); the mesh is one triangle on the child. Then
    // the scene file's placement: translation (0, 0, -5), scale 0.5.
    let positions = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]];
    let q = DQuat::from_rotation_y(std::f64::consts::FRAC_PI_2);
    let doc = gltf_doc(
        &positions,
        None,
        &[0, 1, 2],
        json!({
            "nodes": [
                {"translation": [1.0, 2.0, 3.0], "rotation": [q.x, q.y, q.z, q.w], "children": [1]},
                {"mesh": 0, "scale": [2.0, 2.0, 2.0], "translation": [0.0, 1.0, 0.0]}
            ],
            "scenes": [{"nodes": [0]}]
        }),
    );
    let dir = temp_dir("nodes");
    let path = dir.join("nodes.gltf");
    std::fs::write(&path, doc.to_string()).unwrap();
    let placement = placement_matrix(DVec3::new(0.0, 0.0, -5.0), DVec3::ZERO, DVec3::splat(0.5));
    let m = import(&path, placement, None).unwrap();
    let parent = DMat4::from_translation(DVec3::new(1.0, 2.0, 3.0)) * DMat4::from_quat(q);
    let child =
        DMat4::from_translation(DVec3::new(0.0, 1.0, 0.0)) * DMat4::from_scale(DVec3::splat(2.0));
    let world = placement * parent * child;
    let v = &m.objects[0].mesh.vertices;
    for (i, p) in positions.iter().enumerate() {
        let want = world.transform_point3(DVec3::new(p[0] as f64, p[1] as f64, p[2] as f64));
        let got = DVec3::new(v[i][0] as f64, v[i][1] as f64, v[i][2] as f64);
        assert!((got - want).length() < 1e-5, "vertex {i}: {got} vs {want}");
    }
    // Generated normal: the triangle's (x cross z = -y in the mesh) rotated.
    let n = DVec3::new(v[0][3] as f64, v[0][4] as f64, v[0][5] as f64);
    assert!((n - DVec3::NEG_Y).length() < 1e-5, "{n}");
    assert!(
        m.warnings
            .iter()
            .any(|w| w.contains("no normals; generated"))
    );
    // Scene-file rotations: about X first, then Y, then Z.
    let r = placement_matrix(DVec3::ZERO, DVec3::new(90.0, 90.0, 0.0), DVec3::ONE);
    assert!((r.transform_vector3(DVec3::Y) - DVec3::X).length() < 1e-12);
    std::fs::remove_dir_all(dir).unwrap();
}

/// Runs `closedlight render` on `input`; (exit code, stderr).
fn render_cli(input: &Path, dir: &Path) -> (Option<i32>, String) {
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_closedlight"))
        .arg("render")
        .arg(input)
        .args(["--size", "32x32", "--env-method", "none", "--out"])
        .arg(dir.join("out.png"))
        .env("CLOSEDLIGHT_CACHE_DIR", dir.join("cache"))
        .output()
        .unwrap();
    (
        out.status.code(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

#[test]
fn broken_files_fail_in_one_line_and_never_panic() {
    let dir = temp_dir("corpus");
    let glb = std::fs::read(model()).unwrap();
    let tri = [[0.0f32, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]];
    let good = gltf_doc(&tri, None, &[0, 1, 2], json!({}));
    let with = |extra: Value| {
        let mut d = good.clone();
        merge(&mut d, extra);
        d.to_string().into_bytes()
    };
    let mut huge_png = Vec::new();
    image::RgbaImage::new(MAX_TEXTURE_SIDE + 1, 1)
        .write_to(
            &mut std::io::Cursor::new(&mut huge_png),
            image::ImageFormat::Png,
        )
        .unwrap();
    std::fs::write(dir.join("huge.png"), &huge_png).unwrap();
    let texture = |uri: &str| {
        with(json!({
            "images": [{"uri": uri}],
            "textures": [{"source": 0}],
            "materials": [{"pbrMetallicRoughness": {"baseColorTexture": {"index": 0}}}]
        }))
    };
    let nan_doc = gltf_doc(
        &[[f32::NAN, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]],
        None,
        &[0, 1, 2],
        json!({}),
    );
    let inf_doc = gltf_doc(
        &[[0.0, f32::INFINITY, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]],
        None,
        &[0, 1, 2],
        json!({}),
    );
    let cases: Vec<(&str, Vec<u8>, &str)> = vec![
        (
            "truncated.glb",
            glb[..glb.len() / 3].to_vec(),
            "truncated or corrupt GLB",
        ),
        (
            "magic.glb",
            [b"glTX".as_slice(), &glb[4..]].concat(),
            "not a GLB file",
        ),
        (
            "notgltf.gltf",
            br#"{"hello": "world"}"#.to_vec(),
            "not a valid glTF",
        ),
        (
            "notjson.gltf",
            b"this is not json".to_vec(),
            "not a valid glTF",
        ),
        (
            "nobuffer.gltf",
            with(json!({"buffers": [{"byteLength": 48, "uri": "missing.bin"}]})),
            "missing.bin",
        ),
        (
            "short-buffer.gltf",
            with(
                json!({"buffers": [{"byteLength": 4000, "uri": good["buffers"][0]["uri"].clone()}]}),
            ),
            "declares 4000",
        ),
        (
            "accessor-range.gltf",
            with(
                json!({"accessors": [{"bufferView": 0, "componentType": 5126, "count": 300, "type": "VEC3", "min": [0, 0, 0], "max": [1, 1, 0]}, good["accessors"][1].clone()]}),
            ),
            "out of range",
        ),
        (
            "accessor-type.gltf",
            with(
                json!({"accessors": [{"bufferView": 0, "componentType": 5121, "count": 3, "type": "VEC3", "min": [0, 0, 0], "max": [1, 1, 0]}, good["accessors"][1].clone()]}),
            ),
            "POSITION",
        ),
        (
            "index-range.gltf",
            gltf_doc(&tri, None, &[0, 1, 7], json!({}))
                .to_string()
                .into_bytes(),
            "index 7 is out of range",
        ),
        (
            "nan.gltf",
            nan_doc.to_string().into_bytes(),
            "NaN or infinite",
        ),
        (
            "inf.gltf",
            inf_doc.to_string().into_bytes(),
            "NaN or infinite",
        ),
        (
            "no-triangles.gltf",
            gltf_doc(&tri, None, &[0, 1], json!({}))
                .to_string()
                .into_bytes(),
            "no triangles",
        ),
        (
            "points.gltf",
            with(json!({"meshes": [{"primitives": [{"attributes": {"POSITION": 0}, "mode": 0}]}]})),
            "no triangles",
        ),
        (
            "missing-texture.gltf",
            texture("nowhere.png"),
            "nowhere.png",
        ),
        ("huge-texture.gltf", texture("huge.png"), "8193x1"),
        (
            "draco.gltf",
            with(
                json!({"extensionsUsed": ["KHR_draco_mesh_compression"], "extensionsRequired": ["KHR_draco_mesh_compression"]}),
            ),
            "KHR_draco_mesh_compression",
        ),
        (
            "cycle.gltf",
            with(json!({"nodes": [{"mesh": 0, "children": [0]}]})),
            "node",
        ),
        ("empty.glb", Vec::new(), "not a GLB file"),
        // Found by fuzzing: POSITION naming a missing accessor panicked inside gltf-json's validation.
        (
            "no-accessor.gltf",
            with(
                json!({"meshes": [{"primitives": [{"attributes": {"POSITION": 9}, "indices": 1}]}]}),
            ),
            "refers to accessor 9",
        ),
        // Found by fuzzing: a GLB header length below 12 overflowed inside the gltf crate.
        (
            "short-header.glb",
            [
                b"glTF".as_slice(),
                &2u32.to_le_bytes(),
                &3u32.to_le_bytes(),
                &glb[12..40],
            ]
            .concat(),
            "truncated or corrupt GLB",
        ),
    ];
    for (name, bytes, expect) in &cases {
        let path = dir.join(name);
        std::fs::write(&path, bytes).unwrap();
        let (code, stderr) = render_cli(&path, &dir);
        let errors: Vec<&str> = stderr.lines().filter(|l| !l.contains("warning:")).collect();
        assert!(!stderr.contains("panicked"), "{name}: {stderr}");
        assert_eq!(code, Some(1), "{name}: {stderr}");
        assert_eq!(errors.len(), 1, "{name}: one line: {stderr}");
        assert!(
            errors[0].starts_with("closedlight: ") && errors[0].contains(expect),
            "{name}: expected {expect:?} in {stderr}"
        );
        assert!(
            errors[0].contains(name),
            "{name}: the error names the file: {stderr}"
        );
    }
    // The same files as scene-file meshes: the same one-line errors.
    for (name, _, expect) in &cases {
        let toml = format!(
            "[camera]\nkind = \"perspective\"\nposition = [0.0, 0.0, 3.0]\ntarget = [0.0, 0.0, 0.0]\n[[object]]\nshape = \"mesh\"\npath = \"{name}\"\n"
        );
        let scene = dir.join(format!("{name}.toml"));
        std::fs::write(&scene, toml).unwrap();
        let (code, stderr) = render_cli(&scene, &dir);
        assert!(
            !stderr.contains("panicked") && code == Some(1) && stderr.contains(expect),
            "{name} via TOML: {stderr}"
        );
    }
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn punctual_point_lights_import_and_render_like_the_oracle() {
    // A floor lit by two KHR_lights_punctual point lights (one on a
    // translated node, one under a scaled parent) and a spot at the floor's
    // height (it lights nothing there); no rectangle lights, so the shortcut
    // adds none. GPU vs oracle at every covered pixel, as the
    // closed-form area methods (the point kernel is a few f32 operations:
    // 1e-5 worst).
    let floor = [
        [-2.0f32, 0.0, -2.0],
        [2.0, 0.0, -2.0],
        [2.0, 0.0, 2.0],
        [-2.0, 0.0, 2.0],
    ];
    let doc = gltf_doc(
        &floor,
        None,
        &[0, 2, 1, 0, 3, 2],
        json!({
            "extensionsUsed": ["KHR_lights_punctual"],
            "extensions": {"KHR_lights_punctual": {"lights": [
                {"type": "point", "color": [1.0, 0.5, 0.25], "intensity": 3.0},
                {"type": "point", "color": [0.2, 0.4, 1.0], "intensity": 2.0},
                {"type": "spot", "intensity": 1.0, "spot": {"innerConeAngle": 0.1, "outerConeAngle": 0.5}}
            ]}},
            "nodes": [
                {"mesh": 0, "children": [1, 2, 3]},
                {"translation": [0.5, 1.0, 0.2], "extensions": {"KHR_lights_punctual": {"light": 0}}},
                {"scale": [2.0, 2.0, 2.0], "children": [4]},
                {"extensions": {"KHR_lights_punctual": {"light": 2}}},
                {"translation": [-0.5, 0.4, -0.3], "extensions": {"KHR_lights_punctual": {"light": 1}}}
            ],
            "materials": [{"pbrMetallicRoughness": {"baseColorFactor": [0.9, 0.9, 0.9, 1.0], "metallicFactor": 0.0, "roughnessFactor": 0.6}}]
        }),
    );
    let dir = temp_dir("lights");
    let path = dir.join("lights.gltf");
    std::fs::write(&path, doc.to_string()).unwrap();
    let scene = Scene::from_model(&path, None).unwrap();
    assert!(scene.lights.is_empty());
    // Two point lights and the spot (under the scaled parent, at its origin,
    // aimed along the node's -Z).
    assert_eq!(scene.punctual_lights.len(), 3);
    let spot = scene
        .punctual_lights
        .iter()
        .find_map(|l| match l.kind {
            closedlight::scene::Punctual::Spot {
                direction,
                inner_cone,
                outer_cone,
            } => Some((l.position, direction, inner_cone, outer_cone)),
            _ => None,
        })
        .expect("the spot is imported");
    assert!(spot.0.length() < 1e-12 && (spot.1 + DVec3::Z).length() < 1e-12);
    assert!((spot.2 - 0.1).abs() < 1e-7 && (spot.3 - 0.5).abs() < 1e-7);
    let second = scene
        .punctual_lights
        .iter()
        .find(|l| l.intensity[2] > 1.0)
        .unwrap();
    assert!(
        (second.position - DVec3::new(-1.0, 0.8, -0.6)).length() < 1e-6,
        "{}",
        second.position
    );
    assert!(
        !scene.warnings.iter().any(|w| w.contains("spot")),
        "{:?}",
        scene.warnings
    );
    for m in [AreaMethod::LambertExact, AreaMethod::PhongExact] {
        let frame = render(&scene, None, Some(m), None, (48, 48));
        let (worst, _, _, count) = compare(&frame, &|i| oracle(&frame, i, &scene, Some(m), None));
        assert!(count >= 1000, "{count}");
        assert!(worst < 1e-5, "{m}: worst {worst:.2e}");
    }
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn spot_and_directional_lights_import_and_render_like_the_oracle() {
    // A floor under a spot aimed straight down (node rotated -90 degrees
    // about X turns its -Z to -Y) and a directional light slanting in.
    let floor = [
        [-3.0f32, 0.0, -3.0],
        [3.0, 0.0, -3.0],
        [3.0, 0.0, 3.0],
        [-3.0, 0.0, 3.0],
    ];
    let s = std::f64::consts::FRAC_1_SQRT_2;
    let doc = gltf_doc(
        &floor,
        None,
        &[0, 2, 1, 0, 3, 2],
        json!({
            "extensionsUsed": ["KHR_lights_punctual"],
            "extensions": {"KHR_lights_punctual": {"lights": [
                {"type": "spot", "color": [1.0, 0.9, 0.8], "intensity": 4.0, "spot": {"innerConeAngle": 0.2, "outerConeAngle": 0.5}},
                {"type": "directional", "color": [0.3, 0.4, 0.5], "intensity": 0.5}
            ]}},
            "nodes": [
                {"mesh": 0, "children": [1, 2]},
                {"translation": [0.3, 1.5, -0.2], "rotation": [-s, 0.0, 0.0, s], "extensions": {"KHR_lights_punctual": {"light": 0}}},
                {"rotation": [-0.3826834, 0.0, 0.0, 0.9238795], "extensions": {"KHR_lights_punctual": {"light": 1}}}
            ],
            "materials": [{"pbrMetallicRoughness": {"baseColorFactor": [0.9, 0.9, 0.9, 1.0], "metallicFactor": 0.0, "roughnessFactor": 0.5}}]
        }),
    );
    let dir = temp_dir("spot");
    let path = dir.join("spot.gltf");
    std::fs::write(&path, doc.to_string()).unwrap();
    let scene = Scene::from_model(&path, None).unwrap();
    assert!(scene.lights.is_empty());
    assert_eq!(scene.punctual_lights.len(), 2);
    for l in &scene.punctual_lights {
        match l.kind {
            closedlight::scene::Punctual::Spot { direction, .. } => {
                assert!((direction + DVec3::Y).length() < 1e-6, "{direction}")
            }
            closedlight::scene::Punctual::Directional { direction } => {
                // -Z rotated -45 degrees about X: (0, -1, -1)/sqrt(2).
                let want = DVec3::new(0.0, -1.0, -1.0).normalize();
                assert!((direction - want).length() < 1e-6, "{direction}")
            }
            other => panic!("unexpected {other:?}"),
        }
    }
    for m in [AreaMethod::LambertExact, AreaMethod::PhongExact] {
        let frame = render(&scene, None, Some(m), None, (48, 48));
        let (worst, _, _, count) = compare(&frame, &|i| oracle(&frame, i, &scene, Some(m), None));
        assert!(count >= 1000, "{count}");
        // As for point lights: a few f32 operations per light, plus the
        // falloff's square (1e-5 measured headroom).
        assert!(worst < 1e-5, "{m}: worst {worst:.2e}");
        // The spot's pool: the floor is brighter under it than far out,
        // where only the directional light reaches.
        let lum = |i: usize| frame.beauty[i][0] + frame.beauty[i][1];
        let covered: Vec<usize> = (0..frame.beauty.len())
            .filter(|&i| frame.position[i][3] == 1.0)
            .collect();
        let under = covered
            .iter()
            .copied()
            .min_by(|&a, &b| {
                let d = |i: usize| {
                    let q = frame.position[i];
                    (q[0] - 0.3).powi(2) + (q[2] + 0.2).powi(2)
                };
                d(a).total_cmp(&d(b))
            })
            .unwrap();
        let outside = covered
            .iter()
            .copied()
            .find(|&i| {
                let q = frame.position[i];
                (q[0] - 0.3).hypot(q[2] + 0.2) > 1.5 * 0.5f32.tan() + 0.2
            })
            .expect("floor outside the cone");
        assert!(
            lum(under) > 3.0 * lum(outside),
            "{} vs {}",
            lum(under),
            lum(outside)
        );
    }
    std::fs::remove_dir_all(dir).unwrap();
}

/// A texel function: the sRGB bytes of texel `(x, y)`.
type TexelFn = dyn Fn(u32, u32) -> [u8; 3];

/// Nearest filtering, REPEAT wrapping, no mips (a glTF sampler).
fn nearest() -> Value {
    json!({"magFilter": 9728, "minFilter": 9728, "wrapS": 10497, "wrapT": 10497})
}

/// The quad of [`textured_quad_albedo_is_the_srgb_decoded_texture`] as
/// `dir/quad.gltf`, with `material` and one `side` x `side` PNG per entry
/// of `images` (`(file, texel function)`), each sampled with `sampler`;
/// `more` vertex attributes as in [`gltf_doc_with`].
#[allow(clippy::too_many_arguments)]
fn write_material_quad(
    dir: &Path,
    side: u32,
    sampler: Value,
    images: &[(&str, &TexelFn)],
    material: Value,
    more: &[(&str, &str, Vec<f32>)],
    extensions: &[&str],
) -> PathBuf {
    for (file, f) in images {
        std::fs::write(dir.join(file), srgb_png(side, side, f)).unwrap();
    }
    let positions = [
        [-1.0, -1.0, 0.0],
        [1.0, -1.0, 0.0],
        [1.0, 1.0, 0.0],
        [-1.0, 1.0, 0.0],
    ];
    let uvs = [[0.0, 1.0], [1.0, 1.0], [1.0, 0.0], [0.0, 0.0]];
    let imgs: Vec<Value> = images.iter().map(|(f, _)| json!({"uri": f})).collect();
    let textures: Vec<Value> = (0..images.len())
        .map(|i| json!({"source": i, "sampler": 0}))
        .collect();
    let doc = gltf_doc_with(
        &positions,
        Some(&uvs),
        &[0, 1, 2, 0, 2, 3],
        more,
        json!({
            "extensionsUsed": extensions,
            "images": imgs,
            "samplers": [sampler],
            "textures": textures,
            "materials": [material],
        }),
    );
    let path = dir.join("quad.gltf");
    std::fs::write(&path, doc.to_string()).unwrap();
    path
}

/// [`write_material_quad`], filling a 64x64 orthographic view (pixel
/// `(x, y)` sees UV `((x + 0.5)/64, (y + 0.5)/64)`), imported and rendered
/// unlit with its G-buffer read back.
#[allow(clippy::too_many_arguments)]
fn material_quad(
    name: &str,
    side: u32,
    sampler: Value,
    images: &[(&str, &TexelFn)],
    material: Value,
    more: &[(&str, &str, Vec<f32>)],
    extensions: &[&str],
) -> (Scene, closedlight::render::Frame) {
    let dir = temp_dir(name);
    write_material_quad(&dir, side, sampler, images, material, more, extensions);
    let toml = r#"
[camera]
kind = "orthographic"
position = [0.0, 0.0, 3.0]
target = [0.0, 0.0, 0.0]
height = 2.0
[[object]]
shape = "mesh"
path = "quad.gltf"
"#;
    std::fs::write(dir.join("scene.toml"), toml).unwrap();
    let scene = Scene::load(&dir.join("scene.toml")).unwrap();
    let frame = render(&scene, None, None, None, (64, 64));
    std::fs::remove_dir_all(dir).unwrap();
    (scene, frame)
}

/// Pixel centres of the 64x64 quad with their UV, skipping those within
/// `margin` texels of a texel edge after `rows` (a 2x3 UV transform; the
/// texture is 4x4) and returning the texel they sample (REPEAT).
fn sampled_texels(rows: [[f64; 3]; 2], margin: f64) -> Vec<(usize, (u32, u32))> {
    let mut out = Vec::new();
    for y in 0..64u32 {
        for x in 0..64u32 {
            let uv = [(x as f64 + 0.5) / 64.0, (y as f64 + 0.5) / 64.0];
            let t = closedlight::scene::uv_transform(rows, uv).map(|c| c * 4.0);
            if t.iter().any(|c| (c - c.round()).abs() < margin) {
                continue;
            }
            let w = |c: f64| c.floor().rem_euclid(4.0) as u32;
            out.push(((y * 64 + x) as usize, (w(t[0]), w(t[1]))));
        }
    }
    out
}

const IDENTITY_UV: [[f64; 3]; 2] = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0]];

#[test]
fn texture_transform_moves_the_base_colour_lookup() {
    // KHR_texture_transform on the base colour texture: at each pixel the
    // albedo must be the texel at T R S uv (the Rust twin uv_transform,
    // checked on its own below against the extension's example). Pixels
    // within 0.05 texels of a texel edge are skipped (f32 UVs, nearest
    // filter); tolerance 2e-3 as for the untransformed test (llvmpipe's
    // sRGB decode).
    let texel = |x: u32, y: u32| [(x * 80) as u8, (y * 70 + 10) as u8, ((x + y) * 30) as u8];
    let t = closedlight::scene::UvTransform {
        offset: [0.25, -0.5],
        rotation: 0.3,
        scale: [2.0, 1.5],
    };
    // The extension's matrix T R S with R = [cos sin; -sin cos], by hand
    // at one point: uv (0.5, 0.25) -> scale (1.0, 0.375) -> rotate.
    let (s, c) = 0.3f64.sin_cos();
    let want = [c * 1.0 + s * 0.375 + 0.25, -s * 1.0 + c * 0.375 - 0.5];
    let got = closedlight::scene::uv_transform(t.rows(), [0.5, 0.25]);
    assert!((got[0] - want[0]).abs() < 1e-15 && (got[1] - want[1]).abs() < 1e-15);
    let material = json!({"pbrMetallicRoughness": {"baseColorTexture": {"index": 0, "extensions": {"KHR_texture_transform": {"offset": t.offset, "rotation": t.rotation, "scale": t.scale}}}, "metallicFactor": 0.0}});
    let (scene, frame) = material_quad(
        "transform",
        4,
        nearest(),
        &[("base.png", &texel)],
        material,
        &[],
        &["KHR_texture_transform"],
    );
    let tex = scene.objects[0]
        .material
        .base_color_texture
        .clone()
        .unwrap();
    // Read as f32 from the JSON.
    assert!((tex.transform.rotation - t.rotation).abs() < 1e-7);
    assert_eq!(
        (tex.transform.offset, tex.transform.scale),
        (t.offset, t.scale)
    );
    let pixels = sampled_texels(t.rows(), 0.05);
    assert!(pixels.len() > 3000, "{}", pixels.len());
    let mut seen = std::collections::HashSet::new();
    for (i, (tx, ty)) in pixels {
        seen.insert((tx, ty));
        let lin = tex.linear_texel(tx, ty);
        let got = frame.albedo[i];
        for c in 0..3 {
            assert!(
                (got[c] as f64 - lin[c]).abs() < 2e-3,
                "pixel {i} texel ({tx},{ty}) channel {c}: {} vs {}",
                got[c],
                lin[c]
            );
        }
    }
    // The rotated, scaled lookup reaches every texel (it wraps).
    assert_eq!(seen.len(), 16);
}

#[test]
fn minified_textures_keep_their_footprint_along_the_triangle_edge() {
    // A 256x256 texture, red on its left half and blue on its right,
    // trilinear, tiled twice across the 64-pixel quad by a texture
    // transform (scale (2, 1)): 8 texels a pixel across, 4 down, so the
    // footprint is 4-16 texels and every pixel more than 4 pixels from a
    // colour boundary (u' = 0.5, 1, 1.5, 2) sees one pure colour. The
    // quad's two triangles meet on its diagonal, where a 2x2 quad of
    // fragments has helper lanes: a footprint taken from anything but the
    // interpolated UV's derivatives samples the coarsest level there (the
    // average, purple). Tolerance 2e-2 on each channel of the decoded
    // colour (llvmpipe's sRGB decode, 8-bit mips).
    let halves = |x: u32, _y: u32| {
        if x < 128 {
            [200, 30, 30]
        } else {
            [30, 30, 200]
        }
    };
    let trilinear = json!({"magFilter": 9729, "minFilter": 9987, "wrapS": 10497, "wrapT": 10497});
    let material = json!({"pbrMetallicRoughness": {"baseColorTexture": {"index": 0, "extensions": {"KHR_texture_transform": {"scale": [2.0, 1.0]}}}, "metallicFactor": 0.0}});
    let (scene, frame) = material_quad(
        "footprint",
        256,
        trilinear,
        &[("halves.png", &halves)],
        material,
        &[],
        &["KHR_texture_transform"],
    );
    let tex = scene.objects[0]
        .material
        .base_color_texture
        .clone()
        .unwrap();
    assert_eq!(tex.levels.len(), 9, "a full mip chain");
    let (red, blue) = (tex.linear_texel(0, 0), tex.linear_texel(255, 0));
    // The twin's linear part is the transform's difference quotient.
    let rows = tex.transform.rows();
    let (a, b) = ([0.3, 0.7], [0.1, 0.2]);
    let (ta, tb) = (
        closedlight::scene::uv_transform(rows, a),
        closedlight::scene::uv_transform(rows, b),
    );
    let l = closedlight::scene::uv_linear(rows, [a[0] - b[0], a[1] - b[1]]);
    assert!((ta[0] - tb[0] - l[0]).abs() < 1e-15 && (ta[1] - tb[1] - l[1]).abs() < 1e-15);
    let mut checked = 0;
    for y in 0..64u32 {
        for x in 0..64u32 {
            // u' = 2 (x + 0.5)/64: boundaries every 16 pixels.
            let u = 2.0 * (x as f64 + 0.5) / 64.0;
            let to_edge = ((u * 2.0).round() - u * 2.0).abs() * 16.0;
            if to_edge < 4.0 {
                continue;
            }
            let want = if u.fract() < 0.5 { red } else { blue };
            let got = frame.albedo[(y * 64 + x) as usize];
            for c in 0..3 {
                assert!(
                    (got[c] as f64 - want[c]).abs() < 2e-2,
                    "pixel ({x},{y}) channel {c}: {} vs {}",
                    got[c],
                    want[c]
                );
            }
            checked += 1;
        }
    }
    assert!(checked > 1500, "{checked}");
}

#[test]
fn metallic_roughness_texture_sets_specular_and_shininess_per_pixel() {
    // metallic = factor * blue, roughness = factor * green, mapped per
    // pixel by material_from_pbr (the twin of the shader's function) with
    // the base colour factor times its texture. Tolerances: the specular
    // channel is R16G16B16A16_SFLOAT (half: relative 4.9e-4) of values
    // made from an sRGB decode good to 2e-3 (base colour), so 3e-3
    // absolute for colours; shininess is rounded to an integer in f32
    // against f64 and stored in half, so within 1 or 1e-3 relative.
    let mr = |x: u32, y: u32| [0, (40 + 50 * x) as u8, (60 * y) as u8];
    let base = |x: u32, y: u32| [(200 - 30 * y) as u8, (60 + 40 * x) as u8, 120];
    let factor = [0.9, 0.8, 1.0];
    let material = json!({"pbrMetallicRoughness": {
        "baseColorFactor": [factor[0], factor[1], factor[2], 1.0],
        "baseColorTexture": {"index": 0},
        "metallicRoughnessTexture": {"index": 1},
        "metallicFactor": 1.0, "roughnessFactor": 0.9}});
    let (scene, frame) = material_quad(
        "metalrough",
        4,
        nearest(),
        &[("base.png", &base), ("mr.png", &mr)],
        material,
        &[],
        &[],
    );
    let m = &scene.objects[0].material;
    let pbr = m.pbr.clone().expect("metallic-roughness read per pixel");
    let mr_tex = pbr.metallic_roughness_texture.clone().unwrap();
    assert!(!mr_tex.srgb, "metallic-roughness is linear data");
    let base_tex = m.base_color_texture.clone().unwrap();
    let mut shininess_seen = Vec::new();
    for (i, (tx, ty)) in sampled_texels(IDENTITY_UV, 0.05) {
        let t = mr_tex.linear_texel(tx, ty);
        let b = base_tex.linear_texel(tx, ty);
        let want = closedlight::scene::material_from_pbr(
            [factor[0] * b[0], factor[1] * b[1], factor[2] * b[2]],
            pbr.metallic * t[2],
            pbr.roughness * t[1],
        );
        let (ga, gs) = (frame.albedo[i], frame.specular[i]);
        for c in 0..3 {
            assert!(
                (ga[c] as f64 - want.albedo[c]).abs() < 3e-3
                    && (gs[c] as f64 - want.specular[c]).abs() < 3e-3,
                "texel ({tx},{ty}) channel {c}: albedo {} vs {}, specular {} vs {}",
                ga[c],
                want.albedo[c],
                gs[c],
                want.specular[c]
            );
        }
        let ds = (gs[3] as f64 - want.shininess).abs();
        assert!(
            ds <= 1.0 || ds <= 1e-3 * want.shininess,
            "texel ({tx},{ty}): shininess {} vs {}",
            gs[3],
            want.shininess
        );
        shininess_seen.push(want.shininess as i64);
    }
    shininess_seen.sort();
    shininess_seen.dedup();
    assert!(shininess_seen.len() >= 4, "{shininess_seen:?}");
}

#[test]
fn occlusion_texture_with_its_transform_is_the_g_buffer_occlusion() {
    // ao = 1 + strength (red - 1), read through KHR_texture_transform on
    // the occlusion texture (whose JSON the importer reads itself); in
    // the albedo AOV's w (R16G16B16A16_UNORM: 1.5e-5), tolerance 1e-4.
    let occ = |x: u32, y: u32| [(30 + 60 * x) as u8, (50 * y) as u8, 0];
    let t = closedlight::scene::UvTransform {
        offset: [0.5, 0.0],
        rotation: 0.0,
        scale: [-1.0, 1.0],
    };
    let strength = 0.75;
    let material = json!({"occlusionTexture": {"index": 0, "strength": strength,
        "extensions": {"KHR_texture_transform": {"offset": t.offset, "scale": t.scale}}},
        "pbrMetallicRoughness": {"metallicFactor": 0.0}});
    let (scene, frame) = material_quad(
        "occlusion",
        4,
        nearest(),
        &[("occ.png", &occ)],
        material,
        &[],
        &["KHR_texture_transform"],
    );
    let o = scene.objects[0].material.occlusion_texture.clone().unwrap();
    assert_eq!((o.strength, o.texture.transform), (strength, t));
    for (i, (tx, ty)) in sampled_texels(t.rows(), 0.05) {
        let want = 1.0 + strength * (o.texture.linear_texel(tx, ty)[0] - 1.0);
        let got = frame.albedo[i][3] as f64;
        assert!(
            (got - want).abs() < 1e-4,
            "texel ({tx},{ty}): {got} vs {want}"
        );
    }
}

#[test]
fn emissive_texture_and_strength_are_the_g_buffer_emission() {
    // emission = emissiveFactor * emissiveStrength * sRGB texel; in the
    // emission AOV (half floats: relative 4.9e-4) from an sRGB decode good
    // to 2e-3 times the factor of up to 4.5, so 1e-2 absolute. Unlit
    // (no light, no environment) the pixel's radiance is the emission.
    let em = |x: u32, y: u32| [(60 * x) as u8, (255 - 60 * y) as u8, 128];
    let factor = [0.9, 0.8, 0.7];
    let strength = 5.0;
    let material = json!({"emissiveTexture": {"index": 0}, "emissiveFactor": factor,
        "extensions": {"KHR_materials_emissive_strength": {"emissiveStrength": strength}},
        "pbrMetallicRoughness": {"metallicFactor": 0.0}});
    let (scene, frame) = material_quad(
        "emissive",
        4,
        nearest(),
        &[("em.png", &em)],
        material,
        &[],
        &["KHR_materials_emissive_strength"],
    );
    let m = &scene.objects[0].material;
    for c in 0..3 {
        // emissiveFactor is read as f32.
        assert!((m.emissive[c] - factor[c] * strength).abs() < 1e-6);
    }
    assert!(frame.variant.emissive);
    let tex = m.emissive_texture.clone().unwrap();
    for (i, (tx, ty)) in sampled_texels(IDENTITY_UV, 0.05) {
        let lin = tex.linear_texel(tx, ty);
        for c in 0..3 {
            let want = m.emissive[c] * lin[c];
            let (got, lit) = (frame.emission[i][c] as f64, frame.beauty[i][c] as f64);
            assert!(
                (got - want).abs() < 1e-2 && (lit - want).abs() < 1e-2,
                "texel ({tx},{ty}) channel {c}: emission {got}, radiance {lit}, want {want}"
            );
        }
    }
}

/// The normal map test's texels: a different tilt per texel.
fn normal_texel(x: u32, y: u32) -> [u8; 3] {
    [(70 + 40 * x) as u8, (200 - 35 * y) as u8, 230]
}

/// Checks the G-buffer normal against perturb_normal at every texel.
fn check_normal_map(scene: &Scene, frame: &closedlight::render::Frame, scale: f64) {
    let m = &scene.objects[0].material;
    let nt = m.normal_texture.clone().expect("normal map imported");
    assert!(!nt.texture.srgb, "normal maps are linear data");
    assert!((nt.scale - scale).abs() < 1e-7, "{}", nt.scale);
    let mesh = &scene.objects[0].mesh;
    let t = mesh.tangents[0];
    assert!(mesh.tangents.iter().all(|x| *x == t), "{:?}", mesh.tangents);
    let n = glam::DVec3::new(0.0, 0.0, 1.0);
    let tv = glam::DVec3::new(t[0] as f64, t[1] as f64, t[2] as f64);
    for (i, (tx, ty)) in sampled_texels(IDENTITY_UV, 0.05) {
        let want = closedlight::scene::perturb_normal(
            n,
            tv,
            t[3] as f64,
            nt.texture.linear_texel(tx, ty),
            scale,
        );
        let g = frame.normal[i];
        let got = glam::DVec3::new(g[0] as f64, g[1] as f64, g[2] as f64);
        assert!(
            (got - want).length() < 2e-3,
            "texel ({tx},{ty}): {got} vs {want}"
        );
    }
}

#[test]
fn normal_map_with_file_tangents_perturbs_the_g_buffer_normal() {
    // The file's TANGENT (here +x, handedness +1): n' = normalize(m.x t +
    // m.y b + m.z n), b = w (n x t), m = (2 texel - 1)(scale, scale, 1)
    // (perturb_normal, the twin of the shader's function; checked by hand
    // below). Tolerance 2e-3: the octahedral R16G16_SNORM normal is good
    // to ~1e-4, the UNORM8 texel decode is exact.
    let n = closedlight::scene::perturb_normal(
        glam::DVec3::Z,
        glam::DVec3::X,
        1.0,
        [1.0, 0.5, 0.5],
        1.0,
    );
    // m = (1, 0, 0): the normal turns fully into the tangent.
    assert!((n - glam::DVec3::X).length() < 1e-12);
    let scale = 0.8;
    let tangents: Vec<f32> = [1.0f32, 0.0, 0.0, 1.0].repeat(4);
    let normals: Vec<f32> = [0.0f32, 0.0, 1.0].repeat(4);
    let (scene, frame) = material_quad(
        "normalmap",
        4,
        nearest(),
        &[("n.png", &normal_texel)],
        json!({"normalTexture": {"index": 0, "scale": scale}, "pbrMetallicRoughness": {"metallicFactor": 0.0}}),
        &[("NORMAL", "VEC3", normals), ("TANGENT", "VEC4", tangents)],
        &[],
    );
    assert_eq!(scene.objects[0].mesh.tangents[0], [1.0, 0.0, 0.0, 1.0]);
    check_normal_map(&scene, &frame, scale);
}

#[test]
fn normal_map_without_tangents_uses_mikktspace() {
    // No TANGENT: MikkTSpace's tangent follows +u (world +x here) and its
    // bitangent w (n x t) follows +v, which runs down the image (world -y),
    // so w = -1; then the G-buffer normal is checked as with file tangents.
    let (scene, frame) = material_quad(
        "mikktspace",
        4,
        nearest(),
        &[("n.png", &normal_texel)],
        json!({"normalTexture": {"index": 0}, "pbrMetallicRoughness": {"metallicFactor": 0.0}}),
        &[],
        &[],
    );
    let t = scene.objects[0].mesh.tangents[0];
    assert!(
        (t[0] - 1.0).abs() < 1e-6 && t[1].abs() < 1e-6 && t[2].abs() < 1e-6 && t[3] == -1.0,
        "{t:?}"
    );
    check_normal_map(&scene, &frame, 1.0);
}

#[test]
fn a_fully_textured_quad_renders_like_the_oracle_under_light_and_environment() {
    // Every slot at once (base colour, metallic-roughness, normal,
    // occlusion, emission), framed as a model with its default light and
    // an environment: the radiance must match the oracle evaluated on the
    // read-back G-buffer (occlusion on environment light only, emission
    // added), with the limits of bundled_model_renders_like_the_oracle;
    // and the quad must be lit beyond its emission.
    let dir = temp_dir("fullquad");
    let base = |x: u32, y: u32| [(120 + 40 * x) as u8, (90 + 30 * y) as u8, 200];
    let mr = |x: u32, y: u32| [(40 + 60 * y) as u8, (80 + 40 * x) as u8, (60 * y) as u8];
    let em = |x: u32, y: u32| [(20 * x) as u8, 0, (20 * y) as u8];
    let path = write_material_quad(
        &dir,
        4,
        nearest(),
        &[
            ("b.png", &base),
            ("mr.png", &mr),
            ("n.png", &normal_texel),
            ("e.png", &em),
        ],
        json!({
            "pbrMetallicRoughness": {"baseColorTexture": {"index": 0}, "metallicRoughnessTexture": {"index": 1}},
            "normalTexture": {"index": 2},
            "occlusionTexture": {"index": 1, "strength": 0.5},
            "emissiveTexture": {"index": 3}, "emissiveFactor": [1.0, 1.0, 1.0]
        }),
        &[],
        &[],
    );
    let (scene, frame) = model_matches_the_oracle(&path);
    assert!(frame.variant.emissive && frame.variant.specular);
    // Lit: on the quad (covered pixels with emission), reflected light
    // averages well above zero.
    let quad: Vec<usize> = (0..frame.emission.len())
        .filter(|&i| frame.position[i][3] == 1.0 && frame.albedo[i][0] > 0.05)
        .filter(|&i| frame.emission[i][0] + frame.emission[i][2] > 0.0)
        .collect();
    assert!(quad.len() > 100, "{}", quad.len());
    let reflected: f64 = quad
        .iter()
        .map(|&i| (frame.beauty[i][1] - frame.emission[i][1]) as f64)
        .sum::<f64>()
        / quad.len() as f64;
    assert!(reflected > 0.02, "mean reflected green {reflected}");
    gbuffer_twin_matches(&scene, &frame);
    std::fs::remove_dir_all(dir).unwrap();
}

/// The footprint reference's geometry (docs/math.md section 10.2): at each
/// pixel centre, the ray through the scene's triangles
/// (`SceneSurfaces::trace`, perspective `Camera::image_ray`) finds the
/// G-buffer's surface: position within 1e-4 of the camera distance (the
/// lighting pass rebuilds it from f32 depth), shading and geometric normal
/// within 2e-3 (16-bit octahedral, f32 tangent frame), albedo, specular,
/// occlusion and emission within 2e-3 (16-bit targets; the GPU's sRGB
/// decode), shininess within 1 (its rounding of an f32 roughness). Pixels
/// within 1% of a texel edge of the 4x4 nearest-sampled textures are left
/// out (f32 and f64 UVs may fall either side), and at most 2% of the
/// covered pixels may disagree on coverage (the rasterizer's edge rule).
fn gbuffer_twin_matches(scene: &Scene, frame: &closedlight::render::Frame) {
    use closedlight::reference::surface::{SceneSurfaces, Surface};
    let surfaces = SceneSurfaces::new(scene).unwrap();
    let (w, h) = (frame.width, frame.height);
    let dist = (scene.camera.position - scene.camera.target).length();
    let (mut compared, mut coverage_differs, mut covered) = (0, 0, 0);
    for i in 0..(w * h) as usize {
        let at = [(i as u32 % w) as f64 + 0.5, (i as u32 / w) as f64 + 0.5];
        let (o, d) = scene.camera.image_ray((w, h), at);
        let hit = surfaces.trace(o, d);
        let gpu = frame.position[i][3] == 1.0;
        covered += gpu as usize;
        let Some(hit) = hit.filter(|_| gpu) else {
            coverage_differs += (hit.is_some() != gpu) as usize;
            continue;
        };
        let edge = hit.uv.iter().any(|u| {
            let f = (u * 4.0).rem_euclid(1.0);
            !(0.01..=0.99).contains(&f)
        });
        if edge {
            continue;
        }
        let (a, b): (Surface, Surface) = (hit.surface, Surface::of_frame(frame, i));
        let close3 =
            |x: [f64; 3], y: [f64; 3], tol: f64| (0..3).all(|c| (x[c] - y[c]).abs() <= tol);
        assert!(
            (a.p - b.p).length() < 1e-4 * dist,
            "pixel {i}: {:?} vs {:?}",
            a.p,
            b.p
        );
        assert!(
            (a.n - b.n).length() < 2e-3,
            "pixel {i}: n {:?} vs {:?}",
            a.n,
            b.n
        );
        assert!(
            (a.ng - b.ng).length() < 2e-3,
            "pixel {i}: ng {:?} vs {:?}",
            a.ng,
            b.ng
        );
        assert!(
            close3(a.albedo, b.albedo, 2e-3),
            "pixel {i}: {:?} vs {:?}",
            a.albedo,
            b.albedo
        );
        assert!(
            close3(a.specular, b.specular, 2e-3),
            "pixel {i}: {:?} vs {:?}",
            a.specular,
            b.specular
        );
        assert!(
            close3(a.emission, b.emission, 2e-3),
            "pixel {i}: {:?} vs {:?}",
            a.emission,
            b.emission
        );
        assert!((a.occlusion - b.occlusion).abs() < 2e-3, "pixel {i}: ao");
        assert!(
            (a.shininess - b.shininess).abs() <= 1.0,
            "pixel {i}: {} vs {}",
            a.shininess,
            b.shininess
        );
        compared += 1;
    }
    assert!(compared >= 1000, "{compared} pixels compared");
    assert!(
        coverage_differs * 50 <= covered,
        "{coverage_differs} of {covered}"
    );
}
