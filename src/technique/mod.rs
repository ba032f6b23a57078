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
//! [`handle`] the parsing the two environment kinds' handles share.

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
