//! What pixels no surface covers show: black, a colour, or the
//! environment's own cubemap along the camera ray (optionally blurred),
//! scaled by the environment's intensity, in the orientation the lighting
//! uses (Mitsuba's: along +X the map's `u = 1/4` column). The CPU twin of
//! `shaders/inc/background.glsl`.

use crate::env::cubemap::Cubemap;
use crate::geometry::cube::sample_bilinear;
use crate::scene::Camera;
use glam::{DVec2, DVec3};
use std::fmt;
use std::str::FromStr;

/// Largest blur level (each halves the background cube's face size).
pub const MAX_BLUR: u32 = 8;

/// A frame's background.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Background {
    /// The environment map (black without one), its face size halved
    /// `blur` times by box filtering.
    Environment { blur: u32 },
    /// A constant linear RGB radiance (black: zero).
    Colour([f32; 3]),
}

impl Default for Background {
    fn default() -> Self {
        Background::Environment { blur: 0 }
    }
}

impl fmt::Display for Background {
    fn fmt(&self, f: &mut fmt::Formatter) -> fmt::Result {
        match self {
            Background::Environment { blur: 0 } => write!(f, "env"),
            Background::Environment { blur } => write!(f, "env:{blur}"),
            Background::Colour([0.0, 0.0, 0.0]) => write!(f, "black"),
            Background::Colour([r, g, b]) => write!(f, "colour:{r},{g},{b}"),
        }
    }
}

impl FromStr for Background {
    type Err = String;
    /// `env`, `env:BLUR` (0..=8), `black`, or `colour:R,G,B` (linear, >= 0).
    fn from_str(s: &str) -> Result<Self, String> {
        let bad = || {
            format!(
                "background {s:?}: expected env, env:BLUR (0..={MAX_BLUR}), black or colour:R,G,B"
            )
        };
        if s == "env" {
            return Ok(Background::Environment { blur: 0 });
        }
        if s == "black" {
            return Ok(Background::Colour([0.0; 3]));
        }
        if let Some(b) = s.strip_prefix("env:") {
            let blur: u32 = b.parse().map_err(|_| bad())?;
            if blur > MAX_BLUR {
                return Err(bad());
            }
            return Ok(Background::Environment { blur });
        }
        let rgb = s.strip_prefix("colour:").ok_or_else(bad)?;
        let v: Vec<f32> = rgb
            .split(',')
            .map(|c| c.trim().parse::<f32>())
            .collect::<Result<_, _>>()
            .map_err(|_| bad())?;
        match v[..] {
            [r, g, b] if v.iter().all(|c| c.is_finite() && *c >= 0.0) => {
                Ok(Background::Colour([r, g, b]))
            }
            _ => Err(bad()),
        }
    }
}

/// The cube the background shows for `blur`: the environment's own at
/// level 0, box-filtered to `max(M / 2^blur, 1)` texels a side above.
pub fn background_cube(cube: &Cubemap, blur: u32) -> Cubemap {
    let m = (cube.size >> blur).max(1);
    if m == cube.size {
        return cube.clone();
    }
    cube.resampled(m)
}

/// The world-space ray direction through the centre of pixel `(x, y)` of a
/// `width x height` image.
pub fn camera_ray(camera: &Camera, width: u32, height: u32, x: u32, y: u32) -> DVec3 {
    let ndc = DVec2::new(
        (x as f64 + 0.5) / width as f64 * 2.0 - 1.0,
        (y as f64 + 0.5) / height as f64 * 2.0 - 1.0,
    );
    camera.ray_direction(width as f64 / height as f64, ndc)
}

/// The background's radiance at pixel `(x, y)`: `scale` times the cube
/// along the camera ray (the environment), or the colour.
pub fn background_radiance(
    camera: &Camera,
    (width, height): (u32, u32),
    (x, y): (u32, u32),
    cube: &Cubemap,
    scale: f64,
) -> [f64; 3] {
    let d = camera_ray(camera, width, height, x, y);
    sample_bilinear(cube.size, &cube.texels, d).map(|v| v * scale)
}

/// What a ray with unit direction `d` that meets no surface sees, as the
/// background pass draws it: `background`'s colour, or `scale` times the
/// blurred cube of `cube` (the environment's; black without one). Build
/// once per image: the blurred cube is made here.
pub fn background_along(
    background: Background,
    cube: Option<&Cubemap>,
    scale: f64,
) -> impl Fn(DVec3) -> [f64; 3] + Sync {
    let (colour, cube) = match (background, cube) {
        (Background::Colour(c), _) => (c.map(|v| v as f64), None),
        (Background::Environment { blur }, Some(cube)) => {
            ([0.0; 3], Some(background_cube(cube, blur)))
        }
        (Background::Environment { .. }, None) => ([0.0; 3], None),
    };
    move |d| match &cube {
        Some(c) => sample_bilinear(c.size, &c.texels, d).map(|v| v * scale),
        None => colour,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_parse_and_round_trip() {
        for s in ["env", "env:3", "black", "colour:0.5,1,0"] {
            let b: Background = s.parse().unwrap();
            assert_eq!(b.to_string().parse::<Background>().unwrap(), b);
        }
        for bad in [
            "env:9",
            "colour:1,2",
            "colour:-1,0,0",
            "colour:nan,0,0",
            "grey",
        ] {
            assert!(bad.parse::<Background>().is_err(), "{bad}");
        }
    }
}
