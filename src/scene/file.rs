//! The scene file's TOML types (serde, unknown keys refused) and their
//! conversion to a [`Scene`]: every value checked, each error one line
//! naming the file and the entry.

use super::{
    Camera, EnvironmentRef, Material, Object, Projection, Punctual, PunctualLight, Scene,
    SceneError, gltf_import, placement_matrix, plane_mesh, sphere_mesh,
};
use crate::env::{DEFAULT_CUBE_SIZE, MAX_CUBE_SIZE};
use crate::shading::Emitter;
use crate::shading::light_texture::LightTexture;
use glam::DVec3;
use serde::Deserialize;
use std::path::{Path, PathBuf};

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
    /// The radiance pattern, relative to the file (docs/math.md section 17).
    texture: Option<PathBuf>,
}

fn finite3(v: [f64; 3]) -> bool {
    v.iter().all(|x| x.is_finite())
}

/// Errors name the file.
struct Checker<'a> {
    path: &'a Path,
}

impl Checker<'_> {
    fn invalid(&self, reason: String) -> SceneError {
        SceneError::Invalid {
            path: self.path.to_path_buf(),
            reason,
        }
    }
}

/// The scene of the TOML `text` (see [`Scene::parse`]).
pub(super) fn parse(text: &str, path: &Path) -> Result<Scene, SceneError> {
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
    let ck = Checker { path };
    let base = path.parent().unwrap_or(Path::new("."));
    let camera = camera(&file.camera, &ck)?;
    let environment = match &file.environment {
        None => None,
        Some(e) => Some(environment(e, base, &ck)?),
    };
    let mut objects = Vec::new();
    let mut warnings = Vec::new();
    let mut punctual_lights = Vec::new();
    for (i, o) in file.object.iter().enumerate() {
        let what = format!("object {}", i + 1);
        match o {
            ObjectFile::Mesh { .. } => {
                let imported = mesh(&what, o, base, &ck)?;
                warnings.extend(imported.warnings);
                objects.extend(imported.objects);
                punctual_lights.extend(imported.punctual_lights);
            }
            _ => objects.push(shape(&what, o, &ck)?),
        }
    }
    let mut lights = Vec::new();
    for (i, l) in file.area_light.iter().enumerate() {
        let light = Emitter::new(
            DVec3::from_array(l.corner),
            DVec3::from_array(l.edge1),
            DVec3::from_array(l.edge2),
            l.radiance,
        )
        .map_err(|e| ck.invalid(format!("area_light {}: {e}", i + 1)))?;
        let light = match &l.texture {
            None => light,
            Some(t) => {
                let tex = LightTexture::load(&base.join(t))
                    .map_err(|e| ck.invalid(format!("area_light {}: {e}", i + 1)))?;
                if tex.clamped_negative > 0 {
                    warnings.push(format!(
                        "area_light {}: light texture {}: {} negative texel values clamped to 0",
                        i + 1,
                        tex.name,
                        tex.clamped_negative
                    ));
                }
                light
                    .with_texture(tex)
                    .map_err(|e| ck.invalid(format!("area_light {}: {e}", i + 1)))?
            }
        };
        lights.push(light);
    }
    punctual_lights.extend(punctual(&file, &ck)?);
    Ok(Scene {
        camera,
        environment,
        objects,
        lights,
        punctual_lights,
        warnings,
    })
}

fn camera(c: &CameraFile, ck: &Checker) -> Result<Camera, SceneError> {
    if !(finite3(c.position) && finite3(c.target) && finite3(c.up)) {
        return Err(ck.invalid("camera: position, target and up must be finite".into()));
    }
    let (position, target, up) = (
        DVec3::from_array(c.position),
        DVec3::from_array(c.target),
        DVec3::from_array(c.up),
    );
    if (target - position).length() == 0.0 || (target - position).cross(up).length() == 0.0 {
        return Err(ck.invalid("camera: target must differ from position and up must not be parallel to the view direction".into()));
    }
    let projection = match c.kind.as_str() {
        "perspective" => {
            let fov = c.fov_y_degrees.unwrap_or(40.0);
            if !(fov > 0.0 && fov < 180.0) {
                return Err(ck.invalid(format!(
                    "camera: fov_y_degrees must be in (0, 180), got {fov}"
                )));
            }
            Projection::Perspective { fov_y_degrees: fov }
        }
        "orthographic" => {
            let h = c
                .height
                .ok_or_else(|| ck.invalid("camera: orthographic needs height".into()))?;
            if !(h > 0.0 && h.is_finite()) {
                return Err(ck.invalid(format!("camera: height must be positive, got {h}")));
            }
            Projection::Orthographic { height: h }
        }
        k => {
            return Err(ck.invalid(format!(
                "camera: kind must be \"perspective\" or \"orthographic\", got \"{k}\""
            )));
        }
    };
    Ok(Camera {
        position,
        target,
        up,
        projection,
    })
}

fn environment(e: &EnvFile, base: &Path, ck: &Checker) -> Result<EnvironmentRef, SceneError> {
    if !(e.intensity.is_finite() && e.intensity >= 0.0) {
        return Err(ck.invalid(format!(
            "environment: intensity must be finite and >= 0, got {}",
            e.intensity
        )));
    }
    if e.cube_size == 0 || e.cube_size > MAX_CUBE_SIZE {
        return Err(ck.invalid(format!(
            "environment: cube_size must be 1..={MAX_CUBE_SIZE}"
        )));
    }
    Ok(EnvironmentRef {
        source: crate::env::EnvSource::Equirect(base.join(&e.path)),
        intensity: e.intensity,
        cube_size: e.cube_size,
    })
}

fn material(
    what: &str,
    albedo: [f64; 3],
    specular: [f64; 3],
    shininess: f64,
    ck: &Checker,
) -> Result<Material, SceneError> {
    if !(finite3(albedo) && finite3(specular) && albedo.iter().chain(&specular).all(|&x| x >= 0.0))
    {
        return Err(ck.invalid(format!(
            "{what}: albedo and specular must be finite and >= 0"
        )));
    }
    if !(shininess.is_finite() && shininess >= 0.0) {
        return Err(ck.invalid(format!(
            "{what}: shininess must be finite and >= 0, got {shininess}"
        )));
    }
    Ok(Material {
        albedo,
        specular,
        shininess,
        ..Material::default()
    })
}

/// A sphere or a plane.
fn shape(what: &str, o: &ObjectFile, ck: &Checker) -> Result<Object, SceneError> {
    Ok(match o {
        ObjectFile::Sphere {
            center,
            radius,
            albedo,
            specular,
            shininess,
        } => {
            if !(finite3(*center) && radius.is_finite() && *radius > 0.0) {
                return Err(ck.invalid(format!(
                    "{what}: sphere needs a finite center and a radius > 0"
                )));
            }
            Object {
                name: format!("{what} (sphere)"),
                mesh: sphere_mesh(DVec3::from_array(*center), *radius, 48, 96),
                material: material(what, *albedo, *specular, *shininess, ck)?,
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
                return Err(ck.invalid(format!(
                    "{what}: plane needs a finite point, a non-zero normal and a size > 0"
                )));
            }
            Object {
                name: format!("{what} (plane)"),
                mesh: plane_mesh(DVec3::from_array(*point), n.normalize(), *size),
                material: material(what, *albedo, *specular, *shininess, ck)?,
            }
        }
        ObjectFile::Mesh { .. } => unreachable!("meshes are imported by mesh()"),
    })
}

/// A glTF model, placed.
fn mesh(
    what: &str,
    o: &ObjectFile,
    base: &Path,
    ck: &Checker,
) -> Result<gltf_import::Imported, SceneError> {
    let ObjectFile::Mesh {
        path: p,
        translation,
        rotation_degrees,
        scale,
        albedo,
        specular,
        shininess,
    } = o
    else {
        unreachable!("shapes are made by shape()")
    };
    let scale = match scale {
        Scale::Uniform(s) => DVec3::splat(*s),
        Scale::Axes(a) => DVec3::from_array(*a),
    };
    if !(finite3(*translation)
        && finite3(*rotation_degrees)
        && scale.is_finite()
        && scale.min_element() > 0.0)
    {
        return Err(ck.invalid(format!(
            "{what}: translation, rotation_degrees must be finite and scale positive"
        )));
    }
    let material_override = if albedo.is_some() || specular.is_some() || shininess.is_some() {
        Some(material(
            what,
            albedo.unwrap_or(default_albedo()),
            specular.unwrap_or_default(),
            shininess.unwrap_or(0.0),
            ck,
        )?)
    } else {
        None
    };
    let placement = placement_matrix(
        DVec3::from_array(*translation),
        DVec3::from_array(*rotation_degrees),
        scale,
    );
    gltf_import::import(&base.join(p), placement, material_override)
}

/// The point, spot and directional lights, in that order.
fn punctual(file: &SceneFile, ck: &Checker) -> Result<Vec<PunctualLight>, SceneError> {
    let intensity = |what: &str, v: [f64; 3]| {
        if v.iter().all(|x| x.is_finite() && *x >= 0.0) {
            Ok(v)
        } else {
            Err(ck.invalid(format!(
                "{what}: intensity must be finite and >= 0, got {v:?}"
            )))
        }
    };
    let direction = |what: &str, v: [f64; 3]| {
        let d = DVec3::from_array(v);
        if d.is_finite() && d.length() > 0.0 {
            Ok(d.normalize())
        } else {
            Err(ck.invalid(format!(
                "{what}: direction must be finite and non-zero, got {v:?}"
            )))
        }
    };
    let position = |what: &str, v: [f64; 3]| {
        if finite3(v) {
            Ok(DVec3::from_array(v))
        } else {
            Err(ck.invalid(format!("{what}: position must be finite, got {v:?}")))
        }
    };
    let mut out = Vec::new();
    for (i, l) in file.point_light.iter().enumerate() {
        let what = format!("point_light {}", i + 1);
        out.push(PunctualLight {
            position: position(&what, l.position)?,
            intensity: intensity(&what, l.intensity)?,
            kind: Punctual::Point,
        });
    }
    for (i, l) in file.spot_light.iter().enumerate() {
        let what = format!("spot_light {}", i + 1);
        let (inner, outer) = (l.inner_cone_degrees, l.outer_cone_degrees);
        if !(0.0 <= inner && inner < outer && outer <= 90.0) {
            return Err(ck.invalid(format!(
                "{what}: cone angles must satisfy 0 <= inner_cone_degrees < outer_cone_degrees <= 90, got {inner} and {outer}"
            )));
        }
        out.push(PunctualLight {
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
        out.push(PunctualLight {
            position: DVec3::ZERO,
            intensity: intensity(&what, l.irradiance)?,
            kind: Punctual::Directional {
                direction: direction(&what, l.direction)?,
            },
        });
    }
    Ok(out)
}
