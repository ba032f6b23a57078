//! Every loader of untrusted input on the same bytes: glTF JSON, GLB, the
//! scene TOML, and the HDR image decoder (EXR / Radiance / PNG). Any panic
//! or abort is a finding; errors are the expected outcome.
#![no_main]

use closedlight::scene::Scene;
use closedlight::scene::gltf_import::import_bytes;
use glam::DMat4;
use libfuzzer_sys::fuzz_target;
use std::path::Path;

fuzz_target!(|data: &[u8]| {
    // Paths inside a directory that does not exist: external buffers and
    // images fail to load instead of reading the machine's files.
    let _ = import_bytes(data, Path::new("/nonexistent-closedlight-fuzz/model.glb"), DMat4::IDENTITY, None);
    let _ = import_bytes(data, Path::new("/nonexistent-closedlight-fuzz/model.gltf"), DMat4::IDENTITY, None);
    if let Ok(text) = std::str::from_utf8(data) {
        let _ = Scene::parse(text, Path::new("/nonexistent-closedlight-fuzz/scene.toml"));
    }
    let _ = closedlight::env::load::decode_hdr_image(Path::new("fuzz-input"), data);
});
