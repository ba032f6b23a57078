//! `closedlight report gpu-error --quick` end to end on lavapipe, with the
//! validation layer on: every file is written and decodes, every GPU
//! method of the registry has a row with finite figures against the f64
//! exact method of its quantity, the exact methods
//! stay within the GPU tolerance `tests/gpu_render.rs` states for them, the
//! paper's one-coefficient DCT model is visibly wrong on a real map, and
//! every Pareto front is non-empty and monotone and dominates the rest.

mod map_cache;

use serde_json::Value;
use std::path::Path;
use std::process::Command;

fn run_quick(dir: &Path) -> String {
    // The maps' precomputed data are shared with the other tests' runs
    // (tests/map_cache; or the cache set for this run); a cold cache adds
    // ~15 s of precompute.
    let cache = std::env::var_os("CLOSEDLIGHT_CACHE_DIR")
        .map(std::path::PathBuf::from)
        .unwrap_or_else(map_cache::dir);
    let out = Command::new(env!("CARGO_BIN_EXE_closedlight"))
        .args(["report", "gpu-error", "--quick", "--validation", "--out"])
        .arg(dir)
        .env("CLOSEDLIGHT_CACHE_DIR", cache)
        .output()
        .expect("closedlight runs");
    let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
    assert!(out.status.success(), "report gpu-error failed: {stderr}");
    String::from_utf8_lossy(&out.stdout).into_owned()
}

fn num(v: &Value, key: &str) -> f64 {
    v[key]
        .as_f64()
        .unwrap_or_else(|| panic!("{key} is not a number in {v}"))
}

#[test]
fn quick_report_is_complete_finite_and_honest() {
    let dir = std::env::temp_dir().join(format!("closedlight-gpu-error-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let stdout = run_quick(&dir);
    assert!(stdout.contains("report.md"), "{stdout}");

    // Files written and decodable.
    let report = std::fs::read_to_string(dir.join("report.md")).unwrap();
    for heading in [
        "## Pareto fronts",
        "## The fastest method at each error level",
        "### Fig. 4",
        "### Table II",
        "### Fig. 5",
        "### The paper's claims and ours",
        "llvmpipe",
    ] {
        assert!(report.contains(heading), "report.md lacks {heading:?}");
    }
    let svg = std::fs::read_to_string(dir.join("pareto.svg")).unwrap();
    assert!(svg.contains("<svg") && svg.contains("Pareto front"));
    let png = image::open(dir.join("pareto.png")).unwrap();
    assert!(png.width() >= 800 && png.height() >= 500);
    let results: Vec<Value> =
        serde_json::from_str(&std::fs::read_to_string(dir.join("results.json")).unwrap()).unwrap();
    let pareto: Vec<Value> =
        serde_json::from_str(&std::fs::read_to_string(dir.join("pareto.json")).unwrap()).unwrap();
    let paper: Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("paper.json")).unwrap()).unwrap();

    // Every GPU method of the registry (and the point baseline) has a row.
    for e in closedlight::methods::AREA_METHODS
        .iter()
        .chain(closedlight::methods::ENV_METHODS)
        .chain(closedlight::methods::ENV_PHONG_METHODS)
        .chain(closedlight::methods::TEXTURED_METHODS)
        .filter(|e| e.gpu.is_some() && (e.cpu || e.name == "point"))
    {
        assert!(
            results.iter().any(|r| r["method_family"] == e.name),
            "no row for {}",
            e.name
        );
    }
    // Every field finite, every error image decodable at the frame's size.
    for r in &results {
        for key in [
            "gpu_ms",
            "gpu_ms_min",
            "gpu_ms_max",
            "trivial_ms",
            "point_ms",
            "ratio_to_point",
            "ratio_to_trivial",
            "rel_rms",
            "rel_p99",
            "rel_max",
            "psnr_db",
        ] {
            let v = num(r, key);
            assert!(v.is_finite(), "{key} = {v} in {r}");
        }
        assert!(
            num(r, "gpu_ms_min") <= num(r, "gpu_ms") && num(r, "gpu_ms") <= num(r, "gpu_ms_max")
        );
        assert!(
            ["area", "env", "glossy", "shadow", "textured"].contains(&r["kind"].as_str().unwrap())
        );
        // The reference is the f64 exact method of the same quantity; for
        // the exact methods themselves that measures the shader's f32
        // arithmetic against its f64 twin, never a method against itself.
        let reference = r["reference"].as_str().unwrap();
        assert!(
            [
                "lambert-exact",
                "phong-exact",
                "env-reference",
                "env-phong-reference",
                "exact-shadowed",
                "lambert-textured-reference",
                "phong-textured-reference"
            ]
            .contains(&reference),
            "{r}"
        );
        // Textured rows: against the texel sum of their quantity.
        if r["kind"] == "textured" {
            let want = if r["method"].as_str().unwrap().starts_with("phong-") {
                "phong-textured-reference"
            } else {
                "lambert-textured-reference"
            };
            assert_eq!(reference, want, "{r}");
        }
        // Shadow rows: the same shading with the exact shadowed visibility.
        assert_eq!(r["kind"] == "shadow", reference == "exact-shadowed", "{r}");
        assert_eq!(
            r["kind"] == "glossy",
            reference == "env-phong-reference",
            "{r}"
        );
        let phong = r["method"].as_str().unwrap().starts_with("phong-");
        if r["kind"] == "area" {
            assert_eq!(reference == "phong-exact", phong, "{r}");
        }
        assert_eq!(r["timed_image_identical"], true, "{r}");
        let img = image::open(dir.join(r["error_image"].as_str().unwrap())).unwrap();
        assert!(img.width() >= num(r, "width") as u32 && img.height() > num(r, "height") as u32);
        if r["kind"] == "env" || r["kind"] == "glossy" {
            assert!(num(r, "rel_rms_source").is_finite(), "{r}");
        }
        if r["kind"] == "glossy" {
            // The glossy scenes render at a quarter of the report's size
            // each way; the sphere's silhouette has pixels.
            assert_eq!(num(r, "width"), 16.0, "{r}");
            assert!(num(r, "rel_rms_silhouette").is_finite(), "{r}");
            assert!(num(r, "silhouette_pixels") >= 4.0, "{r}");
        }
    }

    // The shadowed panel (quick: the sphere over a floor under its light
    // and under the studio map; off, pcss, rt:4): under the light, PCSS
    // and rt:4 are nearer the exact shadowed reference than no shadows,
    // rt:4 nearer than PCSS (measured at 256x256 / 2: 15, 4.2 and 0.17).
    let rms = |scene: &str, method: &str| {
        let r = results
            .iter()
            .find(|r| r["scene"] == scene && r["method"] == method)
            .unwrap_or_else(|| panic!("no {scene} {method} row"));
        num(r, "rel_rms")
    };
    let (off, pcss, rt4) = (
        rms("shadow-sphere-light", "off"),
        rms("shadow-sphere-light", "pcss"),
        rms("shadow-sphere-light", "rt:4"),
    );
    assert!(
        rt4 < pcss && pcss < off,
        "off {off}, pcss {pcss}, rt:4 {rt4}"
    );
    rms("shadow-sphere-studio", "rt:4");

    // The textured panel (quick: the photo and the checker at d^2/A = 1):
    // 4 x 4 blocks are nearer the texel sum than one fetch of the mean
    // (measured at 128x128: 1.6e-2 against 3.9e-1 on the photo).
    let blocks = rms("textured-photo-d2a-1", "lambert-textured-blocks:4");
    let ltc = rms("textured-photo-d2a-1", "lambert-textured-ltc");
    assert!(blocks < 0.5 * ltc, "blocks:4 {blocks}, ltc {ltc}");

    // The exact methods against the f64 reference: within the limits
    // tests/gpu_render.rs states for them on the GPU (worst pixel 2e-3,
    // 99th percentile 5e-4; measured here ~5e-5 and ~2e-5).
    for r in results
        .iter()
        .filter(|r| r["method"] == "lambert-exact" || r["method"] == "phong-exact")
    {
        assert!(
            num(r, "rel_max") <= 2e-3 && num(r, "rel_p99") <= 5e-4,
            "exact method beyond its GPU tolerance: {r}"
        );
    }
    // The paper's one-coefficient-per-face DCT model on a real map: known
    // to be far off (measured ~290% on the sphere); above 10% here.
    let paper_k1 = results
        .iter()
        .find(|r| r["scene"] == "sphere-studio" && r["method"] == "dct-paper-centre:1")
        .expect("the paper's K = 1 row");
    assert!(num(paper_k1, "rel_rms") > 0.1, "{paper_k1}");
    let t2 = paper["table2"]
        .as_array()
        .unwrap()
        .iter()
        .find(|r| r["method"] == "dct-paper-centre:1")
        .expect("Table II has the paper's K = 1 row");
    assert!(num(t2, "rel_exact") > 0.1, "{t2}");
    assert!(!paper["fig4"].as_array().unwrap().is_empty());
    assert!(!paper["verdicts"].as_array().unwrap().is_empty());

    // Pareto fronts: non-empty, time increasing and error strictly
    // decreasing along them, and every other point dominated by one of them.
    assert!(!pareto.is_empty());
    for p in &pareto {
        let points = p["points"].as_array().unwrap();
        let front: Vec<&Value> = points.iter().filter(|q| q["on_front"] == true).collect();
        assert!(!front.is_empty(), "empty front: {p}");
        for w in front.windows(2) {
            assert!(num(w[0], "gpu_ms") <= num(w[1], "gpu_ms"), "{p}");
            assert!(num(w[0], "rel_rms") > num(w[1], "rel_rms"), "{p}");
        }
        for q in points.iter().filter(|q| q["on_front"] == false) {
            assert!(
                front.iter().any(|f| num(f, "gpu_ms") <= num(q, "gpu_ms")
                    && num(f, "rel_rms") <= num(q, "rel_rms")),
                "{q} is not dominated by the front of {}",
                p["title"]
            );
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
}
