//! The bounds each technique states for its GPU form on `report
//! gpu-stiff`'s regimes: how far the lighting shader (f32) may lie from its
//! own f64 twin fed the same f32 inputs, in the sweep's bounded error
//! `|gpu - ref| / max(|ref|, peak/200)`. [`DEFAULT_BOUND`] holds wherever a
//! technique states nothing; a looser bound, or none (a known failure the
//! sweep reports), is a [`StiffBound`] in the technique's own file, with the
//! measured worst and the reason. `tests/gpu_stiff.rs` and `report
//! gpu-stiff` read them through [`held`] and name no method.

use super::handle::{self, Handle};
use super::{AreaMethod, EnvMethod, EnvPhongMethod, TexturedMethod};

/// The bound every GPU form holds unless its technique states another.
pub const DEFAULT_BOUND: f64 = 2e-4;

/// Which of the sweep's regimes (by name) a bound covers.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Regimes {
    /// Those whose name starts so (`"distance"`).
    Starting(&'static str),
    /// Those whose name ends so (`"off its centre"`).
    Ending(&'static str),
    /// Every regime.
    Every,
}

/// As the bounds table and `report gpu-stiff` write it.
impl std::fmt::Display for Regimes {
    fn fmt(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
        match self {
            Regimes::Every => write!(f, "every regime"),
            Regimes::Starting(s) => write!(f, "`{s} ...`"),
            Regimes::Ending(s) => write!(f, "`... {s}`"),
        }
    }
}

impl Regimes {
    pub fn covers(self, regime: &str) -> bool {
        match self {
            Regimes::Starting(s) => regime.starts_with(s),
            Regimes::Ending(s) => regime.ends_with(s),
            Regimes::Every => true,
        }
    }
}

/// A technique's own bound on some regimes (the first that covers a
/// regime applies).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StiffBound {
    pub regimes: Regimes,
    /// The bound; `None`: held to nothing there, a known failure that the
    /// sweep reports and the technique's file explains.
    pub bound: Option<f64>,
    /// The worst measured there on lavapipe, and why it is so.
    pub why: &'static str,
}

/// What a method is held to on a regime.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Held {
    /// This bound ([`DEFAULT_BOUND`] or its technique's).
    To(f64),
    /// Nothing: its technique states the failure.
    Nothing,
    /// A Monte Carlo estimate: measured in distribution, not bounded.
    Statistical,
}

/// The bounds `method`'s technique states, a GPU method of any kind as
/// the sweep names it: `Some(None)` for a Monte Carlo estimate, `None`
/// for a name no kind knows. The diffuse and glossy environment methods
/// state none.
pub fn stated(method: &str) -> Option<Option<&'static [StiffBound]>> {
    fn look<H: Handle>(name: &str) -> Option<Option<&'static [StiffBound]>> {
        let m: H = handle::parse(name, true).ok()?;
        Some((!m.is_monte_carlo()).then(|| m.stiff_bounds()))
    }
    look::<AreaMethod>(method)
        .or_else(|| look::<TexturedMethod>(method))
        .or_else(|| look::<EnvMethod>(method))
        .or_else(|| look::<EnvPhongMethod>(method))
}

/// Whether `method` is one of the exact GPU forms (the exact `E` and `S`,
/// and the textured blocks, each block exact), which issue no exemption
/// lightly: `report gpu-stiff` counts their exemptions apart.
pub fn is_exact_form(method: &str) -> bool {
    if let Ok(m) = handle::parse::<AreaMethod>(method, true) {
        return m.reference() == m;
    }
    matches!(
        handle::parse::<TexturedMethod>(method, true),
        Ok(TexturedMethod::LambertBlocks(_) | TexturedMethod::PhongBlocks(_))
    )
}

/// What `method` is held to on `regime` (the first of its technique's
/// bounds that covers the regime, else [`DEFAULT_BOUND`]), or `None` for
/// a name no kind knows.
pub fn held(method: &str, regime: &str) -> Option<Held> {
    let Some(bounds) = stated(method)? else {
        return Some(Held::Statistical);
    };
    Some(match bounds.iter().find(|b| b.regimes.covers(regime)) {
        Some(StiffBound { bound: Some(b), .. }) => Held::To(*b),
        Some(StiffBound { bound: None, .. }) => Held::Nothing,
        None => Held::To(DEFAULT_BOUND),
    })
}

/// Every stated bound as a Markdown table (docs/methods.md, "GPU bounds",
/// holds it verbatim: `tests/registry.rs`): the area and textured methods
/// of the registry whose techniques state one, in table order.
pub fn bounds_table() -> String {
    fn rows<H: Handle>(out: &mut String) {
        for e in H::TABLE.iter().filter(|e| e.gpu.is_some()) {
            let Some(m) = H::resolve(e, e.param.map(|p| p.min.max(1))) else {
                continue;
            };
            for b in m.stiff_bounds() {
                let bound = b.bound.map_or("none".to_string(), |v| format!("{v:e}"));
                out.push_str(&format!(
                    "| `{}` | {} | {bound} | {} |\n",
                    e.name, b.regimes, b.why
                ));
            }
        }
    }
    let mut s = String::from(
        "| method | regimes | bound | measured worst [in brackets] and why |\n|---|---|---|---|\n",
    );
    rows::<AreaMethod>(&mut s);
    rows::<TexturedMethod>(&mut s);
    s
}
