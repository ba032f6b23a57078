//! Display transforms, the Rust twins of `shaders/inc/tonemap.glsl` (same
//! names): linear HDR radiance times the exposure `2^EV`, an operator, a
//! clamp to `[0, 1]` and the sRGB transfer function.

use super::layout::{TONEMAP_ACES_FIT, TONEMAP_LINEAR, TONEMAP_PBR_NEUTRAL, TONEMAP_REINHARD};
use std::fmt;
use std::str::FromStr;

/// A tone-mapping operator.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Tonemap {
    /// Khronos PBR Neutral (the glTF Sample Viewer's default).
    #[default]
    PbrNeutral,
    /// Narkowicz's fit of the ACES filmic curve.
    Aces,
    /// Reinhard, `c / (1 + c)` per channel.
    Reinhard,
    /// A clamp to `[0, 1]`.
    Linear,
}

/// Every operator name, for `--help` and errors.
pub const TONEMAP_NAMES: &str = "pbr-neutral, aces, reinhard, linear";

impl Tonemap {
    /// The shader's `TONEMAP_*` id.
    pub fn id(self) -> u32 {
        match self {
            Tonemap::PbrNeutral => TONEMAP_PBR_NEUTRAL,
            Tonemap::Aces => TONEMAP_ACES_FIT,
            Tonemap::Reinhard => TONEMAP_REINHARD,
            Tonemap::Linear => TONEMAP_LINEAR,
        }
    }
}

impl fmt::Display for Tonemap {
    fn fmt(&self, f: &mut fmt::Formatter) -> fmt::Result {
        f.write_str(match self {
            Tonemap::PbrNeutral => "pbr-neutral",
            Tonemap::Aces => "aces",
            Tonemap::Reinhard => "reinhard",
            Tonemap::Linear => "linear",
        })
    }
}

impl FromStr for Tonemap {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        Ok(match s {
            "pbr-neutral" => Tonemap::PbrNeutral,
            "aces" => Tonemap::Aces,
            "reinhard" => Tonemap::Reinhard,
            "linear" => Tonemap::Linear,
            _ => return Err(format!("unknown tonemap {s:?} (known: {TONEMAP_NAMES})")),
        })
    }
}

/// Khronos PBR Neutral, from its specification (KhronosGroup/ToneMapping,
/// PBR_Neutral/README.md): `F90 = 0.04`, `Ks = 0.8 - F90`, `Kd = 0.15`.
pub fn tonemap_pbr_neutral(c: [f64; 3]) -> [f64; 3] {
    const F90: f64 = 0.04;
    const KS: f64 = 0.8 - F90;
    const KD: f64 = 0.15;
    let x = c[0].min(c[1]).min(c[2]);
    let f = if x <= 2.0 * F90 {
        x - x * x / (4.0 * F90)
    } else {
        F90
    };
    let c = c.map(|v| v - f);
    let p = c[0].max(c[1]).max(c[2]);
    if p <= KS {
        return c;
    }
    let pn = 1.0 - (1.0 - KS) * (1.0 - KS) / (p + 1.0 - 2.0 * KS);
    let g = 1.0 / (KD * (p - pn) + 1.0);
    c.map(|v| v * (pn / p) * g + pn * (1.0 - g))
}

/// Narkowicz's ACES filmic fit, per channel, clamped to `[0, 1]`.
pub fn tonemap_aces_fit(c: [f64; 3]) -> [f64; 3] {
    c.map(|v| (v * (2.51 * v + 0.03) / (v * (2.43 * v + 0.59) + 0.14)).clamp(0.0, 1.0))
}

/// Reinhard, `c / (1 + c)` per channel.
pub fn tonemap_reinhard(c: [f64; 3]) -> [f64; 3] {
    c.map(|v| v / (1.0 + v))
}

/// The sRGB transfer function of a value in `[0, 1]`.
pub fn srgb_encode(c: f64) -> f64 {
    if c <= 0.0031308 {
        12.92 * c
    } else {
        1.055 * c.powf(1.0 / 2.4) - 0.055
    }
}

/// The whole display transform of `c` with exposure scale `exposure`
/// (`2^EV`): sRGB-encoded values in `[0, 1]`.
pub fn display_transform(c: [f64; 3], exposure: f64, op: Tonemap) -> [f64; 3] {
    let c = c.map(|v| (v * exposure).max(0.0));
    let c = match op {
        Tonemap::PbrNeutral => tonemap_pbr_neutral(c),
        Tonemap::Aces => tonemap_aces_fit(c),
        Tonemap::Reinhard => tonemap_reinhard(c),
        Tonemap::Linear => c,
    };
    c.map(|v| srgb_encode(v.clamp(0.0, 1.0)))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pbr_neutral_passes_mid_tones_and_compresses_highlights() {
        // Below the compression start only the F90 offset is removed.
        let mid = tonemap_pbr_neutral([0.5, 0.3, 0.2]);
        for (o, i) in mid.iter().zip([0.5, 0.3, 0.2]) {
            assert!((o - (i - 0.04)).abs() < 1e-15);
        }
        // Black stays black, and the offset is continuous at x = 2 F90.
        assert_eq!(tonemap_pbr_neutral([0.0; 3]), [0.0; 3]);
        let below = tonemap_pbr_neutral([0.08 - 1e-9; 3])[0];
        let above = tonemap_pbr_neutral([0.08 + 1e-9; 3])[0];
        assert!((below - above).abs() < 1e-8);
        // Highlights approach but never reach 1, monotonically.
        let mut last = 0.0;
        for k in 0..60 {
            let v = tonemap_pbr_neutral([0.7 * 1.3f64.powi(k); 3])[0];
            assert!(v > last && v < 1.0, "{k}: {v}");
            last = v;
        }
    }

    #[test]
    fn aces_fit_and_reinhard_known_values() {
        assert_eq!(tonemap_aces_fit([0.0; 3]), [0.0; 3]);
        // 2.51/2.43 > 1: large inputs clamp to 1.
        assert_eq!(tonemap_aces_fit([1e6; 3]), [1.0; 3]);
        let v = tonemap_aces_fit([1.0; 3])[0];
        assert!((v - 2.54 / 3.16).abs() < 1e-15);
        assert_eq!(tonemap_reinhard([1.0, 3.0, 0.0]), [0.5, 0.75, 0.0]);
    }

    #[test]
    fn srgb_is_continuous_and_maps_the_unit_interval_onto_itself() {
        assert_eq!(srgb_encode(0.0), 0.0);
        assert!((srgb_encode(1.0) - 1.0).abs() < 1e-12);
        let t = 0.0031308;
        assert!((srgb_encode(t - 1e-12) - srgb_encode(t + 1e-12)).abs() < 1e-7);
    }

    #[test]
    fn names_round_trip() {
        for t in [
            Tonemap::PbrNeutral,
            Tonemap::Aces,
            Tonemap::Reinhard,
            Tonemap::Linear,
        ] {
            assert_eq!(t.to_string().parse::<Tonemap>(), Ok(t));
        }
        assert!("agx".parse::<Tonemap>().is_err());
    }
}
