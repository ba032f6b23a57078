//! closedlight: closed-form light integrals for rectangle lights and HDR
//! environments, their exact variants, and the baselines they are measured
//! against. See README.md for the methods and how they are tested.

pub mod eval;
pub mod report;
pub mod rng;
pub mod shading;
