//! The reconstruction filter of sub-pixel samples (`render --spp`,
//! docs/rendering.md "Samples per pixel") and the R2 sequence its offsets
//! are drawn from: what the GPU's accumulation (`crate::render`) and the
//! CPU's footprint reference (`crate::reference::footprint`) share (a leaf
//! module).

use std::fmt;
use std::str::FromStr;

/// The reconstruction filter a pixel's samples are drawn from.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum PixelFilter {
    /// Uniform over the pixel's own square: each pixel the mean of the
    /// radiance over its footprint, no overlap.
    #[default]
    Box,
    /// The separable tent `(1 - |x|)(1 - |y|)` of radius one pixel: each
    /// sample reaches the neighbouring pixels' centres, smoother edges and
    /// a slightly softer image.
    Tent,
}

impl fmt::Display for PixelFilter {
    fn fmt(&self, f: &mut fmt::Formatter) -> fmt::Result {
        f.write_str(match self {
            PixelFilter::Box => "box",
            PixelFilter::Tent => "tent",
        })
    }
}

impl FromStr for PixelFilter {
    type Err = String;
    fn from_str(s: &str) -> Result<PixelFilter, String> {
        match s {
            "box" => Ok(PixelFilter::Box),
            "tent" => Ok(PixelFilter::Tent),
            _ => Err(format!("filter \"{s}\": expected box or tent")),
        }
    }
}

/// The plastic number `g` (the real root of `x^3 = x + 1`): R2's
/// generators are `1/g` and `1/g^2`.
const PLASTIC: f64 = 1.324_717_957_244_746;

/// Sample `k`'s point of the unit square: R2 shifted by one half, so that
/// sample 0 is `(0.5, 0.5)`.
pub fn r2_pixel_point(k: u32) -> [f64; 2] {
    let a = [1.0 / PLASTIC, 1.0 / (PLASTIC * PLASTIC)];
    a.map(|a| (0.5 + k as f64 * a).fract())
}

impl PixelFilter {
    /// The offset from the pixel centre (pixels) of `u in [0, 1)` on one
    /// axis: the filter's inverse distribution; `u = 0.5` gives 0.
    pub fn inverse_cdf(self, u: f64) -> f64 {
        match self {
            PixelFilter::Box => u - 0.5,
            // The tent's distribution is 2u = (1 + x)^2 below its peak.
            PixelFilter::Tent if u < 0.5 => (2.0 * u).sqrt() - 1.0,
            PixelFilter::Tent => 1.0 - (2.0 * (1.0 - u)).sqrt(),
        }
    }

    /// Sample `k`'s offset from the pixel centre, in pixels (x right, y
    /// down the image); sample 0's is `(0, 0)`.
    pub fn subpixel_offset(self, k: u32) -> [f64; 2] {
        r2_pixel_point(k).map(|u| self.inverse_cdf(u))
    }
}
