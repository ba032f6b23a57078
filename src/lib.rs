//! closedlight: closed-form light integrals for rectangle lights and HDR
//! environments, their exact variants, and the baselines they are measured
//! against. See README.md for the methods and how they are tested.

// `!(x > 0)` is deliberate throughout the shading code: it is true for NaN,
// which must take the same early-out as a non-positive value.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

pub mod eval;
pub mod report;
pub mod rng;
pub mod shading;
