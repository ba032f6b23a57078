//! Reading an environment's images: [`crate::image_io`] decodes them (EXR,
//! Radiance HDR, PNG; sanitised as it says), here with the environment's
//! error type.

use super::EnvError;
use crate::image_io;
use std::path::Path;

pub use crate::image_io::{HdrImage, MAX_SIDE, MAX_TEXELS};

/// Reads an EXR, Radiance HDR or PNG file from `bytes` (`path` names it in
/// errors) and sanitises it.
pub fn decode_hdr_image(path: &Path, bytes: &[u8]) -> Result<HdrImage, EnvError> {
    Ok(image_io::decode_hdr_image(path, bytes)?)
}

/// Reads and decodes `path`; returns the image and the file's bytes (for the
/// content hash).
pub fn read_hdr_image(path: &Path) -> Result<(HdrImage, Vec<u8>), EnvError> {
    Ok(image_io::read_hdr_image(path)?)
}
