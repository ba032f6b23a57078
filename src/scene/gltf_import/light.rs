//! A node's `KHR_lights_punctual` light as a punctual light: intensity
//! times colour, at the node's world position, spot and directional lights
//! aimed along its -Z; `range` is ignored (with a warning).

use super::invalid;
use crate::scene::{Punctual, PunctualLight, SceneError};
use glam::{DMat4, DVec3};
use gltf::khr_lights_punctual::{Kind, Light};
use std::path::Path;

/// The light of a node whose world transform is `world`.
pub(super) fn punctual(
    light: &Light,
    world: DMat4,
    path: &Path,
    warnings: &mut Vec<String>,
) -> Result<PunctualLight, SceneError> {
    let c = light.color();
    let i = light.intensity() as f64;
    let intensity = [c[0] as f64 * i, c[1] as f64 * i, c[2] as f64 * i];
    if !intensity.iter().all(|x| x.is_finite() && *x >= 0.0) {
        return Err(invalid(
            path,
            format!("light {}: intensity must be finite and >= 0", light.index()),
        ));
    }
    if light.range().is_some() {
        warnings.push(format!(
            "{}: light {}: range is ignored (inverse-square falloff everywhere)",
            path.display(),
            light.index()
        ));
    }
    // Spot and directional lights shine along the node's -Z.
    let axis = world.transform_vector3(-DVec3::Z);
    let direction = axis.normalize_or_zero();
    if !(direction.length() > 0.5) && !matches!(light.kind(), Kind::Point) {
        return Err(invalid(
            path,
            format!(
                "light {}: its node's transform has no direction",
                light.index()
            ),
        ));
    }
    let kind = match light.kind() {
        Kind::Point => Punctual::Point,
        Kind::Directional => Punctual::Directional { direction },
        Kind::Spot {
            inner_cone_angle,
            outer_cone_angle,
        } => spot(
            light.index(),
            inner_cone_angle,
            outer_cone_angle,
            direction,
            path,
        )?,
    };
    Ok(PunctualLight {
        position: world.transform_point3(DVec3::ZERO),
        intensity,
        kind,
    })
}

/// A spot light's cones, checked against the glTF constraint
/// `0 <= inner < outer <= pi/2`.
fn spot(
    index: usize,
    inner: f32,
    outer: f32,
    direction: DVec3,
    path: &Path,
) -> Result<Punctual, SceneError> {
    let (inner, outer) = (inner as f64, outer as f64);
    if !(0.0 <= inner && inner < outer && outer <= std::f64::consts::FRAC_PI_2 + 1e-6) {
        return Err(invalid(
            path,
            format!(
                "light {index}: spot cone angles must satisfy 0 <= inner < outer <= pi/2, got {inner} and {outer}"
            ),
        ));
    }
    Ok(Punctual::Spot {
        direction,
        inner_cone: inner,
        outer_cone: outer.min(std::f64::consts::FRAC_PI_2),
    })
}
