//! Scene files (TOML) and what they turn into: a camera, objects baked to
//! world-space triangle meshes with a material, rectangle lights and an
//! optional environment. Every value is validated here, before the GPU
//! sees it; errors are one line, naming the file and the problem.

pub mod camera;
pub mod demo;
mod file;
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
    /// The map file(s), or the procedural sky.
    pub source: crate::env::EnvSource,
    pub intensity: f64,
    pub cube_size: usize,
}

impl EnvironmentRef {
    /// An equirect map at the default cube size and intensity 1.
    pub fn equirect(path: &Path) -> Self {
        EnvironmentRef {
            source: crate::env::EnvSource::Equirect(path.to_path_buf()),
            intensity: 1.0,
            cube_size: DEFAULT_CUBE_SIZE,
        }
    }

    /// The environment this names, at its cube size.
    pub fn load(
        &self,
        cache: Option<crate::env::cache::Cache>,
    ) -> Result<crate::env::Environment, crate::env::EnvError> {
        self.load_with(cache, None)
    }

    /// [`EnvironmentRef::load`], a new equirect's cube made by `gather`
    /// where given (`crate::env::Environment::load_with`).
    pub fn load_with(
        &self,
        cache: Option<crate::env::cache::Cache>,
        gather: Option<crate::env::Gather>,
    ) -> Result<crate::env::Environment, crate::env::EnvError> {
        crate::env::Environment::load_with(
            &self.source,
            self.cube_size,
            cache,
            &mut |_, _, _| {},
            gather,
        )
    }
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

impl Scene {
    /// Reads and validates a scene file; relative paths in it are relative to its directory.
    pub fn load(path: &Path) -> Result<Scene, SceneError> {
        let text = std::fs::read_to_string(path).map_err(|e| SceneError::Io {
            path: path.to_path_buf(),
            reason: e.to_string(),
        })?;
        Self::parse(&text, path)
    }

    /// Parses scene text; `path` names it in errors and anchors relative
    /// paths (the file's types and their checks: [`file`]).
    pub fn parse(text: &str, path: &Path) -> Result<Scene, SceneError> {
        file::parse(text, path)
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
            environment: env.map(EnvironmentRef::equirect),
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
