//! The procedural daylight sky (docs/math.md section 18): the dome against
//! an independent implementation of Preetham et al.'s model, the sun's
//! position against geometry known in closed form, and the sky's cubemap
//! against the dome and sun integrated apart from it.

use closedlight::env::Environment;
use closedlight::env::sky::{self, Dome, Sky};
use glam::DVec3;
use std::f64::consts::PI;

/// `(T, theta_s, theta, phi (deg), [Y, x, y])`: the dome's values computed
/// by a Python transcription of Mitsuba 0.5's `src/luminaires/sky.cpp`,
/// run once for this table. That code carries Preetham's own C code's
/// coefficients to 5 digits (for instance `0.17872 T - 1.46303` where the
/// paper's Appendix 2 prints `0.1787 T - 1.4630`, and `0.00165` where it
/// prints `0.00166`); ours are the paper's. The view is at azimuth `phi`
/// from the sun's.
const MITSUBA: [(f64, f64, f64, f64, [f64; 3]); 10] = [
    (
        3.0,
        30.0,
        0.0,
        0.0,
        [1.041309e+01, 2.533931e-01, 2.597102e-01],
    ),
    (
        3.0,
        30.0,
        45.0,
        0.0,
        [1.881810e+01, 2.708606e-01, 2.800326e-01],
    ),
    (
        3.0,
        30.0,
        80.0,
        90.0,
        [8.827513e+00, 2.808832e-01, 2.969365e-01],
    ),
    (
        3.0,
        30.0,
        60.0,
        180.0,
        [6.332264e+00, 2.440753e-01, 2.592828e-01],
    ),
    (
        2.0,
        60.0,
        30.0,
        0.0,
        [7.622611e+00, 2.553567e-01, 2.587087e-01],
    ),
    (
        2.0,
        60.0,
        85.0,
        45.0,
        [2.385533e+01, 3.071400e-01, 3.140450e-01],
    ),
    (
        6.0,
        80.0,
        70.0,
        0.0,
        [1.387571e+01, 3.798272e-01, 3.842059e-01],
    ),
    (
        6.0,
        80.0,
        20.0,
        120.0,
        [3.528454e+00, 2.797315e-01, 3.021757e-01],
    ),
    (
        4.0,
        10.0,
        50.0,
        270.0,
        [1.210354e+01, 2.542249e-01, 2.683404e-01],
    ),
    (
        8.0,
        45.0,
        89.0,
        10.0,
        [1.926540e+01, 3.605397e-01, 3.581272e-01],
    ),
];

fn polar(theta_deg: f64, phi_deg: f64) -> DVec3 {
    let (t, p) = (theta_deg.to_radians(), phi_deg.to_radians());
    DVec3::new(t.sin() * p.cos(), t.cos(), t.sin() * p.sin())
}

#[test]
fn the_dome_agrees_with_mitsubas_transcription_of_the_model() {
    // Both coefficient sets are roundings of one fit. The largest
    // difference they make is in the zenith x: its `T^2 theta_s^3` entry
    // differs by 1e-5, which at T = 6 and theta_s = 80 degrees is 9.8e-4
    // of x = 0.38, 2.6e-3 relative. Measured worst: 2.3e-3 (printed).
    let mut worst = 0.0f64;
    for (t, ts, th, ph, want) in MITSUBA {
        let dome = Dome::new(t, polar(ts, 0.0));
        let got = dome.yxy(polar(th, ph)).expect("above the horizon");
        for k in 0..3 {
            let rel = (got[k] - want[k]).abs() / want[k];
            worst = worst.max(rel);
            assert!(
                rel < 3e-3,
                "T {t}, sun {ts}, view ({th}, {ph}): component {k} {} against {}",
                got[k],
                want[k]
            );
        }
    }
    println!("worst relative difference from Mitsuba's coefficients: {worst:.2e}");
    // The zenith is the zenith values exactly: F(0, theta_s) / F(0, theta_s).
    let dome = Dome::new(3.0, polar(30.0, 0.0));
    assert_eq!(dome.yxy(DVec3::Y).unwrap(), dome.zenith);
    assert_eq!(dome.yxy(DVec3::X), None, "the horizon is black");
    assert_eq!(dome.radiance(-DVec3::Y), [0.0; 3]);
}

#[test]
fn the_dome_is_symmetric_about_the_suns_vertical_and_brightest_near_it() {
    let dome = Dome::new(3.0, polar(40.0, 0.0));
    for (th, ph) in [(20.0, 30.0), (70.0, 100.0), (85.0, 170.0)] {
        let (a, b) = (dome.yxy(polar(th, ph)), dome.yxy(polar(th, -ph)));
        let (a, b) = (a.unwrap(), b.unwrap());
        for k in 0..3 {
            assert!(
                (a[k] - b[k]).abs() <= 1e-12 * a[k],
                "{th}, {ph}: {a:?} {b:?}"
            );
        }
    }
    // The circumsolar term: 10 degrees from the sun is brighter than the
    // zenith, 50 degrees from it, and the antisolar sky at the same height.
    let near = dome.yxy(polar(30.0, 0.0)).unwrap()[0];
    let away = dome.yxy(polar(30.0, 180.0)).unwrap()[0];
    assert!(near > 2.0 * away, "near the sun {near}, opposite {away}");
    let white = sky::xyy_to_linear_srgb([0.3127, 0.3290, 1.0]);
    for c in white {
        assert!((c - 1.0).abs() < 1e-3, "D65 white is (1, 1, 1): {white:?}");
    }
}

#[test]
fn the_sun_is_where_spherical_astronomy_puts_it() {
    let elevation = |s: &Sky| s.sun_direction().y.asin().to_degrees();
    // The fit's declination is 0 on day 81 (the equinox): the noon sun's
    // elevation is 90 - latitude, it rises at 6h due east and sets at 18h
    // due west.
    let eq = |hour, lat| Sky::new(hour, 3.0, lat, 81).unwrap();
    assert!((elevation(&eq(12.0, 45.0)) - 45.0).abs() < 1e-9);
    assert!((elevation(&eq(12.0, -30.0)) - 60.0).abs() < 1e-9);
    let rise = eq(6.0, 45.0).sun_direction();
    assert!((rise - DVec3::X).length() < 1e-9, "equinox sunrise {rise}");
    let set = eq(18.0, 45.0).sun_direction();
    assert!((set + DVec3::X).length() < 1e-9, "equinox sunset {set}");
    // Day 172: declination 0.4093 sin(2 pi 91 / 368) = 23.4477 degrees
    // (the true solstice value is 23.44); at 45 N the noon sun stands at
    // 90 - 45 + 23.4477, due south (+z).
    let june = Sky::new(12.0, 3.0, 45.0, 172).unwrap();
    assert!((june.declination().to_degrees() - 23.4477).abs() < 1e-4);
    assert!((elevation(&june) - 68.4477).abs() < 1e-4);
    let noon = june.sun_direction();
    assert!(noon.x.abs() < 1e-12 && noon.z > 0.0, "noon sun {noon}");
    // South of the equator the noon sun is due north (-z).
    let south = Sky::new(12.0, 3.0, -40.0, 172).unwrap().sun_direction();
    assert!(south.z < 0.0);
    // Right-handed: facing the noon sun (+z, south) with +y up, the left
    // hand is +x, east, where the morning sun is: up x toward-sun = left.
    let left = DVec3::Y.cross(noon.with_y(0.0).normalize());
    assert!(
        (left - DVec3::X).length() < 1e-12,
        "left of the noon sun {left}"
    );
    // Mornings are east, afternoons west, mirror images about noon.
    let (am, pm) = (
        Sky::new(9.0, 3.0, 45.0, 172).unwrap().sun_direction(),
        Sky::new(15.0, 3.0, 45.0, 172).unwrap().sun_direction(),
    );
    assert!(am.x > 0.0 && (am.x + pm.x).abs() < 1e-12 && (am.y - pm.y).abs() < 1e-12);
    for d in [rise, noon, south, am] {
        assert!((d.length() - 1.0).abs() < 1e-12);
    }
}

#[test]
fn skies_out_of_the_models_range_are_refused_with_the_reason() {
    let night = Sky::new(2.0, 3.0, 45.0, 172).unwrap_err();
    assert!(night.contains("below the horizon"), "{night}");
    assert!(
        Sky::new(12.0, 1.0, 45.0, 172)
            .unwrap_err()
            .contains("turbidity")
    );
    assert!(Sky::new(12.0, f64::NAN, 45.0, 172).is_err());
    assert!(Sky::new(25.0, 3.0, 45.0, 172).is_err());
    assert!(Sky::new(12.0, 3.0, 95.0, 172).is_err());
    assert!(Sky::new(12.0, 3.0, 45.0, 0).is_err());
    // Polar day: the midnight sun at 80 N in June is up.
    assert!(Sky::new(0.0, 3.0, 80.0, 172).is_ok());
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_closedlight"))
        .args(["render", "--sky", "2", "--out"])
        .arg(std::env::temp_dir().join("closedlight-sky-night.png"))
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert_eq!(err.trim().lines().count(), 1, "one line: {err}");
    assert!(
        err.contains("--sky") && err.contains("below the horizon"),
        "{err}"
    );
}

/// `integral max(0, n.w) L_dome(w) dw` over the upper hemisphere by the
/// midpoint rule in `(phi, cos theta)` (equal solid angle cells), apart
/// from the cube.
fn dome_irradiance(dome: &Dome, n: DVec3, cells: usize) -> [f64; 3] {
    let mut e = [0.0; 3];
    let dw = 2.0 * PI / (cells * 4 * cells) as f64;
    for i in 0..cells {
        let z = (i as f64 + 0.5) / cells as f64;
        let r = (1.0 - z * z).sqrt();
        for j in 0..4 * cells {
            let phi = 2.0 * PI * (j as f64 + 0.5) / (4 * cells) as f64;
            let w = DVec3::new(r * phi.cos(), z, r * phi.sin());
            let l = dome.radiance(w);
            let c = n.dot(w).max(0.0) * dw;
            for k in 0..3 {
                e[k] += l[k] * c;
            }
        }
    }
    e
}

#[test]
fn the_skys_cube_keeps_the_domes_and_the_suns_light() {
    // 10:00 on the June solstice at 45 N: the sun 57.5 degrees up, south-east.
    let sky = Sky::new(10.0, 3.0, 45.0, 172).unwrap();
    let (dome, sun) = (sky.dome(), sky.sun_direction());
    let env = Environment::from_cubemap(sky.cubemap(32), "sky");
    let l_sun = sky.sun_radiance();
    let omega = sky::sun_solid_angle();
    // The sun's colour: blue is scattered out most.
    assert!(l_sun[2] < l_sun[1] && l_sun[1] < l_sun[0], "{l_sun:?}");
    // Flux: the cube's total is the dome's (by quadrature) plus the
    // sun's `L Omega` (deposited exactly).
    let cube = &env.cube;
    let mut total = [0.0; 3];
    for (t, w) in cube.texels.iter().zip(&cube.solid_angle) {
        for k in 0..3 {
            total[k] += t[k] * w;
        }
    }
    let mut dome_flux = [0.0; 3];
    let cells = 400;
    for i in 0..cells {
        let z = (i as f64 + 0.5) / cells as f64;
        let r = (1.0 - z * z).sqrt();
        for j in 0..4 * cells {
            let phi = 2.0 * PI * (j as f64 + 0.5) / (4 * cells) as f64;
            let l = dome.radiance(DVec3::new(r * phi.cos(), z, r * phi.sin()));
            for k in 0..3 {
                dome_flux[k] += l[k] * 2.0 * PI / (4 * cells * cells) as f64;
            }
        }
    }
    for k in 0..3 {
        let want = dome_flux[k] + l_sun[k] * omega;
        let rel = (total[k] - want).abs() / want;
        // The dome's 4 x 4 midpoint rule in each texel and this
        // quadrature's; measured 1e-5.
        assert!(
            rel < 1e-4,
            "channel {k}: flux {} against {want} ({rel:.1e})",
            total[k]
        );
    }
    // Irradiance, by the exact cube reference, against the dome's by
    // quadrature plus the sun's `L Omega max(0, n.s)`, for the horizontal,
    // a wall facing the sun and one facing away. The sun's flux is spread
    // over the texels its disc falls in (1.4 to 2.8 degrees at M = 32), so
    // its cosine moves by up to about sin(angle) 0.03 rad: 2e-2 of it
    // where the sun grazes, less elsewhere.
    let away = DVec3::new(-sun.x, 0.0, -sun.z).normalize();
    for (n, tol) in [(DVec3::Y, 1e-2), (-away, 1e-2), (away, 2e-3)] {
        let got = env.reference(n);
        let e_dome = dome_irradiance(&dome, n, 300);
        for k in 0..3 {
            let want = e_dome[k] + l_sun[k] * omega * n.dot(sun).max(0.0);
            let rel = (got[k] - want).abs() / want;
            assert!(
                rel < tol,
                "n {n}, channel {k}: {} against {want} ({rel:.1e})",
                got[k]
            );
        }
    }
    // The direct sun on the horizontal: 128 klx outside the atmosphere,
    // times the transmittance (about 0.70 at air mass 1.19, T = 3), times
    // sin 57.5 degrees: 70 to 80 klx, as measured clear skies give. The
    // dome's own figure is printed, not asserted (docs/math.md section 18:
    // it is above what measured clear skies give).
    let lum = |c: [f64; 3]| 0.2126 * c[0] + 0.7152 * c[1] + 0.0722 * c[2];
    let direct = lum(l_sun) * omega * sun.y;
    let diffuse = lum(dome_irradiance(&dome, DVec3::Y, 200));
    println!("horizontal: sun {direct:.1} klx, sky {diffuse:.1} klx");
    assert!((70.0..80.0).contains(&direct), "sun {direct} klx");
}

#[test]
fn the_domes_texel_means_converge() {
    // The cube's dome part (sun removed by taking the dome alone) at the
    // default 4 x 4 samples a texel against 16 x 16: the midpoint rule's
    // error, stated in docs/math.md section 18.
    let sky = Sky::new(16.0, 4.0, 30.0, 100).unwrap();
    let dome = sky.dome();
    let m = 16;
    let coarse = sky.cubemap(m);
    let mut worst = 0.0f64;
    let sun_texels: Vec<usize> = (0..6 * m * m)
        .filter(|&i| coarse.texel_direction(i).dot(sky.sun_direction()) > 0.98)
        .collect();
    for i in 0..6 * m * m {
        if sun_texels.contains(&i) || coarse.texel_direction(i).y <= 0.0 {
            continue;
        }
        let corners = coarse.texel_corners(i / (m * m), i % m, (i % (m * m)) / m);
        let mut fine = [0.0; 3];
        let mut wsum = 0.0;
        let n = 16;
        for b in 0..n {
            for a in 0..n {
                let (u, v) = ((a as f64 + 0.5) / n as f64, (b as f64 + 0.5) / n as f64);
                let q = corners[0] + u * (corners[1] - corners[0]) + v * (corners[3] - corners[0]);
                let w = q.length_squared().powf(-1.5);
                let l = dome.radiance(q.normalize());
                for k in 0..3 {
                    fine[k] += w * l[k];
                }
                wsum += w;
            }
        }
        for (c, f) in coarse.texels[i].iter().zip(fine.map(|x| x / wsum)) {
            if f > 0.0 {
                worst = worst.max((c - f).abs() / f);
            }
        }
    }
    println!("worst texel of the dome, 4x4 against 16x16 samples at M = {m}: {worst:.2e}");
    assert!(worst < 5e-3, "{worst}");
}
