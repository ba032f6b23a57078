//! Punctual lights (glTF `KHR_lights_punctual`; docs/math.md section 8):
//! isotropic point lights, spot lights (a point light times glTF's smooth
//! cone falloff) and directional lights. Both integrals are exact and
//! closed: with `w` the unit direction to a point light at distance `r`,
//!
//! ```text
//! E = I max(0, n.w) / r^2,     S = I max(0, R.w)^s / r^2  (if n.w >= 0)
//! ```
//!
//! the limit of the rectangle-light integrals for a vanishing isotropic
//! emitter; a spot multiplies both by its falloff, a directional light of
//! irradiance `I` along `l` gives `E = I max(0, n.l)`, `S = I max(0, R.l)^s`.
//! GLSL twin: `shaders/inc/point_light.glsl`.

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

/// What kind of punctual light, with its kind's geometry.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Punctual {
    /// Isotropic: intensity `I` (W/sr per unit) in every direction.
    Point,
    /// A point light emitting along `direction` (unit), full intensity
    /// within `inner_cone` radians of it, none beyond `outer_cone`
    /// (`0 <= inner < outer <= pi/2`), glTF's smooth falloff between.
    Spot {
        direction: DVec3,
        inner_cone: f64,
        outer_cone: f64,
    },
    /// Parallel light travelling along `direction` (unit); the intensity is
    /// the irradiance on a surface facing it.
    Directional { direction: DVec3 },
}

/// glTF's cone falloff as `(scale, offset)`: the attenuation is
/// `clamp(cos(angle) scale + offset, 0, 1)^2` (KHR_lights_punctual's
/// recommended implementation; the 0.001 guards inner = outer).
pub fn spot_cone(inner_cone: f64, outer_cone: f64) -> (f64, f64) {
    let scale = 1.0 / (inner_cone.cos() - outer_cone.cos()).max(0.001);
    (scale, -outer_cone.cos() * scale)
}

/// The spot's attenuation toward `p`, for a light at `position` emitting
/// along `direction` with cone `(scale, offset)` from [`spot_cone`].
pub fn spot_attenuation(
    position: DVec3,
    direction: DVec3,
    (scale, offset): (f64, f64),
    p: DVec3,
) -> f64 {
    let to_p = (p - position).normalize_or_zero();
    let t = (direction.dot(to_p) * scale + offset).clamp(0.0, 1.0);
    t * t
}

/// `(E / I, S / I)` of a punctual light at `p` with normal `n`, mirror
/// direction `r` and shininess `s` (the position is unused by directional
/// lights).
pub fn punctual_kernels(
    kind: Punctual,
    position: DVec3,
    p: DVec3,
    n: DVec3,
    r: DVec3,
    s: f64,
) -> (f64, f64) {
    match kind {
        Punctual::Point => (
            point_light_e(position, p, n),
            point_light_s(position, p, n, r, s),
        ),
        Punctual::Spot {
            direction,
            inner_cone,
            outer_cone,
        } => {
            let a = spot_attenuation(position, direction, spot_cone(inner_cone, outer_cone), p);
            (
                a * point_light_e(position, p, n),
                a * point_light_s(position, p, n, r, s),
            )
        }
        Punctual::Directional { direction } => {
            let l = -direction;
            let nl = n.dot(l);
            if !(nl >= 0.0) {
                return (0.0, 0.0);
            }
            let c = r.dot(l).max(0.0);
            (nl, if s == 0.0 { 1.0 } else { c.powf(s) })
        }
    }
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
    fn a_spot_is_a_point_light_inside_its_inner_cone_and_dark_outside_its_outer() {
        let position = DVec3::new(0.0, 2.0, 0.0);
        let spot = Punctual::Spot {
            direction: -DVec3::Y,
            inner_cone: 0.2,
            outer_cone: 0.6,
        };
        let (n, r) = (DVec3::Y, DVec3::Y);
        // Straight below: full intensity, exactly the point light.
        let p = DVec3::ZERO;
        let (e, s) = punctual_kernels(spot, position, p, n, r, 8.0);
        let (ep, sp) = punctual_kernels(Punctual::Point, position, p, n, r, 8.0);
        assert_eq!((e, s), (ep, sp));
        assert!((e - 0.25).abs() < 1e-15);
        // Beyond the outer cone (45 degrees off axis > 0.6 rad): nothing.
        let far = DVec3::new(2.0, 0.0, 0.0);
        assert_eq!(punctual_kernels(spot, position, far, n, r, 8.0), (0.0, 0.0));
        // Between: glTF's falloff, ((cos a - cos o)/(cos i - cos o))^2.
        let angle: f64 = 0.4;
        let q = DVec3::new(2.0 * angle.tan(), 0.0, 0.0);
        let (e, _) = punctual_kernels(spot, position, q, n, r, 0.0);
        let t = (angle.cos() - 0.6f64.cos()) / (0.2f64.cos() - 0.6f64.cos());
        let want = t * t * point_light_e(position, q, n);
        assert!((e - want).abs() < 1e-14 * want, "{e} vs {want}");
    }

    #[test]
    fn a_directional_light_gives_the_cosine_and_the_lobe() {
        let d = Punctual::Directional {
            direction: DVec3::new(0.0, -1.0, -1.0).normalize(),
        };
        let (e, s) = punctual_kernels(d, DVec3::ZERO, DVec3::ZERO, DVec3::Y, DVec3::Y, 2.0);
        let c = std::f64::consts::FRAC_1_SQRT_2;
        assert!(
            (e - c).abs() < 1e-15 && (s - c * c).abs() < 1e-15,
            "{e} {s}"
        );
        // From below the surface: nothing, lobe included.
        let up = Punctual::Directional {
            direction: DVec3::Y,
        };
        assert_eq!(
            punctual_kernels(up, DVec3::ZERO, DVec3::ZERO, DVec3::Y, DVec3::Y, 2.0),
            (0.0, 0.0)
        );
    }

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
