//! What the environment and glossy environment handles share: parsing a
//! name against their registry table (CPU or GPU range), the frame setting
//! of `render`/`view` (`none` or a GPU method without its prefix), and the
//! name as written. [`EnvMethod`](super::EnvMethod) and
//! [`EnvPhongMethod`](super::EnvPhongMethod) implement [`Handle`]; their
//! `FromStr`, `Display`, `parse_gpu` and `parse_frame` are these.

use crate::env::EnvError;
use crate::methods::{self, Entry};
use std::fmt;

/// A method handle resolved from one registry table.
pub trait Handle: Copy + fmt::Display {
    /// The registry table of its kind.
    const TABLE: &'static [Entry];
    /// What a parse error calls it ("environment method").
    const KIND: &'static str;
    /// The prefix `render`/`view` leave out (`env-`, `env-phong-`).
    const PREFIX: &'static str;
    /// The handle of entry `e`'s technique with parameter `p`, if the entry
    /// has a technique.
    fn resolve(e: &Entry, p: Option<usize>) -> Option<Self>;
    /// Its registry entry.
    fn entry(self) -> &'static Entry;
    /// Its parameter.
    fn param(self) -> Option<usize>;
}

/// Parses `s` as a method of `H`'s table; `gpu`: its parameter within the
/// shader's range.
pub fn parse<H: Handle>(s: &str, gpu: bool) -> Result<H, EnvError> {
    let (e, p) = methods::parse(H::TABLE, s, H::KIND, gpu).map_err(EnvError::Invalid)?;
    H::resolve(e, p).ok_or_else(|| {
        EnvError::Invalid(if e.name == methods::NONE_NAME {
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
pub fn parse_frame<H: Handle>(s: &str) -> Result<Option<H>, EnvError> {
    if s == methods::NONE_NAME {
        return Ok(None);
    }
    let name = format!("{}{s}", H::PREFIX);
    let m: H = parse(&name, false)?;
    if m.entry().gpu.is_none() {
        return Err(EnvError::Invalid(format!(
            "{m} is CPU-only (closedlight eval)"
        )));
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
