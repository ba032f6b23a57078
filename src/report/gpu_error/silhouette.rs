//! The silhouette's share of a glossy row's error: where the horizon clips
//! the lobe, which prefiltered cubes and SH ignore.

use crate::render::Frame;
use crate::scene::Scene;

/// The largest `n.v` of a silhouette pixel: the view within about 76
/// degrees of grazing, where a lobe about `R` reaches below the horizon.
pub const SILHOUETTE_NV: f64 = 0.25;

/// The relative RMS of `per_pixel` (the frame's per-pixel error) over the
/// covered pixels whose normal is within [`SILHOUETTE_NV`] of facing away
/// from the eye (`n.v <= 0.25`), and their count: what a method that
/// ignores the horizon clip (prefiltered cubes, SH) costs there.
pub(super) fn silhouette_error(
    frame: &Frame,
    scene: &Scene,
    per_pixel: &[Option<f64>],
) -> (f64, usize) {
    let d = |v: [f32; 4]| glam::DVec3::new(v[0] as f64, v[1] as f64, v[2] as f64);
    let mut camera = scene.camera.clone();
    camera.position = camera.position.as_vec3().as_dvec3();
    camera.target = camera.target.as_vec3().as_dvec3();
    let (mut sum, mut count) = (0.0, 0usize);
    for (i, e) in per_pixel.iter().enumerate() {
        let Some(e) = e else { continue };
        let (p, n) = (d(frame.position[i]), d(frame.normal[i]));
        if n.dot(camera.to_eye(p)) <= SILHOUETTE_NV {
            sum += e * e;
            count += 1;
        }
    }
    ((sum / count.max(1) as f64).sqrt(), count)
}
