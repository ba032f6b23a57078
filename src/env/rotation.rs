//! The environment turned about the up axis, +y (`render --env-rotation`,
//! docs/math.md section 5.6): right-handed, so a positive angle turns +z
//! toward +x. The map's texels, and everything precomputed from them,
//! stay as they are; a frame looks the map up along the world direction
//! turned back into the map's frame. Twins of `env_to_map` and
//! `env_to_world` in shaders/inc/frame.glsl, which read the angle's cosine
//! and sine from the frame block.

use glam::DVec3;

/// The cosine and sine of no turn.
pub const UNTURNED: (f64, f64) = (1.0, 0.0);

/// The cosine and sine of `degrees`, exact at multiples of 90 (so a
/// quarter turn maps the axes onto each other without rounding).
pub fn rotation_cos_sin(degrees: f64) -> (f64, f64) {
    let turns = degrees / 90.0;
    if turns == turns.round() {
        let k = (turns.round() as i64).rem_euclid(4);
        return [(1.0, 0.0), (0.0, 1.0), (-1.0, 0.0), (0.0, -1.0)][k as usize];
    }
    let r = degrees.to_radians();
    (r.cos(), r.sin())
}

/// World direction `w` in the map's own frame: turned by minus the angle
/// whose cosine and sine are `cs`.
pub fn env_to_map(w: DVec3, (c, s): (f64, f64)) -> DVec3 {
    DVec3::new(c * w.x - s * w.z, w.y, s * w.x + c * w.z)
}

/// Map-frame direction `w` in the world: turned by the angle.
pub fn env_to_world(w: DVec3, (c, s): (f64, f64)) -> DVec3 {
    DVec3::new(c * w.x + s * w.z, w.y, -s * w.x + c * w.z)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_quarter_turn_takes_z_to_x_and_the_two_are_inverses() {
        let cs = rotation_cos_sin(90.0);
        assert_eq!(env_to_world(DVec3::Z, cs), DVec3::X);
        assert_eq!(env_to_map(DVec3::X, cs), DVec3::Z);
        assert_eq!(rotation_cos_sin(-270.0), cs);
        let w = DVec3::new(0.3, -0.5, 0.81).normalize();
        for deg in [0.0, 17.0, 123.4, -300.0] {
            let cs = rotation_cos_sin(deg);
            let back = env_to_world(env_to_map(w, cs), cs);
            assert!((back - w).length() < 1e-15, "{deg}: {back}");
            // The angle itself, from the turned +z's azimuth.
            let z = env_to_world(DVec3::Z, cs);
            let angle = z.x.atan2(z.z).to_degrees();
            let want = (deg + 180.0f64).rem_euclid(360.0) - 180.0;
            assert!((angle - want).abs() < 1e-12, "{deg}: {angle}");
        }
    }
}
