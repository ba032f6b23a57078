//! [`Emitter`]: rectangle (parallelogram) lights, and point and line lights as
//! their zero-size limits (the paper, section 1: "a spot light or a directional linear
//! light can both be modeled as special cases of an area light source").
//!
//! Emission is stored as *intensity* `I = Le * A` (radiance times area, per RGB
//! channel), and every method computes the *mean kernel* `g = (1/A) integral K dA`
//! over the light, so that the result is `I * g`. Both factors stay finite as
//! `A -> 0`, which is how point (`A = 0`, both edges zero) and line (one edge
//! zero) lights reach the same code as rectangles and why the limit is
//! continuous: a `1e-9`-sized rectangle of radiance `Le` and a point light of
//! intensity `Le * 1e-18` give the same `g` to rounding (tested).

use super::light_texture::LightTexture;
use super::real::{Real, V3};
use glam::DVec3;
use std::sync::Arc;
use thiserror::Error;

/// Why a light was rejected.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum LightError {
    #[error("light {what} is not finite (NaN or Inf): {value:?}")]
    NotFinite { what: &'static str, value: [f64; 3] },
    #[error("light radiance/intensity must be >= 0 in every channel, got {0:?}")]
    Negative([f64; 3]),
    #[error(
        "light edge{0} has zero length; use Emitter::line or Emitter::point for degenerate lights"
    )]
    ZeroEdge(u8),
    #[error(
        "light edges are parallel or nearly so (area {area:e} vs |e1||e2| = {product:e}); the rectangle has no area"
    )]
    Degenerate { area: f64, product: f64 },
    #[error("light normal is zero or not finite")]
    BadNormal,
    #[error("only rectangle lights take a texture (a point or line light has no area)")]
    TextureOnDegenerate,
    #[error("line light normal must be perpendicular to its edge (|n.e|/|e| = {0:e})")]
    NormalNotPerpendicular(f64),
}

/// What kind of emitter a [`Emitter`] is: decides which exact evaluation applies.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LightShape {
    /// A true parallelogram with positive area.
    Area,
    /// `edge2 = 0`: a segment along `edge1`, emitting toward `normal`.
    Line,
    /// Both edges zero: a point at `corner`, emitting toward `normal`.
    Point,
}

/// A constant emitter: a one-sided (or optionally two-sided) parallelogram
/// of constant radiance, or its line ([`Emitter::line`]) or point
/// ([`Emitter::point`]) limit, told apart by [`LightShape`].
///
/// Corners `corner, corner+edge1, corner+edge1+edge2, corner+edge2`; it emits
/// toward `normal = normalize(edge1 x edge2)` (docs/math.md section 0).
#[derive(Debug, Clone, PartialEq)]
pub struct Emitter {
    corner: DVec3,
    edge1: DVec3,
    edge2: DVec3,
    normal: DVec3,
    area: f64,
    intensity: [f64; 3],
    shape: LightShape,
    two_sided: bool,
    /// The radiance pattern of a textured rectangle (docs/math.md section
    /// 17): radiance at `q(u, v)` is `radiance x texel(u, v)`.
    texture: Option<Arc<LightTexture>>,
}

/// A light's geometry rounded to the working precision `T`.
#[derive(Debug, Clone, Copy)]
pub struct LightGeom<T> {
    pub corner: V3<T>,
    pub edge1: V3<T>,
    pub edge2: V3<T>,
    /// Unit emission normal.
    pub normal: V3<T>,
    pub area: T,
    pub shape: LightShape,
}

impl<T: Real> LightGeom<T> {
    /// The four corners in order (counter-clockwise about `normal`).
    pub fn corners(&self) -> [V3<T>; 4] {
        let c = self.corner;
        [
            c,
            c + self.edge1,
            c + self.edge1 + self.edge2,
            c + self.edge2,
        ]
    }
    /// Centre `c = P0 + (e1 + e2)/2`.
    pub fn centre(&self) -> V3<T> {
        self.corner + (self.edge1 + self.edge2) * T::c(0.5)
    }
    /// Height `h = nl.(p - P0)` of `p` over the light's plane; `h <= 0`: behind.
    pub fn height(&self, p: V3<T>) -> T {
        self.normal.dot(p - self.corner)
    }
    /// The same light with the opposite emission side (edges swapped).
    pub fn flipped(&self) -> Self {
        LightGeom {
            edge1: self.edge2,
            edge2: self.edge1,
            normal: -self.normal,
            ..*self
        }
    }
}

fn check_finite(what: &'static str, v: DVec3) -> Result<(), LightError> {
    if v.is_finite() {
        Ok(())
    } else {
        Err(LightError::NotFinite {
            what,
            value: v.to_array(),
        })
    }
}

fn check_emission(what: &'static str, e: [f64; 3]) -> Result<(), LightError> {
    if e.iter().any(|x| !x.is_finite()) {
        return Err(LightError::NotFinite { what, value: e });
    }
    if e.iter().any(|&x| x < 0.0) {
        return Err(LightError::Negative(e));
    }
    Ok(())
}

/// Relative sine below which two edges count as parallel: the rectangle's area
/// is then dominated by rounding of the cross product, not by geometry.
const MIN_EDGE_SINE: f64 = 1e-9;

impl Emitter {
    /// A parallelogram light of constant radiance `radiance` (per RGB channel).
    pub fn new(
        corner: DVec3,
        edge1: DVec3,
        edge2: DVec3,
        radiance: [f64; 3],
    ) -> Result<Self, LightError> {
        check_finite("corner", corner)?;
        check_finite("edge1", edge1)?;
        check_finite("edge2", edge2)?;
        check_emission("radiance", radiance)?;
        let (l1, l2) = (edge1.length(), edge2.length());
        if l1 == 0.0 {
            return Err(LightError::ZeroEdge(1));
        }
        if l2 == 0.0 {
            return Err(LightError::ZeroEdge(2));
        }
        let cross = edge1.cross(edge2);
        let area = cross.length();
        let product = l1 * l2;
        if !(area > MIN_EDGE_SINE * product) || !area.is_normal() {
            return Err(LightError::Degenerate { area, product });
        }
        Ok(Emitter {
            corner,
            edge1,
            edge2,
            normal: cross / area,
            area,
            intensity: radiance.map(|x| x * area),
            shape: LightShape::Area,
            two_sided: false,
            texture: None,
        })
    }

    /// A point light at `position` emitting toward `normal` like a vanishingly
    /// small Lambertian rectangle: radiant intensity `intensity * cos` (W/sr
    /// along `normal` per unit of `intensity`), zero behind.
    pub fn point(position: DVec3, normal: DVec3, intensity: [f64; 3]) -> Result<Self, LightError> {
        check_finite("position", position)?;
        check_emission("intensity", intensity)?;
        let normal = unit_normal(normal)?;
        Ok(Emitter {
            corner: position,
            edge1: DVec3::ZERO,
            edge2: DVec3::ZERO,
            normal,
            area: 0.0,
            intensity,
            shape: LightShape::Point,
            two_sided: false,
            texture: None,
        })
    }

    /// A line light from `start` to `start + edge`, emitting toward `normal`
    /// (perpendicular to `edge`); `intensity` is radiance times area of the
    /// vanishing-width strip it is the limit of (the whole segment's).
    pub fn line(
        start: DVec3,
        edge: DVec3,
        normal: DVec3,
        intensity: [f64; 3],
    ) -> Result<Self, LightError> {
        check_finite("start", start)?;
        check_finite("edge", edge)?;
        check_emission("intensity", intensity)?;
        let normal = unit_normal(normal)?;
        let len = edge.length();
        if len == 0.0 {
            return Err(LightError::ZeroEdge(1));
        }
        let off = normal.dot(edge).abs() / len;
        if off > 1e-9 {
            return Err(LightError::NormalNotPerpendicular(off));
        }
        Ok(Emitter {
            corner: start,
            edge1: edge,
            edge2: DVec3::ZERO,
            normal,
            area: 0.0,
            intensity,
            shape: LightShape::Line,
            two_sided: false,
            texture: None,
        })
    }

    /// Makes the light emit from both faces (`E` becomes the sum of the light
    /// and its flipped copy).
    pub fn two_sided(mut self, yes: bool) -> Self {
        self.two_sided = yes;
        self
    }

    /// Gives a rectangle a texture (point and line lights have no area to
    /// carry one: refused).
    pub fn with_texture(mut self, texture: Arc<LightTexture>) -> Result<Self, LightError> {
        if self.shape != LightShape::Area {
            return Err(LightError::TextureOnDegenerate);
        }
        self.texture = Some(texture);
        Ok(self)
    }

    /// The texture of a textured rectangle.
    pub fn texture(&self) -> Option<&Arc<LightTexture>> {
        self.texture.as_ref()
    }

    pub fn corner(&self) -> DVec3 {
        self.corner
    }
    pub fn edge1(&self) -> DVec3 {
        self.edge1
    }
    pub fn edge2(&self) -> DVec3 {
        self.edge2
    }
    /// Unit emission normal.
    pub fn normal(&self) -> DVec3 {
        self.normal
    }
    /// Area `|e1 x e2|` (zero for point and line lights).
    pub fn area(&self) -> f64 {
        self.area
    }
    /// Radiance times area, per channel.
    pub fn intensity(&self) -> [f64; 3] {
        self.intensity
    }
    /// Radiance, for lights with area.
    pub fn radiance(&self) -> Option<[f64; 3]> {
        (self.area > 0.0).then(|| self.intensity.map(|i| i / self.area))
    }
    pub fn shape(&self) -> LightShape {
        self.shape
    }
    pub fn is_two_sided(&self) -> bool {
        self.two_sided
    }

    /// The geometry rounded to precision `T`.
    pub fn geom<T: Real>(&self) -> LightGeom<T> {
        LightGeom {
            corner: V3::from_d(self.corner),
            edge1: V3::from_d(self.edge1),
            edge2: V3::from_d(self.edge2),
            normal: V3::from_d(self.normal),
            area: T::c(self.area),
            shape: self.shape,
        }
    }

    /// `intensity * (g(light) [+ g(flipped light)])` for a mean-kernel function `g`.
    pub fn apply<F: Fn(&LightGeom<f64>) -> f64>(&self, g: F) -> [f64; 3] {
        let geom = self.geom::<f64>();
        let mut k = g(&geom);
        if self.two_sided {
            k += g(&geom.flipped());
        }
        self.intensity.map(|i| i * k)
    }
}

fn unit_normal(n: DVec3) -> Result<DVec3, LightError> {
    let l = n.length();
    if !(l.is_finite() && l > 0.0) {
        return Err(LightError::BadNormal);
    }
    Ok(n / l)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn construction_rejects_bad_lights_with_a_reason() {
        let (c, x, y) = (DVec3::ZERO, DVec3::X, DVec3::Y);
        let nan = DVec3::new(f64::NAN, 0.0, 0.0);
        assert!(matches!(
            Emitter::new(nan, x, y, [1.0; 3]),
            Err(LightError::NotFinite { what: "corner", .. })
        ));
        assert!(matches!(
            Emitter::new(c, x * f64::INFINITY, y, [1.0; 3]),
            Err(LightError::NotFinite { .. })
        ));
        assert!(matches!(
            Emitter::new(c, x, y, [1.0, f64::NAN, 1.0]),
            Err(LightError::NotFinite { .. })
        ));
        assert_eq!(
            Emitter::new(c, x, y, [1.0, -0.1, 1.0]),
            Err(LightError::Negative([1.0, -0.1, 1.0]))
        );
        assert_eq!(
            Emitter::new(c, DVec3::ZERO, y, [1.0; 3]),
            Err(LightError::ZeroEdge(1))
        );
        assert!(matches!(
            Emitter::new(c, x, x * 2.0, [1.0; 3]),
            Err(LightError::Degenerate { .. })
        ));
        assert!(matches!(
            Emitter::new(c, x, x + y * 1e-12, [1.0; 3]),
            Err(LightError::Degenerate { .. })
        ));
        assert!(matches!(
            // |e|^2 underflows: rejected as a zero edge rather than computed with garbage
            Emitter::new(c, x * 1e-200, y * 1e-200, [1.0; 3]),
            Err(LightError::ZeroEdge(1) | LightError::Degenerate { .. })
        ));
        assert_eq!(
            Emitter::point(c, DVec3::ZERO, [1.0; 3]),
            Err(LightError::BadNormal)
        );
        assert!(matches!(
            Emitter::line(c, x, x, [1.0; 3]),
            Err(LightError::NormalNotPerpendicular(_))
        ));
        // Small but well-shaped is fine (the stiff cases use area 1e-12).
        let l = Emitter::new(c, x * 1e-6, y * 1e-6, [2.0; 3]).unwrap();
        assert!((l.area() - 1e-12).abs() < 1e-27);
        assert_eq!(l.radiance(), Some([2.0; 3]));
        // Every message is one line.
        let e = Emitter::new(c, x, x * 2.0, [1.0; 3])
            .unwrap_err()
            .to_string();
        assert!(!e.contains('\n') && e.contains("parallel"), "{e}");
    }
}
