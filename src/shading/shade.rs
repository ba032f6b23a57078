//! The composition of a pixel's outgoing radiance (docs/math.md section 9),
//! the CPU twin of `shaders/lighting.frag`'s last line:
//!
//! ```text
//! Lo = emission + albedo/pi (E_area + ao k_env E_env)
//!      + specular ((s + 1)/(2 pi) S_area + ao k_env (s' + 1)/(2 pi) S_env)
//! ```
//!
//! with `s'` the shininess at which the glossy environment's `S_env` is
//! taken (rounded, clamped to `MAX_SHININESS`: docs/math.md section 14).
//!
//! (Which method supplies `E` for each area method is its technique's
//! E pairing, `crate::technique::AreaMethod::irradiance_method`.)

use crate::shading::env_phong::lobe_exponent;
use std::f64::consts::PI;

/// A surface point's material, as the G-buffer holds it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SurfaceMaterial {
    pub albedo: [f64; 3],
    pub specular: [f64; 3],
    pub shininess: f64,
    /// Ambient occlusion, scaling environment light only (1: none).
    pub occlusion: f64,
    pub emission: [f64; 3],
}

/// What lights a point: irradiance from area and point lights, the lobe
/// integral from the same, and the environment's irradiance with its scale.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Incident {
    pub e_area: [f64; 3],
    pub s_area: [f64; 3],
    pub e_env: [f64; 3],
    /// The glossy environment's lobe integral at the shininess
    /// [`lobe_exponent`] gives.
    pub s_env: [f64; 3],
    pub env_intensity: f64,
}

/// `Lo` of docs/math.md section 9.
pub fn shade(m: &SurfaceMaterial, l: &Incident) -> [f64; 3] {
    let env_norm = (lobe_exponent(m.shininess) as f64 + 1.0) / (2.0 * PI);
    std::array::from_fn(|c| {
        m.emission[c]
            + m.albedo[c] / PI * (l.e_area[c] + m.occlusion * l.env_intensity * l.e_env[c])
            + m.specular[c]
                * ((m.shininess + 1.0) / (2.0 * PI) * l.s_area[c]
                    + m.occlusion * l.env_intensity * env_norm * l.s_env[c])
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_white_lambertian_point_under_a_white_furnace_reflects_its_radiance() {
        // E_env = pi L for a uniform environment L: Lo = albedo L.
        let m = SurfaceMaterial {
            albedo: [0.5, 0.25, 1.0],
            specular: [0.0; 3],
            shininess: 0.0,
            occlusion: 1.0,
            emission: [0.0; 3],
        };
        let lo = shade(
            &m,
            &Incident {
                e_env: [PI * 2.0; 3],
                env_intensity: 1.0,
                ..Default::default()
            },
        );
        for c in 0..3 {
            assert!((lo[c] - 2.0 * m.albedo[c]).abs() < 1e-15);
        }
    }

    #[test]
    fn the_lobe_is_normalised() {
        // A lobe integral S = 2 pi/(s + 1) (the whole lobe inside unit
        // radiance) reflects exactly the specular colour.
        let s = 24.0;
        let m = SurfaceMaterial {
            albedo: [0.0; 3],
            specular: [0.04; 3],
            shininess: s,
            occlusion: 1.0,
            emission: [0.0; 3],
        };
        let lo = shade(
            &m,
            &Incident {
                s_area: [2.0 * PI / (s + 1.0); 3],
                ..Default::default()
            },
        );
        assert!((lo[0] - 0.04).abs() < 1e-15);
    }
}
