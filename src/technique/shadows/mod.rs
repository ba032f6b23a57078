//! Shadow modes: what scales each light's closed forms (and, ray-traced,
//! the map's light) by a visibility in `[0, 1]` (docs/math.md section 12).
//! Each mode of the registry's `SHADOW_METHODS` is one [`ShadowTechnique`]
//! in its own file here; [`TECHNIQUES`] lists them and [`Shadows`] is the
//! handle, resolved in one place, [`Shadows::technique`]. Every mode's
//! reference is `exact-shadowed`, the shadowed references' visibility
//! (CPU only).
//! The GLSL is `shaders/inc/shadow.glsl` (PCSS) and
//! `shaders/inc/visibility.glsl` (rays), chosen by the `SHADOWS` define;
//! the f64 twins are `crate::render::shadow` and
//! `crate::reference::visibility`.

pub mod denoise;
mod exact;
mod off;
mod pcss;
mod rt;

use super::{data::FrameData, handle};
use crate::env::{EnvError, Environment};
use crate::methods::{self, DataSlot, Entry, SHADOW_METHODS};

/// One shadow mode: the Rust-side meaning of a `SHADOW_METHODS` row.
pub trait ShadowTechnique: Sync {
    /// Its registry name.
    fn name(&self) -> &'static str;
    /// The handle with parameter `param` (the ray count).
    fn method(&self, param: Option<usize>) -> Shadows;
    /// Whether it changes any light (`off` does not).
    fn shadows(&self) -> bool;
    /// Whether it is a Monte Carlo estimate, so that frames with new seeds
    /// average towards its expectation.
    fn is_monte_carlo(&self) -> bool {
        false
    }
    /// Whether the frame traces rays through the scene's BVH (it needs one
    /// built, and shadows the map's light too).
    fn traces_rays(&self) -> bool {
        false
    }
    /// Whether the frame renders a distance cube per shadowed light.
    fn renders_cubes(&self) -> bool {
        false
    }
    /// The data of a slot its registry row declares.
    fn slot_data(&self, _slot: DataSlot, _env: Option<&Environment>) -> Option<Vec<[f32; 4]>> {
        None
    }
}

/// Every shadow technique.
pub static TECHNIQUES: &[&dyn ShadowTechnique] = &[&off::Off, &pcss::Pcss, &rt::Rt, &exact::Exact];

/// The technique named `name`.
pub fn find(name: &str) -> Option<&'static dyn ShadowTechnique> {
    TECHNIQUES.iter().copied().find(|t| t.name() == name)
}

/// The technique of GPU mode `id` (a variant's `SHADOWS` value).
pub fn by_id(id: u32) -> &'static dyn ShadowTechnique {
    SHADOW_METHODS
        .iter()
        .filter(|e| e.gpu.is_some())
        .nth(id as usize)
        .and_then(|e| find(e.name))
        .expect("a variant's shadow mode is a GPU mode")
}

/// The frame without shadows: each light's closed form alone.
pub const UNSHADOWED: Shadows = Shadows::Off;

/// Every GPU mode, in table order, a mode with a ray count at each count
/// `counts` lists for its row (the registry's `timing`, `sweep` or
/// `report`).
pub fn gpu_modes(counts: fn(&Entry) -> &'static [usize]) -> Vec<Shadows> {
    SHADOW_METHODS
        .iter()
        .filter(|e| e.gpu.is_some())
        .filter_map(|e| Some((e, find(e.name)?)))
        .flat_map(|(e, t)| match e.param {
            Some(_) => counts(e).iter().map(|&n| t.method(Some(n))).collect(),
            None => vec![t.method(None)],
        })
        .collect()
}

/// How a frame shadows its lights (a shadow technique's handle).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Shadows {
    /// Unshadowed: the closed forms alone.
    Off,
    /// Percentage-closer soft shadows from distance cubes (section 12.1).
    Pcss,
    /// `N` ray-traced samples per light and pixel by the ratio estimator
    /// (section 12.2).
    Rt(u32),
    /// The shadowed references' visibility (CPU only).
    Exact,
}

impl Shadows {
    /// The technique this handle names: the one place a handle is matched.
    pub fn technique(self) -> &'static dyn ShadowTechnique {
        match self {
            Shadows::Off => &off::Off,
            Shadows::Pcss => &pcss::Pcss,
            Shadows::Rt(_) => &rt::Rt,
            Shadows::Exact => &exact::Exact,
        }
    }

    /// Its registry entry.
    pub fn entry(self) -> &'static Entry {
        methods::find(SHADOW_METHODS, self.technique().name())
            .expect("every technique is registered")
    }

    /// Its parameter (the ray count of `rt:N`).
    pub fn param(self) -> Option<usize> {
        match self {
            Shadows::Rt(n) => Some(n as usize),
            Shadows::Off | Shadows::Pcss | Shadows::Exact => None,
        }
    }

    /// The mode of a moving preview frame (the motion tier): one ray a
    /// light and pixel for `rt:N`, the others as they are. This is not
    /// within an error level: one ray's estimate is noisy (the denoiser
    /// filters it), and the still view, which keeps `rt:N` and adds its
    /// frames up, converges as before.
    pub fn for_motion(self) -> Shadows {
        match self {
            Shadows::Rt(_) => Shadows::Rt(1),
            m => m,
        }
    }

    /// Its reference: the exact visibility (every mode's).
    pub fn reference(self) -> Shadows {
        Shadows::Exact
    }

    /// The `SHADOWS` define's value (its id among the GPU modes), or an
    /// error for a CPU-only mode.
    pub fn mode(self) -> Result<u32, String> {
        methods::gpu_id(SHADOW_METHODS, self.entry().name)
            .ok_or_else(|| format!("shadows {self} are CPU-only (the references' visibility)"))
    }

    /// Whether it changes any light.
    pub fn is_on(self) -> bool {
        self.technique().shadows()
    }

    /// Whether it is a Monte Carlo estimate ([`ShadowTechnique::is_monte_carlo`]).
    pub fn is_monte_carlo(self) -> bool {
        self.technique().is_monte_carlo()
    }

    /// None: a visibility takes no shininess.
    pub fn integer_shininess_max(self) -> Option<f64> {
        None
    }

    /// None: the stiff sweep measures the light methods, not visibility.
    pub fn stiff_bounds(self) -> &'static [crate::technique::bounds::StiffBound] {
        &[]
    }

    /// The rays per light and pixel the shader traces (0: none).
    pub fn rays(self) -> u32 {
        self.param().unwrap_or(0) as u32
    }

    /// A `render`/`view --shadows` value: a GPU mode by name (`rt` alone is
    /// `rt:16`).
    pub fn parse_frame(s: &str) -> Result<Shadows, String> {
        handle::parse(s, true).map_err(|e| match handle::parse::<Shadows>(s, false) {
            Ok(m) if m.entry().gpu.is_none() => format!(
                "shadows {m}: the references' visibility, CPU only (render --error-vs exact uses it)"
            ),
            _ => e,
        })
    }
}

handle::kind_handle!(
    Shadows,
    SHADOW_METHODS,
    "shadow mode",
    "",
    String,
    std::convert::identity
);

/// Ray-traced shadows read the map's importance table (environment rays
/// draw from it); the other modes read no frame data.
impl FrameData for Shadows {
    fn slots(&self) -> &'static [DataSlot] {
        super::data::registry_slots(self.entry())
    }
    fn slot_data(
        &self,
        slot: DataSlot,
        env: Option<&Environment>,
    ) -> Result<Option<Vec<[f32; 4]>>, EnvError> {
        Ok(self.technique().slot_data(slot, env))
    }
    /// The table depends on the map alone, not on the ray count.
    fn data_key(&self) -> String {
        self.entry().name.to_string()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Names parse and print as the registry spells them; `rt` alone is
    /// the default count, and the range is the registry's.
    #[test]
    fn shadows_parse_and_print() {
        for (s, v) in [
            ("off", Shadows::Off),
            ("pcss", Shadows::Pcss),
            ("rt", Shadows::Rt(16)),
            ("rt:1", Shadows::Rt(1)),
            ("rt:4096", Shadows::Rt(4096)),
        ] {
            assert_eq!(Shadows::parse_frame(s), Ok(v), "{s}");
        }
        assert_eq!(Shadows::Rt(64).to_string(), "rt:64");
        // A moving preview frame: one ray; the other modes kept.
        assert_eq!(Shadows::Rt(16).for_motion(), Shadows::Rt(1));
        assert_eq!(Shadows::Pcss.for_motion(), Shadows::Pcss);
        assert_eq!(Shadows::Off.for_motion(), Shadows::Off);
        for bad in [
            "on",
            "rt:0",
            "rt:4097",
            "rt:x",
            "rt:",
            "RT:4",
            "exact-shadowed",
            "none",
        ] {
            let e = Shadows::parse_frame(bad).unwrap_err();
            assert!(e.contains("shadow") || e.contains(bad), "{bad}: {e}");
        }
        let e = Shadows::parse_frame("exact-shadowed").unwrap_err();
        assert!(e.contains("CPU only"), "{e}");
        let e = Shadows::parse_frame("rt:0").unwrap_err();
        assert!(e.contains("at least 1"), "{e}");
    }

    /// The `SHADOWS` values the build validates are the GPU modes' ids,
    /// and the frame data's key is the mode's (the importance table does
    /// not depend on the ray count).
    #[test]
    fn the_modes_are_the_shadows_defines_values() {
        let d = methods::FRAME_DEFINES.iter().find(|d| d.name == "SHADOWS");
        let gpu = SHADOW_METHODS.iter().filter(|e| e.gpu.is_some()).count();
        assert_eq!(d.unwrap().values, (0..gpu as u32).collect::<Vec<_>>());
        assert_eq!(Shadows::Rt(4).data_key(), Shadows::Rt(64).data_key());
        assert!(Shadows::Exact.mode().is_err());
        // Off is the first GPU mode, as `none` is every table's.
        assert_eq!(Shadows::Off.mode(), Ok(methods::NONE_ID));
        for m in gpu_modes(|e| e.sweep) {
            assert_eq!(by_id(m.mode().unwrap()).name(), m.entry().name);
        }
        let timed: Vec<String> = gpu_modes(|e| e.timing)
            .iter()
            .map(|m| m.to_string())
            .collect();
        assert_eq!(timed, ["off", "pcss", "rt:1", "rt:4", "rt:16"]);
    }
}
