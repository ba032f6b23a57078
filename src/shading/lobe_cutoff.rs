//! Where the lobe integral `S` of a rectangle light is negligible, from the
//! geometry alone (docs/math.md section 4.2): the shader's `phong_exact`
//! returns 0 there instead of running Arvo's recurrence, whose cost is
//! linear in `s` (5000 steps an edge at the mirror limit `s = 10^4`) and
//! whose f32 sum leaves a residue of about 1e-5 of the light's peak where
//! the true `S` is 1e-20 and less. The f64 `phong_exact` stays exact: it is
//! the oracle this cut-off is checked against.

use crate::geometry::real::{Real, V3};

/// The fraction of its largest value for the light below which `S` is
/// taken as 0: far below what f32's recurrence resolves there.
pub const PHONG_NEGLIGIBLE: f64 = 1e-6;

/// The angle the shader takes off `theta - alpha` for its own f32 error in
/// `theta` (about `1e-7 / sin theta`), rad.
pub const NEGLIGIBLE_MARGIN: f64 = 1e-4;

/// Whether `S/I` of the light with corner `rel` relative to the point and
/// edges `e1`, `e2`, about the unit reflection `r` at integer shininess
/// `s`, is at most [`PHONG_NEGLIGIBLE`] of the largest it could be. Every
/// direction to the light lies within `alpha = asin(rho/d)` of its
/// centre's direction `w` (`rho` half the longer diagonal, `d` the
/// centre's distance), so with `theta` the angle from `r` to `w`, `r.x <=
/// cos(theta - alpha)` over the light and `S <= Omega cos^s(theta -
/// alpha)`, `Omega = 4 pi sin^2(alpha/2)` the cone's solid angle; and `S <=
/// min(Omega, 2 pi/(s + 1))` wherever the lobe points. Beyond `theta -
/// alpha = pi/2` no direction to the light is in the lobe, and `S = 0`.
/// Never for a point within `rho` of the centre. Twin of the shader's
/// `phong_negligible` (`shaders/inc/area_phong.glsl`).
pub fn phong_negligible<T: Real>(rel: V3<T>, e1: V3<T>, e2: V3<T>, r: V3<T>, s: u32) -> bool {
    let half = T::c(0.5);
    let c = rel + (e1 + e2) * half;
    let d = c.length();
    let rho = half * (e1 + e2).length().max((e1 - e2).length());
    if !(rho < T::c(0.999) * d) {
        return false;
    }
    let alpha = (rho / d).asin();
    let theta = (r.dot(c) / d).max(-T::one()).min(T::one()).acos();
    let x = theta - alpha - T::c(NEGLIGIBLE_MARGIN);
    if !(x > T::zero()) {
        return false;
    }
    if x >= T::c(std::f64::consts::FRAC_PI_2) {
        return true;
    }
    let sin_half = (half * alpha).sin();
    let omega = T::c(4.0 * std::f64::consts::PI) * sin_half * sin_half;
    let peak = omega.min(T::c(std::f64::consts::TAU) / T::c(s as f64 + 1.0));
    T::c(s as f64) * x.cos().ln() + omega.ln() <= (T::c(PHONG_NEGLIGIBLE) * peak).ln()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::Rng;
    use crate::shading::area_phong::phong_exact;
    use glam::DVec3;

    #[test]
    fn a_negligible_lobe_integral_is_below_its_share_of_the_peak() {
        // Random lights (1 mm to 2 m, at 0.5 to 6 m), normals facing them,
        // reflections at random, s from 24 to 10^4: wherever the cut-off
        // says negligible, the f64 exact S/I is at most 1e-6 of
        // min(Omega, 2 pi/(s + 1))/A, the largest this light could give.
        // And it cuts often at s = 10^4 (it is meant to pay there).
        let mut rng = Rng::new(4242);
        let (mut cut, mut cut_sharp, mut worst) = (0, 0, 0f64);
        for k in 0..3000 {
            let s = [24u32, 200, 1000, 10000][k % 4];
            let side = 10f64.powf(rng.range(-3.0, 0.3));
            let centre = rng.unit_vector() * rng.range(0.5, 6.0);
            let e1 = rng.unit_vector() * side * rng.range(0.3, 1.0);
            let e2 = e1.cross(rng.unit_vector()).normalize() * side * rng.range(0.3, 1.0);
            let corner = centre - 0.5 * (e1 + e2);
            let Ok(light) = crate::shading::Emitter::new(corner, e1, e2, [1.0; 3]) else {
                continue;
            };
            // The light faces the point (its emitting side toward the origin).
            let light = if light.normal().dot(-centre) > 0.0 {
                light
            } else {
                crate::shading::Emitter::new(corner, e2, e1, [1.0; 3]).unwrap()
            };
            let g = light.geom::<f64>();
            let n = {
                let v = rng.unit_vector();
                if v.dot(centre) > 0.0 { v } else { -v }
            };
            let r = rng.unit_vector();
            let (e1, e2): (V3<f64>, V3<f64>) =
                (V3::from_d(light.edge1()), V3::from_d(light.edge2()));
            if !phong_negligible::<f64>(V3::from_d(light.corner()), e1, e2, V3::from_d(r), s) {
                continue;
            }
            cut += 1;
            cut_sharp += (s == 10000) as usize;
            let rho = 0.5
                * (light.edge1() + light.edge2())
                    .length()
                    .max((light.edge1() - light.edge2()).length());
            let alpha = (rho / centre.length()).asin();
            let omega = 4.0 * std::f64::consts::PI * (0.5 * alpha).sin().powi(2);
            let peak = omega.min(std::f64::consts::TAU / (s as f64 + 1.0)) / light.area();
            let exact = phong_exact(&g, V3::from_d(DVec3::ZERO), V3::from_d(n), V3::from_d(r), s);
            worst = worst.max(exact / peak);
            assert!(
                exact <= PHONG_NEGLIGIBLE * peak,
                "case {k}: {exact:e} of {peak:e}"
            );
        }
        eprintln!("cut {cut} ({cut_sharp} at s = 1e4), worst {worst:e} of the peak");
        assert!(cut > 500 && cut_sharp > 300, "{cut} {cut_sharp}");
    }
}
