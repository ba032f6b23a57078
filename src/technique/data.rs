//! Frame data: the blocks each part of a frame (its methods of every kind,
//! its shadow mode) reads from the environment buffer besides the lights.
//! A part declares its slots ([`DataSlot`]: a method's are its registry
//! row's `data`) and supplies each slot's vec4s; [`lay_out`] places every
//! declared slot once, in [`DATA_SLOTS`]' order, and returns each slot's
//! first vec4 for `frame.data_base`. The frame names no method: a new
//! technique's data is a new slot in the registry and its [`FrameData`]
//! answer.

use crate::env::{EnvError, Environment};
pub use crate::methods::{DATA_SLOTS, DataSlot};

// `frame.data_base` is one uvec4.
const _: () = assert!(DATA_SLOTS.len() <= 4);

/// A part of a frame that reads frame data.
pub trait FrameData {
    /// The slots it reads.
    fn slots(&self) -> &'static [DataSlot];
    /// `slot`'s data (one of [`FrameData::slots`]), or `None` where the
    /// frame has nothing to make it from (no map).
    fn slot_data(
        &self,
        slot: DataSlot,
        env: Option<&Environment>,
    ) -> Result<Option<Vec<[f32; 4]>>, EnvError>;
    /// What its data is made from besides the map (its cache key).
    fn data_key(&self) -> String;
}

/// Makes what the environment methods `diffuse` and `glossy` read from
/// `env` (the map's precomputes: irradiance maps, prefiltered cubes,
/// measured budgets, each kept in `env` once made), so that a frame with
/// them finds it made: the preview runs this beside its frames when a key
/// steps to a method whose precompute is slow.
pub fn prepare_env(
    env: &Environment,
    diffuse: Option<crate::technique::EnvMethod>,
    glossy: Option<crate::technique::EnvPhongMethod>,
) -> Result<(), EnvError> {
    let parts: Vec<&dyn FrameData> = [
        diffuse.as_ref().map(|m| m as &dyn FrameData),
        glossy.as_ref().map(|m| m as &dyn FrameData),
    ]
    .into_iter()
    .flatten()
    .collect();
    lay_out(&parts, Some(env)).map(|_| ())
}

/// Each slot's first vec4 in the frame's data buffer, `None` where the
/// frame does not lay it out.
pub type DataBases = [Option<u32>; 4];

/// The frame's data buffer and each slot's base: each slot that one of
/// `parts` declares, from the first part that declares it, in
/// [`DATA_SLOTS`]' order (the first slot, when laid out, is at 0). At
/// least one vec4 (a buffer cannot be empty).
pub fn lay_out(
    parts: &[&dyn FrameData],
    env: Option<&Environment>,
) -> Result<(Vec<[f32; 4]>, DataBases), EnvError> {
    let mut data = Vec::new();
    let mut base = [None; 4];
    for slot in DATA_SLOTS {
        let Some(part) = parts.iter().find(|p| p.slots().contains(slot)) else {
            continue;
        };
        if let Some(block) = part.slot_data(*slot, env)? {
            base[slot.index] = Some(data.len() as u32);
            data.extend(block);
        }
    }
    if data.is_empty() {
        data.push([0.0; 4]);
    }
    Ok((data, base))
}

/// What [`lay_out`] makes its buffer from besides the map: each declared
/// slot's index and its first declaring part's key.
pub fn layout_key(parts: &[&dyn FrameData]) -> Vec<(usize, String)> {
    DATA_SLOTS
        .iter()
        .filter_map(|slot| {
            let p = parts.iter().find(|p| p.slots().contains(slot))?;
            Some((slot.index, p.data_key()))
        })
        .collect()
}

/// A method's slots: its registry row's.
pub fn registry_slots(e: &crate::methods::Entry) -> &'static [DataSlot] {
    e.gpu.map_or(&[], |g| g.data)
}

/// Implements [`FrameData`] for a kind's handle: its slots are its
/// registry row's, its key its name, and `|method, slot, env| body` makes a
/// slot's data.
macro_rules! method_frame_data {
    ($handle:ty, |$m:ident, $slot:ident, $env:ident| $body:expr) => {
        impl $crate::technique::data::FrameData for $handle {
            fn slots(&self) -> &'static [$crate::methods::DataSlot] {
                $crate::technique::data::registry_slots(self.entry())
            }
            fn slot_data(
                &self,
                $slot: $crate::methods::DataSlot,
                $env: Option<&$crate::env::Environment>,
            ) -> Result<Option<Vec<[f32; 4]>>, $crate::env::EnvError> {
                let $m = *self;
                $body
            }
            fn data_key(&self) -> String {
                self.to_string()
            }
        }
    };
}
pub(crate) use method_frame_data;

/// Whether the map's derived datum under `key` is linear in its texels,
/// so that a cross-fade may mix it (`Environment::mix`, docs/math.md
/// section 5.8): the glossy prefilter and block means, and the budgets'
/// reference irradiance. An allow-list: a datum added later is made again
/// on the mixed map until it is known linear; the budgets' measurements
/// and choices never are.
pub fn linear_in_the_map(key: &str) -> bool {
    key.starts_with("phong-prefiltered-")
        || key.starts_with("phong-blocks-")
        || key == "budget-reference"
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::methods::table::{DATA_ENV, DATA_LOBE};

    struct Part(&'static [DataSlot], f32);
    impl FrameData for Part {
        fn slots(&self) -> &'static [DataSlot] {
            self.0
        }
        fn slot_data(
            &self,
            slot: DataSlot,
            _: Option<&Environment>,
        ) -> Result<Option<Vec<[f32; 4]>>, EnvError> {
            Ok(Some(vec![[self.1, slot.index as f32, 0.0, 0.0]; 2]))
        }
        fn data_key(&self) -> String {
            format!("{}", self.1)
        }
    }

    /// Slots are laid out in table order, once each (from the first part
    /// that declares one), and an empty frame still has one vec4.
    #[test]
    fn slots_are_laid_out_once_in_table_order() {
        let lobe = Part(&[DATA_LOBE], 1.0);
        let env = Part(&[DATA_ENV], 2.0);
        let lobe_again = Part(&[DATA_LOBE], 3.0);
        let (data, base) = lay_out(&[&lobe, &env, &lobe_again], None).unwrap();
        assert_eq!(base, [Some(0), Some(2), None, None]);
        assert_eq!(data.len(), 4);
        assert_eq!(data[0], [2.0, 0.0, 0.0, 0.0]);
        assert_eq!(data[2], [1.0, 1.0, 0.0, 0.0]);
        let key = layout_key(&[&lobe, &env, &lobe_again]);
        assert_eq!(key, vec![(0, "2".to_string()), (1, "1".to_string())]);
        let (data, base) = lay_out(&[], None).unwrap();
        assert_eq!((data.len(), base), (1, [None; 4]));
    }
}
