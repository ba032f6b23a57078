//! Isotropic point lights (glTF `KHR_lights_punctual` "point"): radiant
//! intensity `I` (per channel) at a position, no area and no emission
//! profile. Both integrals are exact and closed: with `w` the unit
//! direction to the light at distance `r`,
//!
//! ```text
//! E = I max(0, n.w) / r^2,     S = I max(0, R.w)^s / r^2  (if n.w >= 0)
//! ```
//!
//! the limit of the rectangle-light integrals for a vanishing isotropic
//! emitter. GLSL twin: `shaders/inc/point_light.glsl`.

use glam::DVec3;

/// `E / I` at `p` with normal `n` for a light at `position`.
pub fn point_light_e(position: DVec3, p: DVec3, n: DVec3) -> f64 {
    let d = position - p;
    let r2 = d.length_squared();
    if !(r2 > 0.0) {
        return 0.0;
    }
    (n.dot(d) / r2.sqrt()).max(0.0) / r2
}

/// `S / I` for the lobe about `r` with shininess `s` (`s = 0`: the constant
/// lobe on `R.w >= 0`, as for rectangle lights).
pub fn point_light_s(position: DVec3, p: DVec3, n: DVec3, r: DVec3, s: f64) -> f64 {
    let d = position - p;
    let r2 = d.length_squared();
    if !(r2 > 0.0) || n.dot(d) < 0.0 {
        return 0.0;
    }
    let c = r.dot(d) / r2.sqrt();
    if c < 0.0 {
        return 0.0;
    }
    let lobe = if s == 0.0 { 1.0 } else { c.powf(s) };
    lobe / r2
}
