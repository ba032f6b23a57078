//! Geometry below both the oracle (`crate::shading`) and the environment
//! code (`crate::env`): the float trait the closed forms are generic over
//! ([`real`]), polygon clipping ([`clip`]) and the cube's faces and texels
//! ([`cube`]), and the G-buffer's octahedral normal encoding
//! ([`octahedral`]).

pub mod clip;
pub mod cube;
pub mod double_float;
pub mod octahedral;
pub mod real;
