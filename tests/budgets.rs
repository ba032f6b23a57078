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
mod map_cache;

use closedlight::reference::image::{frame_error, reference_image};
use closedlight::render::{Frame, RenderSettings, Shadows};
use closedlight::scene::Scene;
use closedlight::shading::Emitter;
use closedlight::technique::AreaMethod;
use glam::DVec3;

/// `m`'s frame of `scene`, its forms chosen per light and frame where
/// `per_light` (the default), else per pixel.
fn frame_by(scene: &Scene, m: AreaMethod, per_light: bool) -> Frame {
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
            budgets_per_pixel: !per_light,
            ..RenderSettings::default()
        },
    )
}

fn frame(scene: &Scene, m: AreaMethod) -> Frame {
    frame_by(scene, m, true)
}

/// The demo's sphere and floor, no map: under the demo's own light
/// (`far = false`; near: d^2/A about 4 over the sphere) or under sixteen
/// small lights 4 to 4.6 above it (d^2/A 300 to 2000), far enough for the
/// cheap forms at the looser budgets where each pixel chooses.
fn scene(far: bool) -> Scene {
    scene_of(far, 1.0)
}

/// As [`scene`], the far lights' edges times `shrink` (their power kept).
fn scene_of(far: bool, shrink: f64) -> Scene {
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
                        DVec3::new(0.15 * shrink, 0.0, 0.0),
                        DVec3::new(0.0, 0.0, 0.12 * shrink),
                        [300.0, 290.0, 280.0].map(|l| l / (shrink * shrink)),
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
    worst_by(scene, m, exact, true)
}

fn worst_by(scene: &Scene, m: AreaMethod, exact: AreaMethod, per_light: bool) -> (f64, Frame) {
    let f = frame_by(scene, m, per_light);
    let reference = reference_image(&f, scene, Some(exact), None, None, None);
    (frame_error(&f, &reference, "exact").1.rel_max, f)
}

#[test]
fn every_pixel_is_within_the_budget_of_the_exact_method() {
    // The forms chosen per light and frame (the default) on the near, far
    // and tiny-light scenes; chosen per pixel on the far one, where its
    // pixels take cheap forms.
    for (name, far, shrink, per_light) in [
        ("near", false, 1.0, true),
        ("far", true, 1.0, true),
        ("tiny", true, 0.05, true),
        ("far, per pixel", true, 1.0, false),
    ] {
        let scene = scene_of(far, shrink);
        for (exact, auto) in [
            (
                AreaMethod::LambertExact,
                AreaMethod::LambertAuto as fn(usize) -> AreaMethod,
            ),
            (AreaMethod::PhongExact, AreaMethod::PhongAuto),
        ] {
            // The tiny lights' S: phong-exact's own frame is 2.9e-2 off
            // its f64 oracle at a tenth of the far lights' size (at s = 40
            // on the sphere's side, about 1e-3 too much S; docs/math.md
            // section 15.1), so the tiny scene checks lambert-auto alone
            // (phong-auto's per-light path is that E and phong-exact's S).
            if name == "tiny" && exact == AreaMethod::PhongExact {
                continue;
            }
            let (f32_err, _) = worst(&scene, exact, exact);
            // The exact methods' own frames (measured: 4.2e-5 and 3.1e-5
            // near; 1.0e-4 and 4.3e-4 under the sixteen small far lights).
            assert!(
                f32_err < 1e-3,
                "{name} {exact}: the exact frame is {f32_err:e} off"
            );
            for p in 2..=5 {
                let eps = 10f64.powi(-p);
                let (e, _) = worst_by(&scene, auto(p as usize), exact, per_light);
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
    // Chosen per pixel, at 1e-2 the sixteen far lights' E is by the point
    // form on most of the frame, so the frame differs from lambert-exact's
    // (and from the tightest budget's, which keeps the exact form).
    let scene = scene(true);
    let exact = frame(&scene, AreaMethod::LambertExact);
    let loose = frame_by(&scene, AreaMethod::LambertAuto(2), false);
    let tight = frame_by(&scene, AreaMethod::LambertAuto(6), false);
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

#[test]
fn a_frame_shades_a_whole_light_by_one_form() {
    // Per light and frame (docs/math.md section 15.1), from the objects'
    // boxes: the tiny lights' E is within 1e-2 by the paper's model over
    // every box, so each takes it at every pixel, and lambert-auto:2's
    // frame is lambert-paper-mean's; the demo's near light varies over the
    // view, which lavapipe (a CPU device, where this suite runs) shades
    // exactly, so the frame is lambert-exact's (a GPU would choose per
    // pixel there). Same pixels to f32 rounding (1e-6 relative; the
    // forms are the same functions at other call sites).
    use closedlight::render::scene_gpu::mesh_bounds;
    use closedlight::technique::area::choice::{FrameForm, LightChoice};
    let same = |a: &Frame, b: &Frame| {
        a.beauty
            .iter()
            .zip(&b.beauty)
            .map(|(x, y)| {
                (0..3)
                    .map(|c| (x[c] - y[c]).abs() as f64 / (y[c].abs() as f64 + 1e-12))
                    .fold(0.0, f64::max)
            })
            .fold(0.0, f64::max)
    };
    let choices = |scene: &Scene| -> Vec<LightChoice> {
        let boxes: Vec<_> = scene
            .objects
            .iter()
            .filter_map(|o| mesh_bounds(&o.mesh))
            .collect();
        scene
            .lights
            .iter()
            .map(|l| AreaMethod::LambertAuto(2).light_choice(l, &boxes))
            .collect()
    };
    let tiny = scene_of(true, 0.05);
    assert!(choices(&tiny).iter().all(|c| *c == LightChoice::PAPER_E));
    let auto = frame(&tiny, AreaMethod::LambertAuto(2));
    let paper = frame(
        &tiny,
        AreaMethod::LambertPaper(closedlight::shading::DistanceModel::Mean),
    );
    let exact = frame(&tiny, AreaMethod::LambertExact);
    let d = same(&auto, &paper);
    assert!(d < 1e-6, "tiny: {d:e} from lambert-paper-mean");
    assert!(
        same(&auto, &exact) > 1e-5,
        "tiny: the paper's model is the exact form's"
    );
    let near = scene(false);
    assert_eq!(choices(&near)[0].e, FrameForm::Varies);
    let d = same(
        &frame(&near, AreaMethod::LambertAuto(2)),
        &frame(&near, AreaMethod::LambertExact),
    );
    assert!(d < 1e-6, "near: {d:e} from lambert-exact");
}

#[test]
fn environment_budgets_hold_on_the_gpu() {
    // env-auto:1e-P and env-dct-auto:1e-P (docs/math.md section 5.5) through
    // the lighting shader (`probe`, validation on) at 4,000 random normals
    // none of which chose them, on the studio map at the default M = 64:
    // every normal's `max_c |E - E_ref| / Ebar_c` is within the budget,
    // E_ref the exact f64 texel sum. The shader's own f32 error is below
    // 5e-5 of E (tests/gpu_render.rs), under the 20% the budget keeps for
    // the error between the normals that chose. Where a budget is refused
    // on the map, the refusal is checked instead (no candidate measures
    // within it).
    use closedlight::render::probe::{ProbeInput, ProbeMethod, as_shader_sees};
    use closedlight::technique::EnvMethod;
    use closedlight::technique::env::budget::MEASURED_SHARE;
    let path = closedlight::scene::demo::bundled_maps()[0].clone();
    let env = closedlight::env::Environment::load(
        &closedlight::env::EnvSource::Equirect(path),
        closedlight::env::DEFAULT_CUBE_SIZE,
        Some(map_cache::cache()),
        &mut |_, _, _| {},
    )
    .unwrap();
    let ebar = env.mean_irradiance();
    let normals: Vec<DVec3> = closedlight::report::env::random_normals(4000, 0x5eed)
        .into_iter()
        .map(as_shader_sees)
        .collect();
    let reference: Vec<[f64; 3]> = normals.iter().map(|&n| env.reference(n)).collect();
    let inputs: Vec<ProbeInput> = normals.iter().map(|&n| ProbeInput::env(n)).collect();
    let mut checked = 0;
    for method in [
        EnvMethod::Auto(1),
        EnvMethod::Auto(2),
        EnvMethod::Auto(3),
        EnvMethod::DctAuto(1),
        EnvMethod::DctAuto(2),
    ] {
        let eps = 10f64.powi(-(method.param().unwrap() as i32));
        let chosen = match method {
            EnvMethod::Auto(p) => env.auto_choice(p).map(|c| c.method.to_string()),
            EnvMethod::DctAuto(p) => env.dct_auto_choice(p).map(|c| format!("K {:?}", c.ks)),
            _ => unreachable!(),
        };
        let chosen = match chosen {
            Ok(c) => c,
            Err(e) => {
                let floor = env.measured_error(EnvMethod::Dct(env.cube.size)).unwrap();
                assert!(floor > MEASURED_SHARE * eps, "{method} refused: {e}");
                eprintln!("{method}: refused ({e})");
                continue;
            }
        };
        let out = {
            let mut guard = gpu_common::renderer()
                .lock()
                .unwrap_or_else(|e| e.into_inner());
            let (gpu, r) = &mut *guard;
            let out = r
                .probe(ProbeMethod::Env { method, env: &env }, &inputs, 1)
                .unwrap();
            let msgs = gpu.validation_messages();
            assert!(msgs.is_empty(), "validation layer: {msgs:#?}");
            out
        };
        let mut worst = 0.0f64;
        for (g, r) in out.values.iter().zip(&reference) {
            for ch in 0..3 {
                worst = worst.max((g[ch] as f64 - r[ch]).abs() / ebar[ch]);
            }
        }
        eprintln!("{method} ({chosen}): worst GPU |E - E_ref| / Ebar {worst:.2e}");
        assert!(worst <= eps, "{method} ({chosen}): {worst:e} > {eps:e}");
        checked += 1;
    }
    // The loose budgets are met on this map: the test is not vacuous.
    assert!(checked >= 4, "{checked} budgets checked");
}
