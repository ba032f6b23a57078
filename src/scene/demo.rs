//! The bundled assets and the built-in demo scene (what `render` and `view`
//! show without a scene file, and what the reports render).

use super::{Scene, SceneError};
use std::path::{Path, PathBuf};

/// The bundled maps, found next to the working directory or the crate.
pub fn bundled_maps() -> Vec<PathBuf> {
    ["studio.exr", "forest.exr"]
        .iter()
        .map(|name| bundled(&format!("assets/env/{name}")))
        .collect()
}

/// The built-in demo: a glossy sphere on a floor, one area light, the
/// bundled studio map (relative to the crate's assets).
pub fn toml() -> String {
    let studio = bundled_maps()[0].display().to_string().replace('\\', "/");
    format!(
        r#"[camera]
kind = "perspective"
position = [0.0, 1.2, 4.5]
target = [0.0, 0.1, 0.0]
fov_y_degrees = 40.0

[environment]
path = "{studio}"
intensity = 1.0
cube_size = 64

[[object]]
shape = "sphere"
center = [0.0, 0.0, 0.0]
radius = 1.0
albedo = [0.75, 0.35, 0.25]
specular = [0.25, 0.25, 0.25]
shininess = 40.0

[[object]]
shape = "plane"
point = [0.0, -1.0, 0.0]
normal = [0.0, 1.0, 0.0]
size = 12.0
albedo = [0.6, 0.6, 0.6]

[[area_light]]
corner = [-0.75, 2.5, -0.5]
edge1 = [1.5, 0.0, 0.0]
edge2 = [0.0, 0.0, 1.0]
radiance = [12.0, 11.0, 10.0]
"#
    )
}

/// The demo scene (its environment path points at the bundled studio map).
pub fn scene() -> Result<Scene, SceneError> {
    Scene::parse(&toml(), Path::new("demo.toml"))
}

/// The bundled glTF model (`assets/models/suzanne.glb`), found like the maps.
pub fn bundled_model() -> PathBuf {
    bundled("assets/models/suzanne.glb")
}

/// The bundled bunny (`assets/models/bunny.glb`, 5648 triangles: a model
/// that shadows itself, for the shadow tests and the report).
pub fn bundled_bunny() -> PathBuf {
    bundled("assets/models/bunny.glb")
}

/// `rel` under the working directory if there, else under the crate's.
fn bundled(rel: &str) -> PathBuf {
    let local = Path::new(rel);
    if local.exists() {
        local.to_path_buf()
    } else {
        Path::new(env!("CARGO_MANIFEST_DIR")).join(rel)
    }
}
