//! The light configurations every area method is measured and tested on:
//! random lights at a fixed `d^2/A` ([`cases_at`]) and the named stiff
//! cases ([`stiff_cases`]), and the regimes `report gpu-stiff` sweeps
//! ([`area_regimes`]). Fixtures of `report`, `report gpu-stiff`, the error
//! bounds' tests and `tests/area_stiff.rs`; they hold lights, not methods.

use crate::rng::Rng;
use crate::shading::Emitter;
use glam::DVec3;

/// One shading configuration.
#[derive(Debug, Clone)]
pub struct Case {
    pub name: String,
    pub light: Emitter,
    pub p: DVec3,
    pub n: DVec3,
    pub r: DVec3,
    pub s: u32,
}

fn orthonormal(n: DVec3) -> (DVec3, DVec3) {
    let a = if n.x.abs() < 0.9 { DVec3::X } else { DVec3::Y };
    let t = n.cross(a).normalize();
    (t, n.cross(t))
}

/// Random unit-area lights at a fixed `d^2/A` (distance to the centre), within
/// 70 degrees of the normal `+z` at `p = 0`, tilted up to 45 degrees from facing
/// `p`, aspect 1:2 to 2:1; the lobe axis `R` within ~15 degrees of the light.
pub fn cases_at(d2_over_a: f64, s: u32, count: usize, seed: u64) -> Vec<Case> {
    let mut rng = Rng::new(seed);
    let n = DVec3::Z;
    (0..count)
        .map(|i| {
            let cos_max = 70f64.to_radians().cos();
            let z = rng.range(cos_max, 1.0);
            let phi = rng.range(0.0, std::f64::consts::TAU);
            let rr = (1.0 - z * z).sqrt();
            let dir = DVec3::new(rr * phi.cos(), rr * phi.sin(), z);
            let centre = dir * d2_over_a.sqrt();
            let tilt = rng.range(0.0, 45f64.to_radians());
            let (t, b) = orthonormal(-dir);
            let az = rng.range(0.0, std::f64::consts::TAU);
            let nl = -dir * tilt.cos() + (t * az.cos() + b * az.sin()) * tilt.sin();
            let (u1, u2) = orthonormal(nl);
            let aspect = rng.range(0.5, 2.0);
            let (e1, e2) = (u1 * aspect.sqrt(), u2 / aspect.sqrt());
            let (e1, e2) = if e1.cross(e2).dot(nl) > 0.0 {
                (e1, e2)
            } else {
                (e2, e1)
            };
            let light = Emitter::new(centre - (e1 + e2) * 0.5, e1, e2, [1.0; 3])
                .expect("unit-area light is valid");
            let r = (dir + rng.unit_vector() * 0.25).normalize();
            let r = if r.dot(n) > 0.0 { r } else { dir };
            Case {
                name: format!("random-{i}"),
                light,
                p: DVec3::ZERO,
                n,
                r,
                s,
            }
        })
        .collect()
}

/// The named stiff configurations every method must survive (also used by
/// `tests/area_stiff.rs`). `p = 0`, `n = +z` unless the case is about them.
pub fn stiff_cases() -> Vec<Case> {
    let z = DVec3::Z;
    let c = |name: &str, light: Emitter, n: DVec3, r: Option<DVec3>, s: u32| {
        case(name.to_string(), light, n, r, s)
    };
    let (corner_on, standing) = horizon_lights();
    let r30 = DVec3::new(30f64.to_radians().sin(), 0.0, 30f64.to_radians().cos());
    let edge_mid = {
        let l = above(0.3, 1.0, 1.0);
        (l.corner() + l.edge1() * 0.5).normalize()
    };
    let mut out = vec![
        c("corner exactly on the horizon", corner_on, z, None, 20),
        c(
            "edge parallel to the horizon, n.e1 = 0",
            parallel(0.0),
            z,
            None,
            20,
        ),
        c(
            "edge parallel to the horizon, n.e1 = 1e-12",
            parallel(1e-12),
            z,
            None,
            20,
        ),
        c(
            "light standing on the horizon (edge in it)",
            standing,
            z,
            None,
            20,
        ),
        c(
            "area 1e-12 at distance 1",
            above(0.2, 1e-6, 1.0),
            z,
            None,
            20,
        ),
        c("area 1e6 at distance 1", above(0.0, 1e3, 1.0), z, None, 20),
        c(
            "distance 1e-6 (unit light)",
            above(0.0, 1.0, 1e-6),
            z,
            None,
            20,
        ),
        c(
            "distance 1e6 (unit light)",
            above(0.0, 1.0, 1e6),
            z,
            None,
            20,
        ),
    ];
    for (name, s) in [("0", 0), ("1", 1), ("1e3", 1000), ("1e4", 10000)] {
        out.push(c(
            &format!("shininess {name}"),
            above(0.4, 1.0, 1.5),
            z,
            None,
            s,
        ));
    }
    out.extend([
        c(
            "grazing normal (89.9 deg to the light)",
            above(0.0, 0.5, 2.0),
            DVec3::new(1.0, 0.0, 0.001745),
            None,
            20,
        ),
        c(
            "normal exactly perpendicular to the light's centre",
            above(0.0, 0.5, 2.0),
            DVec3::X,
            None,
            20,
        ),
        c(
            "R exactly on the light's edge",
            above(0.3, 1.0, 1.0),
            z,
            Some(edge_mid),
            50,
        ),
        c(
            "small light 30 deg off the lobe axis, s = 100",
            above(0.0, 0.05, 2.0),
            z,
            Some(r30),
            100,
        ),
    ]);
    out
}

/// `square(c, e1, e2)`, its edges swapped if it would face away from the origin.
fn facing_origin(c: DVec3, e1: DVec3, e2: DVec3) -> Emitter {
    let l = square(c, e1, e2);
    if l.normal().dot(-c) > 0.0 {
        l
    } else {
        square(c, e2, e1)
    }
}

/// A light crossing the horizon of `n = z` with `edge1` along x at
/// `n.e1 = tilt`.
fn parallel(tilt: f64) -> Emitter {
    let c = DVec3::new(-0.5, 0.8, -0.3);
    facing_origin(c, DVec3::new(1.0, 0.0, tilt), DVec3::new(0.0, 0.2, 1.0))
}

/// A light with one corner exactly on the horizon of `n = z`, the rest
/// above it; and one standing on it (an edge in it, tilted 30 degrees).
fn horizon_lights() -> (Emitter, Emitter) {
    let corner_on = facing_origin(
        DVec3::new(0.3, 0.2, 0.0),
        DVec3::new(0.8, 0.0, 0.6),
        DVec3::new(0.0, 0.9, 0.4),
    );
    let standing = square(
        DVec3::new(0.5, -0.5, 0.0),
        DVec3::new(0.0, 1.0, 0.0),
        DVec3::new(0.5, 0.0, 0.866_025_403_784_438_6),
    );
    let swapped = square(standing.corner(), standing.edge2(), standing.edge1());
    let standing = if swapped.normal().dot(-swapped.corner()) > 0.0 {
        swapped
    } else {
        standing
    };
    (corner_on, standing)
}

/// A unit-radiance light on `corner`, `e1`, `e2` (a valid one: fixtures only).
pub fn square(corner: DVec3, e1: DVec3, e2: DVec3) -> Emitter {
    Emitter::new(corner, e1, e2, [1.0; 3]).expect("a valid test light")
}

/// A square of side `size` at height `h` above `p = 0` facing down, its
/// centre at `(x0, 0, h)`.
pub fn above(x0: f64, size: f64, h: f64) -> Emitter {
    square(
        DVec3::new(x0 - size / 2.0, -size / 2.0, h),
        DVec3::new(0.0, size, 0.0),
        DVec3::new(size, 0.0, 0.0),
    )
}

/// A case at `p = 0`; `r` defaults to the direction of the light's centre.
pub fn case(name: String, light: Emitter, n: DVec3, r: Option<DVec3>, s: u32) -> Case {
    let to = (light.corner() + (light.edge1() + light.edge2()) * 0.5).normalize();
    Case {
        name,
        light,
        p: DVec3::ZERO,
        n: n.normalize(),
        r: r.unwrap_or(to),
        s,
    }
}

/// The area regimes: named stiff cases and sweeps, then random lights.
pub fn area_regimes() -> Vec<(String, Vec<Case>)> {
    let named = stiff_cases();
    let pick = |names: &[&str]| -> Vec<Case> {
        named
            .iter()
            .filter(|c| names.iter().any(|n| c.name.starts_with(n)))
            .cloned()
            .collect()
    };
    let mut out = vec![(
        "horizon through a corner, along an edge".to_string(),
        pick(&["corner exactly", "light standing"]),
    )];
    out.extend(scale_regimes());
    let (centred, off): (Vec<Case>, Vec<Case>) = touching_cases()
        .into_iter()
        .partition(|c| c.name.contains("centre"));
    out.push((
        "light nearly touching p, over its centre".to_string(),
        centred,
    ));
    out.push(("light nearly touching p, off its centre".to_string(), off));
    out.push((
        "random lights nearly touching p at a corner or an edge".to_string(),
        touching_edge_cases(200, 3801),
    ));
    out.push((
        "random lights seen edge-on".to_string(),
        edge_on_cases(240, 3802),
    ));
    out.push(("grazing normal".to_string(), grazing_cases()));
    out.push((
        "lobe: R on the light's edge, small light off the lobe axis".to_string(),
        pick(&["R exactly", "small light"]),
    ));
    out.push(("shininess 0 .. 1e4".to_string(), shininess_cases()));
    out.extend(random_regimes());
    out
}

/// Edges near parallel to the horizon, areas 1e-12 .. 1e6, distances
/// 1e-6 .. 1e6.
fn scale_regimes() -> Vec<(String, Vec<Case>)> {
    let z = DVec3::Z;
    // Edges 0 and 1e-12 .. 1e-3 from parallel to the horizon.
    let parallel: Vec<Case> = [0.0, 1e-12, 1e-9, 1e-6, 1e-3]
        .iter()
        .map(|&t| {
            let c = DVec3::new(-0.5, 0.8, -0.3);
            let (e1, e2) = (DVec3::new(1.0, 0.0, t), DVec3::new(0.0, 0.2, 1.0));
            let l = square(c, e1, e2);
            let l = if l.normal().dot(-c) > 0.0 {
                l
            } else {
                square(c, e2, e1)
            };
            case(format!("edge n.e1 = {t:e}"), l, z, None, 20)
        })
        .collect();
    let areas: Vec<Case> = (-12..=6)
        .step_by(3)
        .map(|e| {
            let a = 10f64.powi(e);
            case(
                format!("area 1e{e}"),
                above(0.2, a.sqrt(), 1.0),
                z,
                None,
                20,
            )
        })
        .collect();
    let mut distances = Vec::new();
    for e in -6..=6 {
        let d = 10f64.powi(e);
        distances.push(case(
            format!("distance 1e{e}"),
            above(0.0, 1.0, d),
            z,
            None,
            20,
        ));
        // Off to the side by 0.7 of the light: the horizon cuts it when near.
        distances.push(case(
            format!("distance 1e{e}, offset"),
            above(0.7, 1.0, d),
            DVec3::new(0.3, 0.0, 1.0),
            None,
            20,
        ));
    }
    vec![
        ("edge near parallel to the horizon".to_string(), parallel),
        ("area 1e-12 .. 1e6 at distance 1".to_string(), areas),
        ("distance 1e-6 .. 1e6 (unit light)".to_string(), distances),
    ]
}

/// The light straight above along z, the normal 89 .. 90 degrees from it.
fn grazing_cases() -> Vec<Case> {
    [89.0f64, 89.9, 89.99, 89.999, 90.0]
        .iter()
        .map(|&deg| {
            let t = deg.to_radians();
            case(
                format!("normal {deg} deg from the light"),
                above(0.0, 0.5, 2.0),
                DVec3::new(t.sin(), 0.0, t.cos()),
                None,
                20,
            )
        })
        .collect()
}

/// `s = 0 .. 1e4`, with `R` toward the light and on its edge.
fn shininess_cases() -> Vec<Case> {
    [0u32, 1, 24, 100, 1000, 10000]
        .iter()
        .flat_map(|&s| {
            let l = above(0.4, 1.0, 1.5);
            let edge = (l.corner() + l.edge1() * 0.5).normalize();
            [
                case(format!("s = {s}"), l.clone(), DVec3::Z, None, s),
                case(format!("s = {s}, R on an edge"), l, DVec3::Z, Some(edge), s),
            ]
        })
        .collect()
}

/// Random lights within 70 degrees of `n`, the shininess sweep where the
/// f32 trinomial fails, and the same lights with the normal turned at random.
fn random_regimes() -> Vec<(String, Vec<Case>)> {
    let mut random = Vec::new();
    for (i, &q) in [0.25, 1.0, 4.0, 16.0, 64.0].iter().enumerate() {
        for (j, &s) in [1u32, 24, 100].iter().enumerate() {
            random.extend(
                cases_at(q, s, 60, 500 + (i * 3 + j) as u64)
                    .into_iter()
                    .map(|c| Case {
                        name: format!("d2/A = {q}, s = {s}, {}", c.name),
                        ..c
                    }),
            );
        }
    }
    let mut out = vec![(
        "random lights within 70 deg of n".to_string(),
        random.clone(),
    )];
    // Where the f32 trinomial fails: the same lights at one d^2/A, by s.
    for s in [1u32, 4, 8, 12, 16, 20, 24, 32, 48, 64, 100] {
        out.push((
            format!("shininess sweep, d2/A = 4, s = {s}"),
            cases_at(4.0, s, 40, 900 + s as u64),
        ));
    }
    // The same lights with the normal turned at random: most cross the horizon.
    let mut rng = Rng::new(91);
    let turned: Vec<Case> = random
        .iter()
        .map(|c| {
            let n = rng.unit_vector();
            let n = if n.dot(c.light.corner() - c.p) > 0.0 {
                n
            } else {
                -n
            };
            Case { n, ..c.clone() }
        })
        .collect();
    out.push(("random lights, random normals".to_string(), turned));
    out
}

/// Lights nearly touching a point `p` away from the origin, turned at
/// random: `p` 1e-6 .. 1e-3 in front of the light's centre, and 1e-4 and
/// 1e-3 in front of a point inside it, on its edge or at its corner, so
/// that the light's centre relative to `p` is small against (or, off the
/// centre, its height is small against) the coordinates it is computed
/// from. The constant-distance models' `1/d^4` amplifies every bit lost
/// there (docs/math.md section 1). Height 0 is left out: with the inputs
/// rounded to f32, which side of the light `p` is on is decided by the
/// rounding, and the paper's value there is that of a point 1e-8 away.
pub fn touching_cases() -> Vec<Case> {
    let mut rng = Rng::new(2501);
    let mut out = Vec::new();
    // (u, v) of the point's foot on the light, from its centre, in edges,
    // and the heights above it.
    let feet: [(&str, f64, f64, &[f64]); 4] = [
        ("centre", 0.0, 0.0, &[1e-6, 1e-5, 1e-4, 1e-3]),
        ("inside", 0.3, -0.2, &[1e-4, 1e-3]),
        ("edge", 0.5, 0.1, &[1e-4, 1e-3]),
        ("corner", 0.5, 0.5, &[1e-4, 1e-3]),
    ];
    for k in 0..6 {
        let nl = rng.unit_vector();
        let a = if nl.x.abs() < 0.9 { DVec3::X } else { DVec3::Y };
        let t = nl.cross(a).normalize();
        let b = nl.cross(t);
        let (e1, e2) = (t * rng.range(0.5, 2.0), b * rng.range(0.5, 2.0));
        // e1 x e2 along nl: the light emits toward nl.
        let p = DVec3::new(
            rng.range(-2.0, 2.0),
            rng.range(-2.0, 2.0),
            rng.range(-2.0, 2.0),
        );
        let n = (-nl + rng.unit_vector() * 0.3).normalize();
        for (foot, u, v, heights) in feet {
            for &d in heights {
                let centre = p - nl * d - e1 * u - e2 * v;
                let light = square(centre - (e1 + e2) * 0.5, e1, e2);
                let to = (centre - p).normalize();
                out.push(Case {
                    name: format!("light {k}, {foot}, height {d:e}"),
                    light,
                    p,
                    n,
                    r: to,
                    s: 20,
                });
            }
        }
    }
    out
}

/// A random light (edges 0.5 .. 2 at a random orientation, emitting toward
/// its normal) and a random point `p` with coordinates up to 2: what the
/// harder regimes below place against each other.
fn random_light(rng: &mut Rng) -> (DVec3, DVec3, DVec3, DVec3) {
    let nl = rng.unit_vector();
    let (t, b) = orthonormal(nl);
    // A parallelogram: e2 leans up to 30 degrees off the perpendicular.
    let lean = rng.range(-0.5, 0.5);
    let e1 = t * rng.range(0.5, 2.0);
    let e2 = (b + t * lean).normalize() * rng.range(0.5, 2.0);
    let p = DVec3::new(
        rng.range(-2.0, 2.0),
        rng.range(-2.0, 2.0),
        rng.range(-2.0, 2.0),
    );
    (nl, e1, e2, p)
}

/// A normal at `p` turned at random away from the direction to `centre`
/// (by a random vector up to 1.2 long: from head-on to past the light's
/// side), so the horizon crosses the light on many cases and leaves it
/// wholly below on some.
fn turned_normal(rng: &mut Rng, to: DVec3) -> DVec3 {
    (to.normalize() + rng.unit_vector() * rng.range(0.0, 1.2)).normalize()
}

/// Random lights nearly touching `p` at a corner or an edge (issue 38's
/// harder regime): the point's foot on the light's plane at a corner or at
/// a random point of an edge, or off it by `0.3 .. 3` heights inside or
/// outside, at heights `1e-7 .. 1e-3`; the normal turned at random. Seeded:
/// the same cases every run. Rounding the inputs to f32 moves the height
/// by up to about `1e-7` (coordinates up to 2): at the nominal `1e-7` the
/// heights spread around it and a few cases fall behind the light (0 on
/// both sides; the tests count the lit ones).
pub fn touching_edge_cases(count: usize, seed: u64) -> Vec<Case> {
    let mut rng = Rng::new(seed);
    let heights = [1e-7, 1e-6, 1e-5, 1e-4, 1e-3];
    (0..count)
        .map(|i| {
            let (nl, e1, e2, p) = random_light(&mut rng);
            let d = heights[i % heights.len()];
            let at_corner = (i / heights.len()) % 2 == 0;
            // (u, v) of the foot in the light's own coordinates.
            let (mut u, mut v) = if at_corner {
                (0.0, 0.0)
            } else {
                (rng.range(0.05, 0.95), 0.0)
            };
            let off = d * rng.range(0.3, 3.0) * if rng.uniform() < 0.5 { -1.0 } else { 1.0 };
            if rng.uniform() < 0.5 {
                v += off / e2.length();
                if at_corner {
                    u += off / e1.length();
                }
            }
            // Which corner or edge, by symmetry: flip u and/or v.
            if rng.uniform() < 0.5 {
                u = 1.0 - u;
            }
            if rng.uniform() < 0.5 {
                v = 1.0 - v;
            }
            let corner = p - nl * d - e1 * u - e2 * v;
            let light = square(corner, e1, e2);
            let centre = corner + (e1 + e2) * 0.5;
            let n = turned_normal(&mut rng, centre - p);
            Case {
                name: format!(
                    "{} {i}, height {d:e}",
                    if at_corner { "corner" } else { "edge" }
                ),
                light,
                p,
                n,
                r: (centre - p).normalize(),
                s: 20,
            }
        })
        .collect()
}

/// Random lights seen edge-on (issue 38's harder regime): `p` at heights
/// `1e-7 .. 1e-2` light sizes above the light's plane, its foot `0.5 .. 10`
/// light sizes beside the light's edge in a random direction; the normal
/// turned at random about the light's centre. Seeded; the f32 rounding of
/// the inputs spreads the smallest heights as in [`touching_edge_cases`].
pub fn edge_on_cases(count: usize, seed: u64) -> Vec<Case> {
    let mut rng = Rng::new(seed);
    let heights = [1e-7, 1e-6, 1e-5, 1e-4, 1e-3, 1e-2];
    let sides = [0.5, 1.5, 4.0, 10.0];
    (0..count)
        .map(|i| {
            let (nl, e1, e2, p) = random_light(&mut rng);
            let size = e1.length().max(e2.length());
            let d = heights[i % heights.len()] * size;
            let side = sides[(i / heights.len()) % sides.len()] * size;
            let phi = rng.range(0.0, std::f64::consts::TAU);
            let (t, b) = orthonormal(nl);
            let dir = t * phi.cos() + b * phi.sin();
            // Half the light's extent along dir, from its centre.
            let reach = 0.5 * (e1.dot(dir).abs() + e2.dot(dir).abs());
            let centre = p - nl * d - dir * (reach + side);
            let light = square(centre - (e1 + e2) * 0.5, e1, e2);
            let n = turned_normal(&mut rng, centre - p);
            Case {
                name: format!(
                    "edge-on {i}, height {:e}, {} sizes beside",
                    d / size,
                    side / size
                ),
                light,
                p,
                n,
                r: (centre - p).normalize(),
                s: 20,
            }
        })
        .collect()
}
