//! A procedural daylight sky (docs/math.md section 18): the sky dome of
//! Preetham, Shirley and Smits 1999, "A Practical Analytic Model for
//! Daylight" (the Perez distribution with the turbidity-linear
//! coefficients and zenith values of its Appendix 2), and the sun as a disc
//! attenuated by the Rayleigh and aerosol terms of its Appendix 1. Units
//! are the model's: luminance in kcd/m^2, as linear sRGB (a white of
//! luminance `Y` is `(Y, Y, Y)`).
//!
//! Frame: `+y` up, `+x` east, `+z` south (right-handed, as Mitsuba's
//! `sky`), so the noon sun of the northern hemisphere is toward `+z`. Below the horizon
//! the sky is black (Mitsuba's default, `extend = false`). The sun's
//! position is that of local apparent solar time: noon is when the sun
//! crosses the meridian (no longitude, time zone or equation of time).

use super::cubemap::{Cubemap, texel_of};
use glam::DVec3;
use std::f64::consts::PI;

/// The sun's angular radius (rad): 0.2666 degrees, its mean apparent
/// semi-diameter.
pub const SUN_RADIUS: f64 = 4.653e-3;
/// The solar illuminance outside the atmosphere at the mean Earth-Sun
/// distance, klx: the solar constant of 1361 W/m^2 at a luminous
/// efficacy of 94 lm/W gives 128 klx (the figure of Darula, Kittler and
/// Gueymard 2005 is 133.8 klx; the spread is the efficacy assumed).
pub const SUN_ILLUMINANCE_KLX: f64 = 128.0;
/// Turbidities accepted. The model was fitted for about 2 to 6 (its
/// authors'); above 10 its chromaticities leave the measured range, and
/// below 2 the Perez `B` of luminance nears 0 (at `T = 1.2` the horizon
/// would not darken).
pub const TURBIDITY_RANGE: (f64, f64) = (2.0, 10.0);
/// The wavelengths (um) at which the sun's transmittance is taken for the
/// red, green and blue channels: the dominant wavelengths of the sRGB
/// primaries.
pub const CHANNEL_WAVELENGTHS: [f64; 3] = [0.611, 0.549, 0.464];
/// Points the sun's disc is deposited by (golden-angle spiral, equal area
/// each): its flux is exact whatever the count; the count sets how well
/// its split between cube texels follows the disc.
const SUN_POINTS: usize = 256;
/// Sub-texel samples a side the dome is averaged over in each cube texel
/// (midpoint rule; `tests/sky.rs` measures the error against 4 times as
/// many).
pub const DOME_SAMPLES: usize = 4;

/// A daylight sky: when, where and how hazy.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sky {
    /// Local apparent solar time, hours (12 = solar noon).
    pub hour: f64,
    /// Atmospheric turbidity `T` (1 = pure air; 2 very clear; 3 clear).
    pub turbidity: f64,
    /// Observer's latitude, degrees (north positive).
    pub latitude_deg: f64,
    /// Day of the year, 1..=365.
    pub day: u32,
}

impl Eq for Sky {}

impl std::hash::Hash for Sky {
    fn hash<H: std::hash::Hasher>(&self, h: &mut H) {
        for v in [self.hour, self.turbidity, self.latitude_deg] {
            v.to_bits().hash(h);
        }
        self.day.hash(h);
    }
}

impl std::fmt::Display for Sky {
    fn fmt(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
        write!(
            f,
            "sky at {}h (turbidity {}, latitude {}, day {})",
            self.hour, self.turbidity, self.latitude_deg, self.day
        )
    }
}

impl Sky {
    /// A sky, checked: finite values in range, and the sun above the
    /// horizon (the model is of daylight only).
    pub fn new(hour: f64, turbidity: f64, latitude_deg: f64, day: u32) -> Result<Sky, String> {
        if !(hour.is_finite() && (0.0..=24.0).contains(&hour)) {
            return Err(format!("hour {hour}: must be 0..=24"));
        }
        let (t0, t1) = TURBIDITY_RANGE;
        if !(turbidity.is_finite() && (t0..=t1).contains(&turbidity)) {
            return Err(format!(
                "turbidity {turbidity}: must be {t0}..={t1} (the model is fitted for about 2 to 6)"
            ));
        }
        if !(latitude_deg.is_finite() && latitude_deg.abs() <= 90.0) {
            return Err(format!("latitude {latitude_deg}: must be -90..=90"));
        }
        if !(1..=365).contains(&day) {
            return Err(format!("day {day}: must be 1..=365"));
        }
        // `+ 0.0` makes -0 +0, so that equal skies have equal bits (Hash).
        let sky = Sky {
            hour: hour + 0.0,
            turbidity,
            latitude_deg: latitude_deg + 0.0,
            day,
        };
        let elevation = sky.sun_direction().y.asin().to_degrees();
        if elevation < 0.0 {
            return Err(format!(
                "the sun is {:.1} degrees below the horizon at {hour}h on day {day} at latitude \
                 {latitude_deg}: the daylight model has no night sky",
                -elevation
            ));
        }
        Ok(sky)
    }

    /// The text the sky is cached by: every parameter, bit for bit, and
    /// the model's version.
    pub fn key(&self) -> String {
        format!(
            "preetham-1999-v2 hour={:016x} turbidity={:016x} latitude={:016x} day={}",
            self.hour.to_bits(),
            self.turbidity.to_bits(),
            self.latitude_deg.to_bits(),
            self.day
        )
    }

    /// The solar declination (rad), Preetham et al.'s Appendix A.6 fit:
    /// `0.4093 sin(2 pi (J - 81) / 368)`.
    pub fn declination(&self) -> f64 {
        0.4093 * (2.0 * PI * (self.day as f64 - 81.0) / 368.0).sin()
    }

    /// The unit direction to the sun's centre. With hour angle
    /// `h = pi (hour - 12) / 12` (west positive), the sun is
    /// `sin d P + cos d (cos h Q + sin h W)`, `P` the celestial pole
    /// `(0, sin l, -cos l)` (north is `-z`), `Q` the meridian's equator
    /// point `(0, cos l, sin l)` and `W = -x` west.
    pub fn sun_direction(&self) -> DVec3 {
        let (d, l) = (self.declination(), self.latitude_deg.to_radians());
        let h = PI * (self.hour - 12.0) / 12.0;
        DVec3::new(
            -d.cos() * h.sin(),
            d.sin() * l.sin() + d.cos() * h.cos() * l.cos(),
            -d.sin() * l.cos() + d.cos() * h.cos() * l.sin(),
        )
    }

    /// The dome's coefficients for this sun.
    pub fn dome(&self) -> Dome {
        Dome::new(self.turbidity, self.sun_direction())
    }

    /// The sun disc's radiance (kcd/m^2, linear sRGB): the extraterrestrial
    /// luminance `SUN_ILLUMINANCE_KLX / Omega_sun`, taken as white, times
    /// the Rayleigh and aerosol transmittance at [`CHANNEL_WAVELENGTHS`].
    pub fn sun_radiance(&self) -> [f64; 3] {
        let theta_s = self.sun_direction().y.clamp(-1.0, 1.0).acos();
        let l0 = SUN_ILLUMINANCE_KLX / sun_solid_angle();
        CHANNEL_WAVELENGTHS.map(|w| l0 * sun_transmittance(self.turbidity, theta_s, w))
    }

    /// The sky as an `m`-sized cubemap: each texel the dome's mean over
    /// it (by [`DOME_SAMPLES`]^2 solid-angle-weighted samples), plus the
    /// sun's flux `L_sun Omega_sun` over the texels its disc covers,
    /// exactly (each texel's share over its solid angle).
    pub fn cubemap(&self, m: usize) -> Cubemap {
        let dome = self.dome();
        let texels = super::cubemap::box_filter(m, DOME_SAMPLES, |d| dome.radiance(d));
        let mut cube = Cubemap::from_texels(m, texels);
        let flux = self
            .sun_radiance()
            .map(|l| l * sun_solid_angle() / SUN_POINTS as f64);
        for d in sun_disc_points(dome.sun) {
            let i = texel_of(m, d);
            let omega = cube.solid_angle[i];
            for c in 0..3 {
                cube.texels[i][c] += flux[c] / omega;
            }
        }
        cube
    }
}

/// The sun's solid angle, `2 pi (1 - cos SUN_RADIUS)`.
pub fn sun_solid_angle() -> f64 {
    2.0 * PI * (1.0 - SUN_RADIUS.cos())
}

/// [`SUN_POINTS`] directions over the sun's disc about `sun`, each
/// standing for an equal part of its solid angle (a golden-angle spiral in
/// `1 - cos r`).
fn sun_disc_points(sun: DVec3) -> impl Iterator<Item = DVec3> {
    let (t1, t2) = sun.any_orthonormal_pair();
    let golden = PI * (3.0 - 5f64.sqrt());
    let one_minus_cos = 1.0 - SUN_RADIUS.cos();
    (0..SUN_POINTS).map(move |k| {
        let cos_r = 1.0 - one_minus_cos * (k as f64 + 0.5) / SUN_POINTS as f64;
        let sin_r = (1.0 - cos_r * cos_r).max(0.0).sqrt();
        let phi = golden * k as f64;
        cos_r * sun + sin_r * (phi.cos() * t1 + phi.sin() * t2)
    })
}

/// The Perez coefficients `A..E` of `Y`, `x` and `y` at turbidity `t`
/// (Preetham et al. 1999, Appendix 2).
pub fn perez_coefficients(t: f64) -> [[f64; 5]; 3] {
    [
        [
            0.1787 * t - 1.4630,
            -0.3554 * t + 0.4275,
            -0.0227 * t + 5.3251,
            0.1206 * t - 2.5771,
            -0.0670 * t + 0.3703,
        ],
        [
            -0.0193 * t - 0.2592,
            -0.0665 * t + 0.0008,
            -0.0004 * t + 0.2125,
            -0.0641 * t - 0.8989,
            -0.0033 * t + 0.0452,
        ],
        [
            -0.0167 * t - 0.2608,
            -0.0950 * t + 0.0092,
            -0.0079 * t + 0.2102,
            -0.0441 * t - 1.6537,
            -0.0109 * t + 0.0529,
        ],
    ]
}

/// The Perez distribution `(1 + A e^{B / cos theta}) (1 + C e^{D gamma} +
/// E cos^2 gamma)` at view zenith angle `theta` and angle `gamma` to the
/// sun.
pub fn perez(c: &[f64; 5], cos_theta: f64, gamma: f64) -> f64 {
    let [a, b, cc, d, e] = *c;
    (1.0 + a * (b / cos_theta).exp()) * (1.0 + cc * (d * gamma).exp() + e * gamma.cos().powi(2))
}

/// The zenith luminance (kcd/m^2), Appendix 2:
/// `(4.0453 T - 4.9710) tan chi - 0.2155 T + 2.4192`,
/// `chi = (4/9 - T/120)(pi - 2 theta_s)`.
pub fn zenith_luminance(t: f64, theta_s: f64) -> f64 {
    let chi = (4.0 / 9.0 - t / 120.0) * (PI - 2.0 * theta_s);
    (4.0453 * t - 4.9710) * chi.tan() - 0.2155 * t + 2.4192
}

/// The zenith chromaticity `(x, y)`, Appendix 2:
/// `[T^2 T 1] M [theta_s^3 theta_s^2 theta_s 1]^T`.
pub fn zenith_chromaticity(t: f64, theta_s: f64) -> [f64; 2] {
    const MX: [[f64; 4]; 3] = [
        [0.00166, -0.00375, 0.00209, 0.0],
        [-0.02903, 0.06377, -0.03202, 0.00394],
        [0.11693, -0.21196, 0.06052, 0.25886],
    ];
    const MY: [[f64; 4]; 3] = [
        [0.00275, -0.00610, 0.00317, 0.0],
        [-0.04214, 0.08970, -0.04153, 0.00516],
        [0.15346, -0.26756, 0.06670, 0.26688],
    ];
    let th = [theta_s.powi(3), theta_s.powi(2), theta_s, 1.0];
    let tt = [t * t, t, 1.0];
    let apply = |m: &[[f64; 4]; 3]| -> f64 {
        (0..3)
            .map(|r| tt[r] * (0..4).map(|c| m[r][c] * th[c]).sum::<f64>())
            .sum()
    };
    [apply(&MX), apply(&MY)]
}

/// The relative optical air mass at solar zenith angle `theta_s` (Kasten's
/// formula, as Appendix 1 gives it): `1 / (cos theta_s + 0.15 (93.885 -
/// theta_s in degrees)^-1.253)`; 36.5 at the horizon.
pub fn air_mass(theta_s: f64) -> f64 {
    1.0 / (theta_s.cos() + 0.15 * (93.885 - theta_s.to_degrees()).powf(-1.253))
}

/// The direct sun's transmittance at wavelength `lambda` (um) through
/// Rayleigh scattering, `exp(-0.008735 lambda^-4.08 m)`, and aerosols,
/// `exp(-beta lambda^-1.3 m)` with `beta = 0.04608 T - 0.04586`
/// (Appendix 1). Ozone, water vapour and mixed gases, which absorb a few
/// per cent in the visible at a high sun, are left out.
pub fn sun_transmittance(t: f64, theta_s: f64, lambda: f64) -> f64 {
    let m = air_mass(theta_s);
    let beta = 0.04608 * t - 0.04586;
    (-m * (0.008735 * lambda.powf(-4.08) + beta * lambda.powf(-1.3))).exp()
}

/// CIE `xyY` to linear sRGB (D65 white; IEC 61966-2-1's primaries, the
/// matrix to 7 digits as Lindbloom tabulates it), negative
/// channels (out of gamut) clamped to 0.
pub fn xyy_to_linear_srgb([x, y, big_y]: [f64; 3]) -> [f64; 3] {
    let (bx, bz) = (x * big_y / y, (1.0 - x - y).max(0.0) * big_y / y);
    [
        3.2404542 * bx - 1.5371385 * big_y - 0.4985314 * bz,
        -0.9692660 * bx + 1.8760108 * big_y + 0.0415560 * bz,
        0.0556434 * bx - 0.2040259 * big_y + 1.0572252 * bz,
    ]
    .map(|c| c.max(0.0))
}

/// The sky dome for one sun: the Perez coefficients and zenith values of
/// `Y`, `x`, `y`.
#[derive(Clone, Copy, Debug)]
pub struct Dome {
    pub perez: [[f64; 5]; 3],
    /// Zenith `Y` (kcd/m^2), `x`, `y`.
    pub zenith: [f64; 3],
    pub sun: DVec3,
    pub theta_s: f64,
}

impl Dome {
    /// The dome at turbidity `t` under the sun toward unit `sun`.
    pub fn new(t: f64, sun: DVec3) -> Dome {
        let theta_s = sun.y.clamp(-1.0, 1.0).acos();
        let [x, y] = zenith_chromaticity(t, theta_s);
        Dome {
            perez: perez_coefficients(t),
            zenith: [zenith_luminance(t, theta_s), x, y],
            sun,
            theta_s,
        }
    }

    /// `(Y, x, y)` toward unit `d`: each the zenith value times
    /// `F(theta, gamma) / F(0, theta_s)`; `None` at or below the horizon.
    pub fn yxy(&self, d: DVec3) -> Option<[f64; 3]> {
        if d.y <= 0.0 {
            return None;
        }
        let gamma = d.dot(self.sun).clamp(-1.0, 1.0).acos();
        Some(std::array::from_fn(|k| {
            self.zenith[k] * perez(&self.perez[k], d.y, gamma)
                / perez(&self.perez[k], 1.0, self.theta_s)
        }))
    }

    /// The dome's radiance toward unit `d` (kcd/m^2, linear sRGB; black
    /// below the horizon).
    pub fn radiance(&self, d: DVec3) -> [f64; 3] {
        self.yxy(d)
            .map_or([0.0; 3], |[big_y, x, y]| xyy_to_linear_srgb([x, y, big_y]))
    }
}
