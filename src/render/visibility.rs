//! The ray-traced shadow mode's frame setting ([`Shadows`]; docs/math.md
//! section 12). Its CPU twins and the exact shadowed reference are
//! [`crate::reference::visibility`]'s.

use std::fmt;
use std::str::FromStr;

/// Samples per light of `rt` when no count is given.
pub const DEFAULT_RT_SAMPLES: u32 = 16;
/// The most samples per light `rt:N` takes.
pub const MAX_RT_SAMPLES: u32 = 4096;

/// How a frame shadows its lights.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Shadows {
    /// Unshadowed: the closed forms alone.
    Off,
    /// Percentage-closer soft shadows from distance cubes (section 12.1).
    Pcss,
    /// `N` ray-traced samples per light and pixel by the ratio estimator
    /// (section 12.2).
    Rt(u32),
}

impl Shadows {
    /// The `SHADOWS` define's value (`SHADOW_*` in shaders/layout.txt).
    pub fn mode(self) -> u32 {
        use super::layout::{SHADOW_OFF, SHADOW_PCSS, SHADOW_RT};
        match self {
            Shadows::Off => SHADOW_OFF,
            Shadows::Pcss => SHADOW_PCSS,
            Shadows::Rt(_) => SHADOW_RT,
        }
    }

    pub fn is_on(self) -> bool {
        self != Shadows::Off
    }
}

/// Ray-traced shadows read the map's importance table (environment rays
/// draw from it); the other modes read no frame data.
impl crate::technique::data::FrameData for Shadows {
    fn slots(&self) -> &'static [crate::methods::DataSlot] {
        match self {
            Shadows::Rt(_) => &[crate::methods::table::DATA_ENV_SAMPLER],
            Shadows::Off | Shadows::Pcss => &[],
        }
    }
    fn slot_data(
        &self,
        _: crate::methods::DataSlot,
        env: Option<&crate::env::Environment>,
    ) -> Result<Option<Vec<[f32; 4]>>, crate::env::EnvError> {
        Ok(env.map(|e| crate::env::importance::EnvSampler::new(&e.cube).gpu_data()))
    }
    /// The table depends on the map alone, not on the sample count.
    fn data_key(&self) -> String {
        "rt".to_string()
    }
}

impl fmt::Display for Shadows {
    fn fmt(&self, f: &mut fmt::Formatter) -> fmt::Result {
        match self {
            Shadows::Off => write!(f, "off"),
            Shadows::Pcss => write!(f, "pcss"),
            Shadows::Rt(n) => write!(f, "rt:{n}"),
        }
    }
}

impl FromStr for Shadows {
    type Err = String;
    /// `off`, `pcss`, `rt` ([`DEFAULT_RT_SAMPLES`]) or `rt:N`, `N` in
    /// `1..=4096`.
    fn from_str(s: &str) -> Result<Shadows, String> {
        match s {
            "off" => return Ok(Shadows::Off),
            "pcss" => return Ok(Shadows::Pcss),
            "rt" => return Ok(Shadows::Rt(DEFAULT_RT_SAMPLES)),
            _ => {}
        }
        let bad = || {
            format!(
                "shadows \"{s}\": expected off, pcss, rt or rt:N with N in 1..={MAX_RT_SAMPLES}"
            )
        };
        let n: u32 = s
            .strip_prefix("rt:")
            .ok_or_else(bad)?
            .parse()
            .map_err(|_| bad())?;
        if !(1..=MAX_RT_SAMPLES).contains(&n) {
            return Err(bad());
        }
        Ok(Shadows::Rt(n))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shadows_parse_and_print() {
        for (s, v) in [
            ("off", Shadows::Off),
            ("pcss", Shadows::Pcss),
            ("rt", Shadows::Rt(DEFAULT_RT_SAMPLES)),
            ("rt:1", Shadows::Rt(1)),
            ("rt:4096", Shadows::Rt(4096)),
        ] {
            assert_eq!(s.parse::<Shadows>(), Ok(v));
        }
        assert_eq!(Shadows::Rt(64).to_string(), "rt:64");
        for bad in ["on", "rt:0", "rt:4097", "rt:x", "rt:", "RT:4"] {
            let e = bad.parse::<Shadows>().unwrap_err();
            assert!(e.contains("expected off, pcss, rt or rt:N"), "{bad}: {e}");
        }
    }
}
