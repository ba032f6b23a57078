//! `--denoise`: whether and how the ray-traced mode's ratio is filtered
//! over neighbouring pixels (docs/math.md section 12.4). The filter, its
//! pass and its twins are `crate::render::denoise`.

use std::fmt;
use std::str::FromStr;

/// Whether and how the ratio of ray-traced shadows is filtered.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default)]
pub enum Denoise {
    /// Each pixel keeps its own ratio (the estimator as it is).
    #[default]
    Off,
    /// `K` levels of the a-trous filter, taps up to `2^(K-1)` pixels apart
    /// (a footprint `4 (2^K - 1) + 1` pixels wide).
    Atrous(u32),
}

/// The most levels it takes (`shaders/layout.txt`'s `DENOISE_MAX_LEVELS`:
/// the denoiser's sets, asserted equal where they are made).
pub const DENOISE_MAX_LEVELS: u32 = 5;

impl Denoise {
    /// `on`: the levels `render` and `view` filter with by default
    /// (docs/results.md, "Denoising the ratio": why two).
    pub const ON: Denoise = Denoise::Atrous(2);

    /// The filter's levels (0: off).
    pub fn levels(self) -> u32 {
        match self {
            Denoise::Off => 0,
            Denoise::Atrous(k) => k,
        }
    }
}

impl fmt::Display for Denoise {
    fn fmt(&self, f: &mut fmt::Formatter) -> fmt::Result {
        match self {
            Denoise::Off => f.write_str("off"),
            Denoise::Atrous(k) => write!(f, "atrous:{k}"),
        }
    }
}

impl FromStr for Denoise {
    type Err = String;
    fn from_str(s: &str) -> Result<Denoise, String> {
        let bad = || {
            format!(
                "denoise \"{s}\": expected off, on (atrous:{}) or atrous:K, K in 1..={DENOISE_MAX_LEVELS}",
                Denoise::ON.levels()
            )
        };
        match s {
            "off" => Ok(Denoise::Off),
            "on" => Ok(Denoise::ON),
            _ => {
                let k: u32 = s
                    .strip_prefix("atrous:")
                    .and_then(|k| k.parse().ok())
                    .ok_or_else(bad)?;
                if (1..=DENOISE_MAX_LEVELS).contains(&k) {
                    Ok(Denoise::Atrous(k))
                } else {
                    Err(bad())
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_setting_parses_and_prints_itself() {
        for (s, d) in [
            ("off", Denoise::Off),
            ("on", Denoise::ON),
            ("atrous:1", Denoise::Atrous(1)),
            ("atrous:5", Denoise::Atrous(5)),
        ] {
            assert_eq!(s.parse::<Denoise>(), Ok(d));
        }
        assert_eq!(Denoise::ON.to_string().parse::<Denoise>(), Ok(Denoise::ON));
        for bad in ["atrous:0", "atrous:6", "atrous", "yes", ""] {
            let e = bad.parse::<Denoise>().unwrap_err();
            assert!(e.contains("expected off, on"), "{e}");
        }
    }
}
