//! Techniques: every area-light and environment method of the registry
//! ([`crate::methods::table`]) is one unit in one file under [`area`] or
//! [`env`], [`env_phong`] or [`textured`], implementing [`AreaTechnique`],
//! [`EnvTechnique`], [`EnvPhongTechnique`] or [`TexturedTechnique`]. The
//! registry holds what the build sees (names, parameters, GLSL includes and
//! calls, sweep lists); the technique holds the Rust-side meaning (which
//! quantity, its E pairing, integer-shininess needs, preparation, GPU data,
//! coefficient count, stiff-sweep parameters, its reference). The rest of
//! the crate asks the handle ([`AreaMethod`], [`EnvMethod`]) and never
//! matches on a method or tests its name.
//!
//! [`cases`] holds the light configurations the area methods are measured on;
//! [`handle`] the one handle every kind implements: parsing, printing and
//! the registry check, generic over [`handle::Handle`].

pub mod area;
pub mod env;
pub mod env_phong;
pub mod handle;
pub mod textured;

pub use crate::shading::cases::{self, Case, cases_at, stiff_cases};
pub use area::{
    AreaMethod, AreaTechnique, KernelArgs, KernelFloat, Quantity, check_area_inputs,
    closed_form_methods, evaluate_area, gpu_methods, mean_kernel,
};
pub use env::{EnvMethod, EnvTechnique, Prepared};
pub use env_phong::{EnvPhongMethod, EnvPhongTechnique, PreparedLobe};
pub use textured::{TexturedMethod, TexturedTechnique, evaluate_textured};

#[cfg(test)]
mod tests {
    use super::*;

    /// Every kind's registry table and technique files agree, by the one
    /// generic check ([`handle::check_registry`]).
    #[test]
    fn every_kind_registers_exactly_its_techniques() {
        handle::check_registry::<AreaMethod>();
        handle::check_registry::<TexturedMethod>();
        handle::check_registry::<EnvMethod>();
        handle::check_registry::<EnvPhongMethod>();
    }
}
