//! Scene files (TOML) and what they turn into: a camera, objects baked to
//! world-space triangle meshes with a material, rectangle lights and an
//! optional environment. Every value is validated here, before the GPU
//! sees it; errors are one line, naming the file and the problem.

pub mod demo;
pub mod gltf_import;

use crate::env::DEFAULT_CUBE_SIZE;
use crate::shading::Emitter;
use glam::{DMat4, DVec3, Mat4};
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

/// A pinhole or orthographic camera.
#[derive(Clone, Debug)]
pub struct Camera {
    pub position: DVec3,
    pub target: DVec3,
    pub up: DVec3,
    pub projection: Projection,
}

#[derive(Clone, Copy, Debug)]
pub enum Projection {
    Perspective { fov_y_degrees: f64 },
    Orthographic { height: f64 },
}

impl Camera {
    /// World to Vulkan clip space (y down, depth 0..1) for `aspect = width/height`.
    pub fn world_to_clip(&self, aspect: f64) -> Mat4 {
        let (near, far) = (1e-3, 1e4);
        // View (right-handed, looking down -z in view space).
        let f = (self.target - self.position).normalize();
        let side = f.cross(self.up).normalize();
        let u = side.cross(f);
        let e = self.position;
        let view = DMat4::from_cols_array(&[
            side.x,
            u.x,
            -f.x,
            0.0,
            side.y,
            u.y,
            -f.y,
            0.0,
            side.z,
            u.z,
            -f.z,
            0.0,
            -side.dot(e),
            -u.dot(e),
            f.dot(e),
            1.0,
        ]);
        // Projections to Vulkan clip space: depth 0..1, y pointing down.
        let proj = match self.projection {
            Projection::Perspective { fov_y_degrees } => {
                let h = 1.0 / (fov_y_degrees.to_radians() / 2.0).tan();
                DMat4::from_cols_array(&[
                    h / aspect,
                    0.0,
                    0.0,
                    0.0,
                    0.0,
                    -h,
                    0.0,
                    0.0,
                    0.0,
                    0.0,
                    far / (near - far),
                    -1.0,
                    0.0,
                    0.0,
                    near * far / (near - far),
                    0.0,
                ])
            }
            Projection::Orthographic { height } => {
                let (hh, hw) = (height / 2.0, height * aspect / 2.0);
                DMat4::from_cols_array(&[
                    1.0 / hw,
                    0.0,
                    0.0,
                    0.0,
                    0.0,
                    -1.0 / hh,
                    0.0,
                    0.0,
                    0.0,
                    0.0,
                    1.0 / (near - far),
                    0.0,
                    0.0,
                    0.0,
                    near / (near - far),
                    1.0,
                ])
            }
        };
        (proj * view).as_mat4()
    }
}

/// A material: `albedo/pi` diffuse plus the normalised Phong-like lobe;
/// the albedo is multiplied by the base colour texture where there is one.
#[derive(Clone, Debug)]
pub struct Material {
    pub albedo: [f64; 3],
    pub specular: [f64; 3],
    pub shininess: f64,
    pub base_color_texture: Option<std::sync::Arc<Texture>>,
}

/// How a texture is sampled (glTF sampler semantics).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Wrap {
    Repeat,
    ClampToEdge,
    MirroredRepeat,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct SamplerDesc {
    pub wrap_s: Wrap,
    pub wrap_t: Wrap,
    /// Linear (true) or nearest magnification.
    pub mag_linear: bool,
    /// Linear (true) or nearest minification within a level.
    pub min_linear: bool,
    /// Linear (true) or nearest between mip levels; `None`: base level only.
    pub mip_linear: Option<bool>,
}

/// An sRGB-encoded RGBA8 image with its mip chain (level 0 first; each
/// level half the previous, averaged in linear space).
#[derive(Debug)]
pub struct Texture {
    pub name: String,
    pub levels: Vec<(u32, u32, Vec<u8>)>,
    pub sampler: SamplerDesc,
}

fn srgb_to_linear(c: u8) -> f64 {
    let x = c as f64 / 255.0;
    if x <= 0.04045 {
        x / 12.92
    } else {
        ((x + 0.055) / 1.055).powf(2.4)
    }
}

fn linear_to_srgb(x: f64) -> u8 {
    let y = if x <= 0.0031308 {
        12.92 * x
    } else {
        1.055 * x.powf(1.0 / 2.4) - 0.055
    };
    (y.clamp(0.0, 1.0) * 255.0 + 0.5) as u8
}

impl Texture {
    /// Builds the mip chain of an sRGB RGBA8 image (box filter in linear
    /// light; alpha averaged linearly).
    pub fn new(
        name: String,
        width: u32,
        height: u32,
        rgba: Vec<u8>,
        sampler: SamplerDesc,
    ) -> Texture {
        let mut levels = vec![(width, height, rgba)];
        while sampler.mip_linear.is_some() {
            let (w, h, ref prev) = *levels.last().unwrap();
            if w == 1 && h == 1 {
                break;
            }
            let (nw, nh) = ((w / 2).max(1), (h / 2).max(1));
            let mut next = vec![0u8; (nw * nh * 4) as usize];
            for y in 0..nh {
                for x in 0..nw {
                    let mut acc = [0.0f64; 4];
                    for (dx, dy) in [(0, 0), (1, 0), (0, 1), (1, 1)] {
                        let sx = (2 * x + dx).min(w - 1);
                        let sy = (2 * y + dy).min(h - 1);
                        let i = ((sy * w + sx) * 4) as usize;
                        for c in 0..3 {
                            acc[c] += srgb_to_linear(prev[i + c]);
                        }
                        acc[3] += prev[i + 3] as f64 / 255.0;
                    }
                    let o = ((y * nw + x) * 4) as usize;
                    for c in 0..3 {
                        next[o + c] = linear_to_srgb(acc[c] / 4.0);
                    }
                    next[o + 3] = (acc[3] / 4.0 * 255.0 + 0.5) as u8;
                }
            }
            levels.push((nw, nh, next));
        }
        Texture {
            name,
            levels,
            sampler,
        }
    }

    /// The linear RGB of texel `(x, y)` of level 0 (what the GPU's sRGB
    /// decode returns, for tests).
    pub fn linear_texel(&self, x: u32, y: u32) -> [f64; 3] {
        let (w, _, ref data) = self.levels[0];
        let i = ((y * w + x) * 4) as usize;
        [
            srgb_to_linear(data[i]),
            srgb_to_linear(data[i + 1]),
            srgb_to_linear(data[i + 2]),
        ]
    }
}

/// World-space triangles: vertices `(position, normal, uv)` and indices.
#[derive(Clone, Debug, Default)]
pub struct Mesh {
    pub vertices: Vec<[f32; 8]>,
    pub indices: Vec<u32>,
}

#[derive(Clone, Debug)]
pub struct Object {
    pub name: String,
    pub mesh: Mesh,
    pub material: Material,
}

/// An isotropic point light: radiant intensity per channel at a position.
#[derive(Clone, Copy, Debug)]
pub struct PointLight {
    pub position: DVec3,
    pub intensity: [f64; 3],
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
    pub point_lights: Vec<PointLight>,
    /// Things the loader ignored or changed, for the user.
    pub warnings: Vec<String>,
}

/// `translation * Rz * Ry * Rx * scale` (rotations about X first, degrees).
pub fn placement_matrix(translation: DVec3, rotation_degrees: DVec3, scale: DVec3) -> DMat4 {
    let r = rotation_degrees * (std::f64::consts::PI / 180.0);
    DMat4::from_translation(translation)
        * DMat4::from_rotation_z(r.z)
        * DMat4::from_rotation_y(r.y)
        * DMat4::from_rotation_x(r.x)
        * DMat4::from_scale(scale)
}

/// UV sphere with `rings x segments` quads, smooth normals.
pub fn sphere_mesh(center: DVec3, radius: f64, rings: u32, segments: u32) -> Mesh {
    let mut m = Mesh::default();
    for i in 0..=rings {
        let theta = std::f64::consts::PI * i as f64 / rings as f64;
        for j in 0..=segments {
            let phi = 2.0 * std::f64::consts::PI * j as f64 / segments as f64;
            let n = DVec3::new(
                theta.sin() * phi.cos(),
                theta.cos(),
                theta.sin() * phi.sin(),
            );
            let p = center + radius * n;
            let uv = [j as f32 / segments as f32, i as f32 / rings as f32];
            m.vertices.push([
                p.x as f32, p.y as f32, p.z as f32, n.x as f32, n.y as f32, n.z as f32, uv[0],
                uv[1],
            ]);
        }
    }
    let w = segments + 1;
    for i in 0..rings {
        for j in 0..segments {
            let (a, b, c, d) = (
                i * w + j,
                i * w + j + 1,
                (i + 1) * w + j,
                (i + 1) * w + j + 1,
            );
            m.indices.extend([a, c, b, b, c, d]);
        }
    }
    m
}

/// A square of side `size` centred at `point`, facing `normal` (unit).
pub fn plane_mesh(point: DVec3, normal: DVec3, size: f64) -> Mesh {
    let (t, b) = normal.any_orthonormal_pair();
    let h = size / 2.0;
    let corners = [
        point - h * t - h * b,
        point + h * t - h * b,
        point + h * t + h * b,
        point - h * t + h * b,
    ];
    let n = normal.as_vec3();
    let uvs = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]];
    Mesh {
        vertices: corners
            .iter()
            .zip(uvs)
            .map(|(c, uv)| {
                [
                    c.x as f32, c.y as f32, c.z as f32, n.x, n.y, n.z, uv[0], uv[1],
                ]
            })
            .collect(),
        indices: vec![0, 1, 2, 0, 2, 3],
    }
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
                base_color_texture: None,
            })
        };
        let mut objects = Vec::new();
        let mut warnings = Vec::new();
        let mut point_lights = Vec::new();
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
                    point_lights.extend(imported.point_lights);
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
        Ok(Scene {
            camera,
            environment,
            objects,
            lights,
            point_lights,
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
        let size = 1.5 * radius;
        let light = Emitter::new(
            centre + DVec3::new(-0.5 * size, 2.0 * radius, 0.5 * radius),
            DVec3::new(size, 0.0, 0.0),
            DVec3::new(0.0, 0.0, -size),
            [8.0, 8.0, 8.0],
        )
        .map_err(|e| SceneError::Invalid {
            path: path.to_path_buf(),
            reason: format!("default light: {e}"),
        })?;
        let mut objects = imported.objects;
        objects.push(Object {
            name: "floor".into(),
            mesh: plane_mesh(
                DVec3::new(centre.x, lo.y, centre.z),
                DVec3::Y,
                20.0 * radius,
            ),
            material: Material {
                albedo: [0.5, 0.5, 0.5],
                specular: [0.0; 3],
                shininess: 0.0,
                base_color_texture: None,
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
            lights: if imported.point_lights.is_empty() {
                vec![light]
            } else {
                Vec::new()
            },
            point_lights: imported.point_lights,
            warnings: imported.warnings,
        })
    }
}
