//! closedlight: closed-form light integrals for rectangle lights and HDR
//! environments, their exact variants, and the baselines they are measured
//! against. README.md is the map;
//! docs/methods.md lists the methods and tests/README.md how they are tested.

// `!(x > 0)` is deliberate throughout the shading code: it is true for NaN,
// which must take the same early-out as a non-positive value.
#![allow(clippy::neg_cmp_op_on_partial_ord)]
// Per-channel and per-face arithmetic runs over several parallel arrays
// (`rgb[ch]`, `coeffs[ch]`, `FACE_AXES[face]`); an index reads better than
// zipped iterators there, as in the GLSL twins.
#![allow(clippy::needless_range_loop)]

pub mod bvh;
pub mod env;
pub mod eval;
pub mod geometry;
pub mod gpu;
pub mod image_io;
pub mod layout;
pub mod methods;
pub mod parallel;
pub mod pixel_filter;
pub mod reference;
pub mod render;
pub mod report;
pub mod rng;
pub mod scene;
pub mod shader_compiler;
pub mod shading;
pub mod technique;
