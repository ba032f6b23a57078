//! One method handle for every kind: parsing a name against the kind's
//! registry table (CPU or GPU range), the frame setting of `render`/`view`
//! (`none` or a GPU method without the kind's prefix), the name as written,
//! and the registry's agreement with the kind's technique files, all
//! generic over [`Handle`]. [`AreaMethod`](super::AreaMethod),
//! [`TexturedMethod`](super::TexturedMethod), [`EnvMethod`](super::EnvMethod)
//! and [`EnvPhongMethod`](super::EnvPhongMethod) implement it; their
//! `FromStr`, `Display` and `parse_gpu` are these functions.

use crate::methods::{self, Entry};
use std::fmt;

/// A method handle resolved from one registry table.
pub trait Handle: Copy + fmt::Display + fmt::Debug + PartialEq + 'static {
    /// The registry table of its kind.
    const TABLE: &'static [Entry];
    /// What a parse error calls it ("environment method").
    const KIND: &'static str;
    /// The prefix `render`/`view` leave out (`env-`, `env-phong-`; empty
    /// for the kinds they take by their full names).
    const PREFIX: &'static str;
    /// The kind's error type, made from a one-line message.
    type Error: fmt::Display + fmt::Debug;
    fn invalid(message: String) -> Self::Error;
    /// The handle of entry `e`'s technique with parameter `p`, if the entry
    /// has a technique.
    fn resolve(e: &Entry, p: Option<usize>) -> Option<Self>;
    /// Its registry entry.
    fn entry(self) -> &'static Entry;
    /// Its parameter.
    fn param(self) -> Option<usize>;
    /// The method its error is measured against: the exact one of its
    /// quantity (`eval`'s reference and `render --error-vs exact`'s).
    fn reference(self) -> Self;
    /// The largest shininess it takes if it takes only integers (`None`:
    /// any, or no shininess at all; the glossy environment methods round
    /// and clamp it themselves).
    fn integer_shininess_max(self) -> Option<f64>;
    /// Whether it is a Monte Carlo estimate: its value depends on the seed,
    /// and frames with new seeds average towards its expectation.
    fn is_monte_carlo(self) -> bool;
    /// Its GPU form's bounds on `report gpu-stiff`'s regimes where it does
    /// not hold the default (`technique::bounds`; none for most kinds).
    fn stiff_bounds(self) -> &'static [super::bounds::StiffBound];
    /// The registry names of the kind's technique files, registered or not.
    fn technique_names() -> Vec<&'static str>;
}

/// Parses `s` as a method of `H`'s table; `gpu`: its parameter within the
/// shader's range.
pub fn parse<H: Handle>(s: &str, gpu: bool) -> Result<H, H::Error> {
    let (e, p) = methods::parse(H::TABLE, s, H::KIND, gpu).map_err(H::invalid)?;
    H::resolve(e, p).ok_or_else(|| {
        H::invalid(if e.name == methods::NONE_NAME {
            format!("\"{}\" is a frame setting, not a method", e.name)
        } else {
            // A registry entry without its technique file (the technique
            // tests fail for one): an error, not a panic.
            format!("\"{}\" has no implementation", e.name)
        })
    })
}

/// A `render`/`view` value: `none` (the term off) or a GPU method of `H`'s
/// table written without its prefix.
pub fn parse_frame<H: Handle>(s: &str) -> Result<Option<H>, H::Error> {
    if s == methods::NONE_NAME {
        return Ok(None);
    }
    let name = format!("{}{s}", H::PREFIX);
    let m: H = parse(&name, false)?;
    if m.entry().gpu.is_none() {
        return Err(H::invalid(format!("{m} is CPU-only (closedlight eval)")));
    }
    parse::<H>(&name, true)?;
    Ok(Some(m))
}

/// Writes `h` as the registry spells it (`env-dct:4`, `env-phong-reference`).
pub fn write<H: Handle>(h: H, f: &mut fmt::Formatter) -> fmt::Result {
    match h.param() {
        Some(p) => write!(f, "{}", methods::spell(h.entry(), p)),
        None => write!(f, "{}", h.entry().name),
    }
}

/// Panics unless `H`'s registry table and its technique files agree: every
/// entry but `none` resolves to a technique of its own name and parameter
/// that prints as the registry spells it and parses back to itself, `none`
/// to nothing, and every technique file is registered. The test of every
/// kind (`technique::tests`).
pub fn check_registry<H: Handle>() {
    for e in H::TABLE {
        let p = e.param.map(|p| p.min.max(1));
        let h = H::resolve(e, p);
        if e.name == methods::NONE_NAME {
            assert!(h.is_none(), "{}: none is a frame setting", H::KIND);
            continue;
        }
        let h = h.unwrap_or_else(|| panic!("{} has no technique file", e.name));
        assert_eq!(h.entry().name, e.name, "handle and technique disagree");
        assert_eq!(h.param(), p, "{}", e.name);
        let name = h.to_string();
        assert_eq!(name.split(':').next(), Some(e.name));
        // A GPU-only entry (the point baseline) parses in the GPU range.
        let back: H = parse(&name, !e.cpu).unwrap_or_else(|err| panic!("{name}: {err}"));
        assert_eq!(back, h, "{name}");
        // Its reference is a CPU method of the kind, its own reference, and
        // exact: no Monte Carlo estimate.
        let r = h.reference();
        assert!(r.entry().cpu && r.reference() == r, "{name}: reference {r}");
        assert!(!r.is_monte_carlo(), "{name}: reference {r} is Monte Carlo");
    }
    for name in H::technique_names() {
        assert!(
            methods::find(H::TABLE, name).is_some(),
            "the technique {name} is not registered"
        );
    }
}

/// Implements [`Handle`], `Display` and `FromStr` (a CPU method's name)
/// for a kind's handle, in the kind's module (whose `find` and
/// `TECHNIQUES` it uses): `kind_handle!(Handle, TABLE, "what errors call
/// it", "the prefix render/view leave out", ErrorType, ErrorType::Variant)`.
macro_rules! kind_handle {
    ($handle:ty, $table:expr, $kind:expr, $prefix:expr, $err:ty, $invalid:path) => {
        impl $crate::technique::handle::Handle for $handle {
            const TABLE: &'static [$crate::methods::Entry] = $table;
            const KIND: &'static str = $kind;
            const PREFIX: &'static str = $prefix;
            type Error = $err;
            fn invalid(message: String) -> $err {
                $invalid(message)
            }
            fn technique_names() -> Vec<&'static str> {
                TECHNIQUES.iter().map(|t| t.name()).collect()
            }
            fn resolve(e: &$crate::methods::Entry, p: Option<usize>) -> Option<Self> {
                find(e.name).map(|t| t.method(p))
            }
            fn entry(self) -> &'static $crate::methods::Entry {
                <$handle>::entry(self)
            }
            fn param(self) -> Option<usize> {
                <$handle>::param(self)
            }
            fn reference(self) -> Self {
                <$handle>::reference(self)
            }
            fn integer_shininess_max(self) -> Option<f64> {
                <$handle>::integer_shininess_max(self)
            }
            fn is_monte_carlo(self) -> bool {
                <$handle>::is_monte_carlo(self)
            }
            fn stiff_bounds(self) -> &'static [$crate::technique::bounds::StiffBound] {
                <$handle>::stiff_bounds(self)
            }
        }

        impl std::fmt::Display for $handle {
            fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
                $crate::technique::handle::write(*self, f)
            }
        }

        impl std::str::FromStr for $handle {
            type Err = $err;
            fn from_str(s: &str) -> Result<Self, $err> {
                $crate::technique::handle::parse(s, false)
            }
        }
    };
}
pub(crate) use kind_handle;
