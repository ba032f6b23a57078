//! Error budgets (docs/math.md section 15) on the GPU, validation on:
//! `lambert-auto:EPS` and `phong-auto:EPS` render scenes whose every
//! pixel is within the budget of the exact method, by the report's
//! per-pixel measure `max_c |x - r| / (|r| + 1e-3 peak)` against the f64
//! oracle of `lambert-exact` / `phong-exact` on the same G-buffer. The
//! budget bounds the method's error; the shader's f32 error adds to it, so
//! each scene also renders the exact method and the stated tolerance is
//! `EPS` plus that frame's own worst error.

#![allow(clippy::needless_range_loop)] // in gpu_common: per-channel loops

mod gpu_common;

use closedlight::render::error::{frame_error, reference_image};
use closedlight::render::{Frame, RenderSettings, Shadows};
use closedlight::scene::Scene;
use closedlight::shading::Emitter;
use closedlight::technique::AreaMethod;
use glam::DVec3;

fn frame(scene: &Scene, m: AreaMethod) -> Frame {
    gpu_common::render_with(
        scene,
        None,
        &RenderSettings {
            width: 96,
            height: 72,
            area_method: Some(m),
            env_method: None,
            env_phong_method: None,
            shadows: Shadows::Off,
            readback: closedlight::render::Readback::ALL,
            ..RenderSettings::default()
        },
    )
}

/// The demo's sphere and floor, no map: under the demo's own light
/// (`far = false`; near: d^2/A about 4 over the sphere) or under sixteen
/// small lights 4 to 4.6 above it (d^2/A 300 to 2000), far enough for the
/// cheap forms at the looser budgets.
fn scene(far: bool) -> Scene {
    let mut scene = closedlight::scene::demo::scene().unwrap();
    scene.environment = None;
    if far {
        scene.lights.clear();
        for i in 0..4 {
            for j in 0..4 {
                let (x, z) = (-2.0 + 1.2 * i as f64, -2.0 + 1.2 * j as f64);
                let y = 4.0 + 0.3 * ((i + j) % 3) as f64;
                scene.lights.push(
                    Emitter::new(
                        DVec3::new(x, y, z),
                        DVec3::new(0.15, 0.0, 0.0),
                        DVec3::new(0.0, 0.0, 0.12),
                        [300.0, 290.0, 280.0],
                    )
                    .unwrap(),
                );
            }
        }
    }
    scene
}

/// The worst pixel error of `m`'s frame against `exact`'s f64 oracle.
fn worst(scene: &Scene, m: AreaMethod, exact: AreaMethod) -> (f64, Frame) {
    let f = frame(scene, m);
    let reference = reference_image(&f, scene, Some(exact), None, None, None);
    (frame_error(&f, &reference, "exact").1.rel_max, f)
}

#[test]
fn every_pixel_is_within_the_budget_of_the_exact_method() {
    for (name, far) in [("near", false), ("far", true)] {
        let scene = scene(far);
        for (exact, auto) in [
            (
                AreaMethod::LambertExact,
                AreaMethod::LambertAuto as fn(usize) -> AreaMethod,
            ),
            (AreaMethod::PhongExact, AreaMethod::PhongAuto),
        ] {
            let (f32_err, _) = worst(&scene, exact, exact);
            // The exact methods' own frames (measured: 4.2e-5 and 3.1e-5
            // near; 1.0e-4 and 4.3e-4 under the sixteen small far lights).
            assert!(
                f32_err < 1e-3,
                "{name} {exact}: the exact frame is {f32_err:e} off"
            );
            for p in 2..=5 {
                let eps = 10f64.powi(-p);
                let (e, _) = worst(&scene, auto(p as usize), exact);
                eprintln!(
                    "{name} {}: worst {e:.2e} (exact frame {f32_err:.2e})",
                    auto(p as usize)
                );
                assert!(
                    e <= eps + f32_err,
                    "{name} {}: worst pixel {e:e} > {eps:e} + {f32_err:e}",
                    auto(p as usize)
                );
            }
        }
    }
}

#[test]
fn far_lights_take_the_cheap_forms_at_a_loose_budget() {
    // At 1e-2 the sixteen far lights' E is by the point form on most of
    // the frame, so the frame differs from lambert-exact's (and from the
    // tightest budget's, which keeps the exact form).
    let scene = scene(true);
    let exact = frame(&scene, AreaMethod::LambertExact);
    let loose = frame(&scene, AreaMethod::LambertAuto(2));
    let tight = frame(&scene, AreaMethod::LambertAuto(6));
    let differs = |a: &Frame, b: &Frame| {
        a.beauty
            .iter()
            .zip(&b.beauty)
            .filter(|(x, y)| x != y)
            .count()
    };
    let n = exact.beauty.len();
    assert!(
        differs(&exact, &loose) > n / 4,
        "{} of {n}",
        differs(&exact, &loose)
    );
    assert!(
        differs(&exact, &tight) < n / 100,
        "{} of {n}",
        differs(&exact, &tight)
    );
}
