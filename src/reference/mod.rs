//! CPU references of whole frames, in f64: the reference image a frame's
//! error is measured against ([`image`]) and ray-traced visibility through
//! the CPU BVH ([`visibility`]: the shader's twin and the exact shadowed
//! reference). The GPU layer (`crate::render`) does not contain them; it
//! implements [`image::Aovs`] for its frames.

pub mod footprint;
pub mod image;
pub mod surface;
pub mod visibility;
