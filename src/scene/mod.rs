//! Scene files (TOML) and what they turn into: a camera, objects baked to
//! world-space triangle meshes with a material, rectangle lights and an
//! optional environment. Every value is validated here, before the GPU
//! sees it; errors are one line, naming the file and the problem.

pub mod camera;
pub mod demo;
pub mod gltf_import;
pub mod material;
pub mod mesh;

pub use camera::{Camera, Projection};
pub use material::{
    Material, NormalTexture, OcclusionTexture, Pbr, SamplerDesc, Texture, TextureRef, UvTransform,
    Wrap, material_from_pbr, perturb_normal, uv_linear, uv_transform,
};
pub use mesh::{Mesh, placement_matrix, plane_mesh, sphere_mesh};

use crate::env::DEFAULT_CUBE_SIZE;
use crate::shading::Emitter;
pub use crate::shading::point_light::Punctual;
use glam::{DMat4, DVec3};
use serde::Deserialize;
use std::path::{Path, PathBuf};
use thiserror::Error;

#[derive(Debug, Error)]
pub enum SceneError {
    #[error("{}: {reason}", path.display())]
    Io { path: PathBuf, reason: String },
    #[error("{}:{line}:{column}: {message}", path.display())]
    Syntax {
        path: PathBuf,
        line: usize,
        column: usize,
        message: String,
    },
    #[error("{}: {reason}", path.display())]
    Invalid { path: PathBuf, reason: String },
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct SceneFile {
    camera: CameraFile,
    environment: Option<EnvFile>,
    #[serde(default)]
    object: Vec<ObjectFile>,
    #[serde(default)]
    area_light: Vec<LightFile>,
    #[serde(default)]
    point_light: Vec<PointLightFile>,
    #[serde(default)]
    spot_light: Vec<SpotLightFile>,
    #[serde(default)]
    directional_light: Vec<DirectionalLightFile>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct PointLightFile {
    position: [f64; 3],
    intensity: [f64; 3],
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct SpotLightFile {
    position: [f64; 3],
    direction: [f64; 3],
    intensity: [f64; 3],
    #[serde(default)]
    inner_cone_degrees: f64,
    #[serde(default = "default_outer_cone")]
    outer_cone_degrees: f64,
}

fn default_outer_cone() -> f64 {
    45.0
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct DirectionalLightFile {
    direction: [f64; 3],
    irradiance: [f64; 3],
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct CameraFile {
    kind: String,
    position: [f64; 3],
    target: [f64; 3],
    #[serde(default = "default_up")]
    up: [f64; 3],
    fov_y_degrees: Option<f64>,
    height: Option<f64>,
}

fn default_up() -> [f64; 3] {
    [0.0, 1.0, 0.0]
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct EnvFile {
    path: String,
    #[serde(default = "one")]
    intensity: f64,
    #[serde(default = "default_cube_size")]
    cube_size: usize,
}

fn one() -> f64 {
    1.0
}
fn default_cube_size() -> usize {
    DEFAULT_CUBE_SIZE
}
fn default_albedo() -> [f64; 3] {
    [0.8, 0.8, 0.8]
}

#[derive(Deserialize)]
#[serde(tag = "shape", rename_all = "lowercase", deny_unknown_fields)]
enum ObjectFile {
    Sphere {
        center: [f64; 3],
        radius: f64,
        #[serde(default = "default_albedo")]
        albedo: [f64; 3],
        #[serde(default)]
        specular: [f64; 3],
        #[serde(default)]
        shininess: f64,
    },
    Plane {
        point: [f64; 3],
        normal: [f64; 3],
        size: f64,
        #[serde(default = "default_albedo")]
        albedo: [f64; 3],
        #[serde(default)]
        specular: [f64; 3],
        #[serde(default)]
        shininess: f64,
    },
    Mesh {
        path: String,
        #[serde(default)]
        translation: [f64; 3],
        #[serde(default)]
        rotation_degrees: [f64; 3],
        #[serde(default = "unit_scale")]
        scale: Scale,
        albedo: Option<[f64; 3]>,
        specular: Option<[f64; 3]>,
        shininess: Option<f64>,
    },
}

/// A uniform (`2.0`) or per-axis (`[1, 2, 1]`) scale.
#[derive(Deserialize, Clone, Copy)]
#[serde(untagged)]
enum Scale {
    Uniform(f64),
    Axes([f64; 3]),
}

fn unit_scale() -> Scale {
    Scale::Uniform(1.0)
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct LightFile {
    corner: [f64; 3],
    edge1: [f64; 3],
    edge2: [f64; 3],
    radiance: [f64; 3],
}

#[derive(Clone, Debug)]
pub struct Object {
    pub name: String,
    pub mesh: Mesh,
    pub material: Material,
}

/// A punctual light (point, spot or directional; docs/math.md section 8):
/// intensity per channel (W/sr for point and spot lights, the irradiance
/// for a directional one), a position (unused by directional lights) and
/// the kind's geometry.
#[derive(Clone, Copy, Debug)]
pub struct PunctualLight {
    pub position: DVec3,
    pub intensity: [f64; 3],
    pub kind: Punctual,
}

#[derive(Clone, Debug)]
pub struct EnvironmentRef {
    pub path: PathBuf,
    pub intensity: f64,
    pub cube_size: usize,
}

#[derive(Clone, Debug)]
pub struct Scene {
    pub camera: Camera,
    pub environment: Option<EnvironmentRef>,
    pub objects: Vec<Object>,
    pub lights: Vec<Emitter>,
    /// Isotropic point lights (from glTF `KHR_lights_punctual`).
    pub punctual_lights: Vec<PunctualLight>,
    /// Things the loader ignored or changed, for the user.
    pub warnings: Vec<String>,
}

fn finite3(v: [f64; 3]) -> bool {
    v.iter().all(|x| x.is_finite())
}

impl Scene {
    /// Reads and validates a scene file; relative paths in it are relative to its directory.
    pub fn load(path: &Path) -> Result<Scene, SceneError> {
        let text = std::fs::read_to_string(path).map_err(|e| SceneError::Io {
            path: path.to_path_buf(),
            reason: e.to_string(),
        })?;
        Self::parse(&text, path)
    }

    /// Parses scene text; `path` names it in errors and anchors relative paths.
    pub fn parse(text: &str, path: &Path) -> Result<Scene, SceneError> {
        let file: SceneFile = toml::from_str(text).map_err(|e| {
            let (line, column) = e
                .span()
                .map(|s| {
                    let before = &text[..s.start.min(text.len())];
                    let line = before.matches('\n').count() + 1;
                    let column = before.len() - before.rfind('\n').map_or(0, |i| i + 1) + 1;
                    (line, column)
                })
                .unwrap_or((0, 0));
            SceneError::Syntax {
                path: path.to_path_buf(),
                line,
                column,
                message: e.message().replace('\n', " "),
            }
        })?;
        let invalid = |reason: String| SceneError::Invalid {
            path: path.to_path_buf(),
            reason,
        };
        let base = path.parent().unwrap_or(Path::new("."));
        let c = &file.camera;
        if !(finite3(c.position) && finite3(c.target) && finite3(c.up)) {
            return Err(invalid(
                "camera: position, target and up must be finite".into(),
            ));
        }
        let (position, target, up) = (
            DVec3::from_array(c.position),
            DVec3::from_array(c.target),
            DVec3::from_array(c.up),
        );
        if (target - position).length() == 0.0 || (target - position).cross(up).length() == 0.0 {
            return Err(invalid("camera: target must differ from position and up must not be parallel to the view direction".into()));
        }
        let projection = match c.kind.as_str() {
            "perspective" => {
                let fov = c.fov_y_degrees.unwrap_or(40.0);
                if !(fov > 0.0 && fov < 180.0) {
                    return Err(invalid(format!(
                        "camera: fov_y_degrees must be in (0, 180), got {fov}"
                    )));
                }
                Projection::Perspective { fov_y_degrees: fov }
            }
            "orthographic" => {
                let h = c
                    .height
                    .ok_or_else(|| invalid("camera: orthographic needs height".into()))?;
                if !(h > 0.0 && h.is_finite()) {
                    return Err(invalid(format!("camera: height must be positive, got {h}")));
                }
                Projection::Orthographic { height: h }
            }
            k => {
                return Err(invalid(format!(
                    "camera: kind must be \"perspective\" or \"orthographic\", got \"{k}\""
                )));
            }
        };
        let camera = Camera {
            position,
            target,
            up,
            projection,
        };
        let environment = match &file.environment {
            None => None,
            Some(e) => {
                if !(e.intensity.is_finite() && e.intensity >= 0.0) {
                    return Err(invalid(format!(
                        "environment: intensity must be finite and >= 0, got {}",
                        e.intensity
                    )));
                }
                if e.cube_size == 0 || e.cube_size > crate::env::MAX_CUBE_SIZE {
                    return Err(invalid(format!(
                        "environment: cube_size must be 1..={}",
                        crate::env::MAX_CUBE_SIZE
                    )));
                }
                Some(EnvironmentRef {
                    path: base.join(&e.path),
                    intensity: e.intensity,
                    cube_size: e.cube_size,
                })
            }
        };
        let material = |what: &str,
                        albedo: [f64; 3],
                        specular: [f64; 3],
                        shininess: f64|
         -> Result<Material, SceneError> {
            if !(finite3(albedo)
                && finite3(specular)
                && albedo.iter().chain(&specular).all(|&x| x >= 0.0))
            {
                return Err(invalid(format!(
                    "{what}: albedo and specular must be finite and >= 0"
                )));
            }
            if !(shininess.is_finite() && shininess >= 0.0) {
                return Err(invalid(format!(
                    "{what}: shininess must be finite and >= 0, got {shininess}"
                )));
            }
            Ok(Material {
                albedo,
                specular,
                shininess,
                ..Material::default()
            })
        };
        let mut objects = Vec::new();
        let mut warnings = Vec::new();
        let mut punctual_lights = Vec::new();
        for (i, o) in file.object.iter().enumerate() {
            let what = format!("object {}", i + 1);
            objects.push(match o {
                ObjectFile::Sphere {
                    center,
                    radius,
                    albedo,
                    specular,
                    shininess,
                } => {
                    if !(finite3(*center) && radius.is_finite() && *radius > 0.0) {
                        return Err(invalid(format!(
                            "{what}: sphere needs a finite center and a radius > 0"
                        )));
                    }
                    Object {
                        name: format!("{what} (sphere)"),
                        mesh: sphere_mesh(DVec3::from_array(*center), *radius, 48, 96),
                        material: material(&what, *albedo, *specular, *shininess)?,
                    }
                }
                ObjectFile::Plane {
                    point,
                    normal,
                    size,
                    albedo,
                    specular,
                    shininess,
                } => {
                    let n = DVec3::from_array(*normal);
                    if !(finite3(*point)
                        && n.is_finite()
                        && n.length() > 0.0
                        && size.is_finite()
                        && *size > 0.0)
                    {
                        return Err(invalid(format!(
                            "{what}: plane needs a finite point, a non-zero normal and a size > 0"
                        )));
                    }
                    Object {
                        name: format!("{what} (plane)"),
                        mesh: plane_mesh(DVec3::from_array(*point), n.normalize(), *size),
                        material: material(&what, *albedo, *specular, *shininess)?,
                    }
                }
                ObjectFile::Mesh { path: p, translation, rotation_degrees, scale, albedo, specular, shininess } => {
                    let scale = match scale {
                        Scale::Uniform(s) => DVec3::splat(*s),
                        Scale::Axes(a) => DVec3::from_array(*a),
                    };
                    if !(finite3(*translation) && finite3(*rotation_degrees) && scale.is_finite() && scale.min_element() > 0.0) {
                        return Err(invalid(format!("{what}: translation, rotation_degrees must be finite and scale positive")));
                    }
                    let material_override = if albedo.is_some() || specular.is_some() || shininess.is_some() {
                        Some(material(&what, albedo.unwrap_or(default_albedo()), specular.unwrap_or_default(), shininess.unwrap_or(0.0))?)
                    } else {
                        None
                    };
                    let placement = placement_matrix(DVec3::from_array(*translation), DVec3::from_array(*rotation_degrees), scale);
                    let imported = gltf_import::import(&base.join(p), placement, material_override)?;
                    warnings.extend(imported.warnings);
                    objects.extend(imported.objects);
                    punctual_lights.extend(imported.punctual_lights);
                    continue;
                }
            });
        }
        let mut lights = Vec::new();
        for (i, l) in file.area_light.iter().enumerate() {
            let light = Emitter::new(
                DVec3::from_array(l.corner),
                DVec3::from_array(l.edge1),
                DVec3::from_array(l.edge2),
                l.radiance,
            )
            .map_err(|e| invalid(format!("area_light {}: {e}", i + 1)))?;
            lights.push(light);
        }
        let intensity = |what: &str, v: [f64; 3]| {
            if v.iter().all(|x| x.is_finite() && *x >= 0.0) {
                Ok(v)
            } else {
                Err(invalid(format!(
                    "{what}: intensity must be finite and >= 0, got {v:?}"
                )))
            }
        };
        let direction = |what: &str, v: [f64; 3]| {
            let d = DVec3::from_array(v);
            if d.is_finite() && d.length() > 0.0 {
                Ok(d.normalize())
            } else {
                Err(invalid(format!(
                    "{what}: direction must be finite and non-zero, got {v:?}"
                )))
            }
        };
        let position = |what: &str, v: [f64; 3]| {
            if finite3(v) {
                Ok(DVec3::from_array(v))
            } else {
                Err(invalid(format!(
                    "{what}: position must be finite, got {v:?}"
                )))
            }
        };
        for (i, l) in file.point_light.iter().enumerate() {
            let what = format!("point_light {}", i + 1);
            punctual_lights.push(PunctualLight {
                position: position(&what, l.position)?,
                intensity: intensity(&what, l.intensity)?,
                kind: Punctual::Point,
            });
        }
        for (i, l) in file.spot_light.iter().enumerate() {
            let what = format!("spot_light {}", i + 1);
            let (inner, outer) = (l.inner_cone_degrees, l.outer_cone_degrees);
            if !(0.0 <= inner && inner < outer && outer <= 90.0) {
                return Err(invalid(format!(
                    "{what}: cone angles must satisfy 0 <= inner_cone_degrees < outer_cone_degrees <= 90, got {inner} and {outer}"
                )));
            }
            punctual_lights.push(PunctualLight {
                position: position(&what, l.position)?,
                intensity: intensity(&what, l.intensity)?,
                kind: Punctual::Spot {
                    direction: direction(&what, l.direction)?,
                    inner_cone: inner.to_radians(),
                    outer_cone: outer.to_radians(),
                },
            });
        }
        for (i, l) in file.directional_light.iter().enumerate() {
            let what = format!("directional_light {}", i + 1);
            punctual_lights.push(PunctualLight {
                position: DVec3::ZERO,
                intensity: intensity(&what, l.irradiance)?,
                kind: Punctual::Directional {
                    direction: direction(&what, l.direction)?,
                },
            });
        }
        Ok(Scene {
            camera,
            environment,
            objects,
            lights,
            punctual_lights,
            warnings,
        })
    }
}

impl Scene {
    /// A scene around one glTF model: the camera frames its bounds (from
    /// the front, slightly above, 40 degrees vertical field of view), one
    /// area light above and in front of it sized to it (radiance 8) unless
    /// the file brings its own lights, a floor below it, and `env` as the
    /// environment if given.
    pub fn from_model(path: &Path, env: Option<&Path>) -> Result<Scene, SceneError> {
        let imported = gltf_import::import(path, DMat4::IDENTITY, None)?;
        let (lo, hi) = imported.bounds;
        let centre = 0.5 * (lo + hi);
        let radius = (0.5 * (hi - lo).length()).max(1e-6);
        let fov: f64 = 40.0;
        let distance = radius / (fov.to_radians() / 2.0).sin() * 1.1;
        let dir = DVec3::new(0.0, 0.35, 1.0).normalize();
        let camera = Camera {
            position: centre + distance * dir,
            target: centre,
            up: DVec3::Y,
            projection: Projection::Perspective { fov_y_degrees: fov },
        };
        // A key light above, in front and to the left of the model, facing
        // its centre: with t1 = normalize(k x Y) and t2 = t1 x k,
        // t1 x t2 = -k, so the light emits along -k, toward the model.
        let size = 1.5 * radius;
        let key = DVec3::new(-0.5, 1.0, 1.0).normalize();
        let t1 = key.cross(DVec3::Y).normalize();
        let t2 = t1.cross(key);
        let (e1, e2) = (size * t1, size * t2);
        let light = Emitter::new(
            centre + 2.5 * radius * key - 0.5 * (e1 + e2),
            e1,
            e2,
            [8.0, 8.0, 8.0],
        )
        .map_err(|e| SceneError::Invalid {
            path: path.to_path_buf(),
            reason: format!("default light: {e}"),
        })?;
        let mut objects = imported.objects;
        objects.push(Object {
            name: "floor".into(),
            // A hair below the model's lowest point, so that a model
            // whose bottom is flat (a ground plane, a box) does not
            // depth-fight the floor: 1e-3 of its radius, ~100 depth steps
            // of the reversed-Z buffer at the framing distance.
            mesh: plane_mesh(
                DVec3::new(centre.x, lo.y - 1e-3 * radius, centre.z),
                DVec3::Y,
                20.0 * radius,
            ),
            material: Material {
                albedo: [0.5, 0.5, 0.5],
                specular: [0.0; 3],
                shininess: 0.0,
                ..Material::default()
            },
        });
        Ok(Scene {
            camera,
            environment: env.map(|p| EnvironmentRef {
                path: p.to_path_buf(),
                intensity: 1.0,
                cube_size: DEFAULT_CUBE_SIZE,
            }),
            objects,
            lights: if imported.punctual_lights.is_empty() {
                vec![light]
            } else {
                Vec::new()
            },
            punctual_lights: imported.punctual_lights,
            warnings: imported.warnings,
        })
    }
}
