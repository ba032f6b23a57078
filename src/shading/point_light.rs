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

/// The timing baseline of `render --area-method point`: a rectangle
/// (`corner`, `e1`, `e2`) shaded as a point light at its centre,
/// `E / I = max(0, nl.(p - c)) max(0, n.(c - p)) / r^4` (one cosine at each
/// end, `I = L A` applied by the caller; docs/math.md section 8). Not an
/// approximation anyone should ship: the cheapest per-light cost to compare
/// the closed forms' cost with.
pub fn point_baseline_e(corner: DVec3, e1: DVec3, e2: DVec3, p: DVec3, n: DVec3) -> f64 {
    let to_l = corner + 0.5 * (e1 + e2) - p;
    let r2 = to_l.length_squared();
    let cos_l = e1.cross(e2).normalize_or_zero().dot(-to_l).max(0.0);
    cos_l * n.dot(to_l).max(0.0) / (r2 * r2)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn point_baseline_is_the_far_field_of_the_rectangle() {
        // A light 10 above a point, facing down at it: both cosines are 1,
        // so E / I = 1/r^2 exactly (the centre is the only point used).
        let e = point_baseline_e(
            DVec3::new(-0.005, 10.0, -0.005),
            DVec3::new(0.01, 0.0, 0.0),
            DVec3::new(0.0, 0.0, 0.01),
            DVec3::ZERO,
            DVec3::Y,
        );
        assert!((e - 1.0 / 100.0).abs() < 1e-15, "{e}");
        // Facing away: zero.
        let away = point_baseline_e(
            DVec3::new(-0.005, 10.0, -0.005),
            DVec3::new(0.0, 0.0, 0.01),
            DVec3::new(0.01, 0.0, 0.0),
            DVec3::ZERO,
            DVec3::Y,
        );
        assert_eq!(away, 0.0);
    }
}
