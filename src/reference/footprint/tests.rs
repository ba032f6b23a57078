//! The footprint reference against pixel coverage known in closed form: an
//! emitting square (radiance 1, nothing else lit) seen by an orthographic
//! camera over a black background, so that each pixel's reference is the
//! share of its filter's weight on the square. The box filter's share is
//! the area of the pixel clipped by the square's four edges
//! ([`clip_unit_square`], exact); the tent's, for a square along the
//! image's axes, the product of the tent's one-dimensional masses over the
//! square's two intervals (the tent is separable).

use super::*;
use crate::geometry::clip::{clip_unit_square, uv_double_area};
use crate::scene::material::Material;
use crate::scene::mesh::Mesh;
use crate::scene::{Camera, Object, Projection};

const W: u32 = 16;
const H: u32 = 12;
/// A pixel's side in world units (the view is 2 high).
const PX: f64 = 2.0 / H as f64;
const CENTRE: [f64; 2] = [0.02, 0.04];
const HALF: f64 = 0.3;

/// The square's corners, counter-clockwise in the world's xy plane,
/// turned by `turn` radians about its centre.
fn corners(turn: f64) -> [[f64; 2]; 4] {
    let (s, c) = turn.sin_cos();
    [[-1.0, -1.0], [1.0, -1.0], [1.0, 1.0], [-1.0, 1.0]].map(|[a, b]| {
        [
            CENTRE[0] + HALF * (c * a - s * b),
            CENTRE[1] + HALF * (s * a + c * b),
        ]
    })
}

fn square_scene(turn: f64) -> Scene {
    let q = corners(turn);
    let vertices = q
        .iter()
        .map(|p| [p[0] as f32, p[1] as f32, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0])
        .collect();
    Scene {
        camera: Camera {
            position: DVec3::new(0.0, 0.0, 5.0),
            target: DVec3::ZERO,
            up: DVec3::Y,
            projection: Projection::Orthographic { height: 2.0 },
        },
        environment: None,
        objects: vec![Object {
            name: "square".into(),
            mesh: Mesh {
                vertices,
                indices: vec![0, 1, 2, 0, 2, 3],
                tangents: Vec::new(),
            },
            material: Material {
                emissive: [1.0; 3],
                ..Material::default()
            },
        }],
        lights: Vec::new(),
        punctual_lights: Vec::new(),
        warnings: Vec::new(),
    }
}

/// The world point of image point `(u, v)` of pixel `(col, row)`, `u`
/// right and `v` down the pixel in `[0, 1]`.
fn world(col: u32, row: u32, u: f64, v: f64) -> [f64; 2] {
    [
        -(W as f64) * PX / 2.0 + PX * (col as f64 + u),
        1.0 - PX * (row as f64 + v),
    ]
}

/// The box filter's share of pixel `(col, row)` on the square: the pixel
/// clipped by each edge's half-plane (a function linear in `u, v`).
fn box_coverage(q: &[[f64; 2]; 4], col: u32, row: u32) -> f64 {
    let o = world(col, row, 0.0, 0.0);
    let edges: [[f64; 3]; 4] = std::array::from_fn(|k| {
        let (a, b) = (q[k], q[(k + 1) % 4]);
        let e = [b[0] - a[0], b[1] - a[1]];
        // cross(e, P - a) with P = o + PX (u, -v).
        [
            e[0] * (o[1] - a[1]) - e[1] * (o[0] - a[0]),
            -e[1] * PX,
            -e[0] * PX,
        ]
    });
    let poly = clip_unit_square::<f64, 4>(edges);
    poly.fan().map(|t| uv_double_area(&t)).sum::<f64>() / 2.0
}

/// The tent's mass over `[lo, hi]` (pixels from the centre).
fn tent_mass(lo: f64, hi: f64) -> f64 {
    let cdf = |d: f64| {
        let d = d.clamp(-1.0, 1.0);
        if d < 0.0 {
            (1.0 + d).powi(2) / 2.0
        } else {
            1.0 - (1.0 - d).powi(2) / 2.0
        }
    };
    cdf(hi) - cdf(lo)
}

/// The tent's share of pixel `(col, row)` on the unturned square.
fn tent_coverage(col: u32, row: u32) -> f64 {
    let c = world(col, row, 0.5, 0.5);
    let (x0, x1) = (CENTRE[0] - HALF, CENTRE[0] + HALF);
    let (y0, y1) = (CENTRE[1] - HALF, CENTRE[1] + HALF);
    // World y falls as the offset grows down the image.
    tent_mass((x0 - c[0]) / PX, (x1 - c[0]) / PX) * tent_mass((c[1] - y1) / PX, (c[1] - y0) / PX)
}

/// A share within 1e-15 of 0 or 1 (rounding of an exact 0 or 1) as that.
fn snap(share: f64) -> f64 {
    if share < 1e-15 {
        0.0
    } else if share > 1.0 - 1e-15 {
        1.0
    } else {
        share
    }
}

fn reference(scene: &Scene, grid: u32, filter: PixelFilter) -> FootprintImage {
    let surfaces = SceneSurfaces::new(scene).unwrap();
    let lights = Lights {
        area: None,
        textured: None,
        env: None,
        shadow: None,
    };
    footprint_image(
        scene,
        &surfaces,
        (W, H),
        Footprint { grid, filter },
        lights,
        &|_| [0.0; 3],
    )
}

/// Worst and RMS error against `want` over the pixels an edge crosses,
/// after checking that the others are exact and the regions are right.
fn errors(img: &FootprintImage, want: &dyn Fn(u32, u32) -> f64) -> (f64, f64) {
    let (mut worst, mut sq, mut n) = (0.0f64, 0.0, 0);
    for row in 0..H {
        for col in 0..W {
            let i = (row * W + col) as usize;
            let (got, w) = (img.radiance[i][0], want(col, row));
            if w == 0.0 || w == 1.0 {
                // Wholly off or on: every ray agrees, exactly.
                assert_eq!(got, w, "pixel ({col}, {row})");
                let region = [Region::Background, Region::Interior][w as usize];
                assert_eq!(img.region[i], region, "pixel ({col}, {row})");
            } else {
                assert_eq!(
                    img.region[i],
                    Region::Silhouette,
                    "pixel ({col}, {row}) {w}"
                );
                worst = worst.max((got - w).abs());
                sq += (got - w).powi(2);
                n += 1;
            }
        }
    }
    assert!(n >= 12, "{n} edge pixels");
    (worst, (sq / n as f64).sqrt())
}

/// Turned 23 degrees, box filter: at M = 64 (256 x 256 rays on the edge
/// pixels) every pixel within 1e-3 of its exact coverage (stratified
/// sampling across an edge: RMS about 0.5 (4M)^-1.5 = 1.2e-4, so 1e-3 is
/// eight of those). Every pixel the lattice calls a silhouette is one the
/// square's edges cross, and every such pixel is found, even those an
/// edge barely clips (the lattice has the pixel's corners). The error
/// falls at the stratified rate: the RMS from M = 4 to 16 by at least 5
/// (the rate promises 8; 4 would be the grid's 1/M; the RMS over about
/// 30 pixels is itself uncertain by about 15%).
#[test]
fn a_turned_square_edge_has_its_closed_form_coverage() {
    let turn = 23f64.to_radians();
    let scene = square_scene(turn);
    let q = corners(turn);
    let want = |c, r| snap(box_coverage(&q, c, r));
    let (worst, _) = errors(&reference(&scene, 64, PixelFilter::Box), &want);
    assert!(worst < 1e-3, "M = 64: worst {worst:.2e}");
    let (_, rms4) = errors(&reference(&scene, 4, PixelFilter::Box), &want);
    let (_, rms16) = errors(&reference(&scene, 16, PixelFilter::Box), &want);
    assert!(
        rms4 > 5.0 * rms16,
        "RMS {rms4:.2e} at M = 4, {rms16:.2e} at 16"
    );
}

/// Unturned, tent filter (radius one pixel: each pixel's weight reaches
/// its neighbours, so pixels next to an edge are silhouettes too): within
/// 1e-3 of the product of the tent's masses at M = 64, as above.
#[test]
fn a_square_under_the_tent_has_the_tents_mass_over_it() {
    let scene = square_scene(0.0);
    let want = |c, r| snap(tent_coverage(c, r));
    let (worst, rms) = errors(&reference(&scene, 64, PixelFilter::Tent), &want);
    assert!(worst < 1e-3, "M = 64: worst {worst:.2e} (RMS {rms:.2e})");
}
