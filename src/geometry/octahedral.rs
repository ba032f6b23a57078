//! Octahedral unit-vector encoding, the G-buffer's normal format (two
//! signed 16-bit values; Cigolle et al. 2014). Twins of
//! `shaders/inc/octahedral.glsl`; [`snorm16`] is the storage rounding.

use glam::{DVec2, DVec3};

fn sign(v: DVec2) -> DVec2 {
    DVec2::new(
        if v.x >= 0.0 { 1.0 } else { -1.0 },
        if v.y >= 0.0 { 1.0 } else { -1.0 },
    )
}

/// Unit `n` to `[-1, 1]^2`.
pub fn oct_encode(n: DVec3) -> DVec2 {
    let p = DVec2::new(n.x, n.y) / (n.x.abs() + n.y.abs() + n.z.abs());
    if n.z >= 0.0 {
        p
    } else {
        (DVec2::ONE - DVec2::new(p.y.abs(), p.x.abs())) * sign(p)
    }
}

/// `[-1, 1]^2` to a unit vector.
pub fn oct_decode(e: DVec2) -> DVec3 {
    let mut n = DVec3::new(e.x, e.y, 1.0 - e.x.abs() - e.y.abs());
    if n.z < 0.0 {
        let xy = (DVec2::ONE - DVec2::new(n.y.abs(), n.x.abs())) * sign(DVec2::new(n.x, n.y));
        n.x = xy.x;
        n.y = xy.y;
    }
    n.normalize()
}

/// What a 16-bit `SNORM` texel channel holds for `v` (round to nearest of
/// `k/32767`, clamped to `[-1, 1]`).
pub fn snorm16(v: f64) -> f64 {
    (v.clamp(-1.0, 1.0) * 32767.0).round() / 32767.0
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::Rng;

    #[test]
    fn round_trip_within_the_16_bit_resolution() {
        // Exact without quantisation (1e-15). After snorm16 the error is the
        // rounding of each coordinate (half of 1/32767) mapped through the
        // fold, whose stretch peaks near the octahedron's equator: measured
        // worst over 200 000 random normals 6.3e-5 rad (0.0036 degrees);
        // asserted 7e-5.
        // Axes are exact.
        let mut rng = Rng::new(3);
        let mut worst = 0.0f64;
        for _ in 0..200_000 {
            let n = rng.unit_vector();
            let e = oct_encode(n);
            assert!((oct_decode(e) - n).length() < 1e-15, "{n}");
            let q = DVec2::new(snorm16(e.x), snorm16(e.y));
            let angle = oct_decode(q).dot(n).clamp(-1.0, 1.0).acos();
            worst = worst.max(angle);
        }
        assert!(worst < 7e-5, "{worst:e}");
        for n in [
            DVec3::X,
            DVec3::NEG_X,
            DVec3::Y,
            DVec3::NEG_Y,
            DVec3::Z,
            DVec3::NEG_Z,
        ] {
            let e = oct_encode(n);
            assert_eq!(oct_decode(DVec2::new(snorm16(e.x), snorm16(e.y))), n);
        }
    }
}
