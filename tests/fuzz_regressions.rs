//! Inputs that crashed the loaders under fuzzing (tests/fuzz-regressions/):
//! every loader must now return an error, without panicking or allocating
//! gigabytes.

use closedlight::env::load::decode_hdr_image;
use closedlight::scene::Scene;
use closedlight::scene::gltf_import::import_bytes;
use glam::DMat4;
use std::path::Path;

#[test]
fn fuzz_findings_are_clean_errors() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fuzz-regressions");
    let mut seen = 0;
    for entry in std::fs::read_dir(&dir).unwrap() {
        let path = entry.unwrap().path();
        if path.file_name().is_some_and(|n| n == "README") {
            continue;
        }
        seen += 1;
        let bytes = std::fs::read(&path).unwrap();
        let nowhere = Path::new("/nonexistent-closedlight-regression");
        assert!(
            import_bytes(&bytes, &nowhere.join("m.glb"), DMat4::IDENTITY, None).is_err(),
            "{}",
            path.display()
        );
        assert!(
            import_bytes(&bytes, &nowhere.join("m.gltf"), DMat4::IDENTITY, None).is_err(),
            "{}",
            path.display()
        );
        if let Ok(text) = std::str::from_utf8(&bytes) {
            assert!(Scene::parse(text, &nowhere.join("s.toml")).is_err());
        }
        assert!(
            decode_hdr_image(&path, &bytes).is_err(),
            "{}",
            path.display()
        );
    }
    assert_eq!(seen, 2);
}
