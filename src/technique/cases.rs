//! The light configurations every area method is measured and tested on:
//! random lights at a fixed `d^2/A` ([`cases_at`]) and the named stiff
//! cases ([`stiff_cases`]). Fixtures of `report`, `report gpu-stiff` and
//! `tests/area_stiff.rs`.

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
    let sq = |corner: DVec3, e1: DVec3, e2: DVec3| Emitter::new(corner, e1, e2, [1.0; 3]).unwrap();
    // A unit square at height 1 facing down (-z), centred over `x0`.
    let above = |x0: f64, size: f64, height: f64| {
        sq(
            DVec3::new(x0 - size / 2.0, -size / 2.0, height),
            DVec3::new(0.0, size, 0.0),
            DVec3::new(size, 0.0, 0.0),
        )
    };
    let toward = |l: &Emitter| (l.corner() + (l.edge1() + l.edge2()) * 0.5).normalize();
    let case = |name: &str, light: Emitter, n: DVec3, r: Option<DVec3>, s: u32| {
        let r = r.unwrap_or_else(|| toward(&light));
        Case {
            name: name.into(),
            light,
            p: DVec3::ZERO,
            n: n.normalize(),
            r,
            s,
        }
    };
    let z = DVec3::Z;
    // A light standing on the horizon: corner at z = 0, tilted 30 degrees.
    let standing = sq(
        DVec3::new(0.5, -0.5, 0.0),
        DVec3::new(0.0, 1.0, 0.0),
        DVec3::new(0.5, 0.0, 0.866_025_403_784_438_6),
    );
    let standing = Emitter::new(
        standing.corner(),
        standing.edge2(),
        standing.edge1(),
        [1.0; 3],
    )
    .map(|l| {
        if l.normal().dot(-l.corner()) > 0.0 {
            l
        } else {
            standing.clone()
        }
    })
    .unwrap();
    // Corner exactly on the horizon, the rest above it.
    let corner_on = {
        let c = DVec3::new(0.3, 0.2, 0.0);
        let e1 = DVec3::new(0.8, 0.0, 0.6);
        let e2 = DVec3::new(0.0, 0.9, 0.4);
        let l = sq(c, e1, e2);
        if l.normal().dot(-c) > 0.0 {
            l
        } else {
            sq(c, e2, e1)
        }
    };
    let parallel = |tilt: f64| {
        // edge1 along x with n.e1 = tilt; the light crosses the horizon
        let c = DVec3::new(-0.5, 0.8, -0.3);
        let e1 = DVec3::new(1.0, 0.0, tilt);
        let e2 = DVec3::new(0.0, 0.2, 1.0);
        let l = sq(c, e1, e2);
        if l.normal().dot(-c) > 0.0 {
            l
        } else {
            sq(c, e2, e1)
        }
    };
    let off_axis_small = above(0.0, 0.05, 2.0);
    let r30 = DVec3::new(30f64.to_radians().sin(), 0.0, 30f64.to_radians().cos());
    let edge_mid = {
        let l = above(0.3, 1.0, 1.0);
        (l.corner() + l.edge1() * 0.5).normalize()
    };
    vec![
        case("corner exactly on the horizon", corner_on, z, None, 20),
        case(
            "edge parallel to the horizon, n.e1 = 0",
            parallel(0.0),
            z,
            None,
            20,
        ),
        case(
            "edge parallel to the horizon, n.e1 = 1e-12",
            parallel(1e-12),
            z,
            None,
            20,
        ),
        case(
            "light standing on the horizon (edge in it)",
            standing,
            z,
            None,
            20,
        ),
        case(
            "area 1e-12 at distance 1",
            above(0.2, 1e-6, 1.0),
            z,
            None,
            20,
        ),
        case("area 1e6 at distance 1", above(0.0, 1e3, 1.0), z, None, 20),
        case(
            "distance 1e-6 (unit light)",
            above(0.0, 1.0, 1e-6),
            z,
            None,
            20,
        ),
        case(
            "distance 1e6 (unit light)",
            above(0.0, 1.0, 1e6),
            z,
            None,
            20,
        ),
        case("shininess 0", above(0.4, 1.0, 1.5), z, None, 0),
        case("shininess 1", above(0.4, 1.0, 1.5), z, None, 1),
        case("shininess 1e3", above(0.4, 1.0, 1.5), z, None, 1000),
        case("shininess 1e4", above(0.4, 1.0, 1.5), z, None, 10000),
        case(
            "grazing normal (89.9 deg to the light)",
            above(0.0, 0.5, 2.0),
            DVec3::new(1.0, 0.0, 0.001745),
            None,
            20,
        ),
        case(
            "normal exactly perpendicular to the light's centre",
            above(0.0, 0.5, 2.0),
            DVec3::X,
            None,
            20,
        ),
        case(
            "R exactly on the light's edge",
            above(0.3, 1.0, 1.0),
            z,
            Some(edge_mid),
            50,
        ),
        case(
            "small light 30 deg off the lobe axis, s = 100",
            off_axis_small,
            z,
            Some(r30),
            100,
        ),
    ]
}
