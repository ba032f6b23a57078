//! What a frame leaves out when its scene does not need it (the
//! `Omissions` of `RenderSettings`; docs/math.md section 9) changes no
//! pixel: each skips only terms that are exactly zero. Every omission is
//! compared, bit for bit, with the same frame rendered with it turned off,
//! on a scene where it applies, and the scene is checked to be lit. The
//! light limit is a clear error.

#![allow(clippy::needless_range_loop)] // in gpu_common: per-channel loops

mod gpu_common;
mod map_cache;

use closedlight::render::{Frame, Omissions, RenderSettings, shaded_lights};
use closedlight::scene::Scene;
use closedlight::shading::Emitter;
use closedlight::technique::AreaMethod;
use glam::DVec3;

/// The demo with 8 lights on a ring facing the sphere and 8 above
/// everything facing up (nothing in front of them: culled), shadows off.
fn scene(specular: bool) -> Scene {
    let mut scene = closedlight::scene::demo::scene().unwrap();
    scene.environment = None;
    scene.lights.clear();
    for k in 0..8 {
        let phi = std::f64::consts::TAU * k as f64 / 8.0;
        let c = DVec3::new(2.5 * phi.cos(), 2.0, 2.5 * phi.sin());
        let axis = -c.normalize();
        let e1 = axis.cross(DVec3::Y).normalize();
        let e2 = axis.cross(e1).normalize();
        let l = Emitter::new(c - 0.5 * (e1 + e2), e1, e2, [3.0; 3]).unwrap();
        assert!(
            l.edge1().cross(l.edge2()).dot(axis) > 0.0,
            "faces the sphere"
        );
        scene.lights.push(l);
        scene.lights.push(
            Emitter::new(
                DVec3::new(-3.0 + k as f64, 6.0, -0.5),
                DVec3::new(0.0, 0.0, 1.0),
                DVec3::new(0.5, 0.0, 0.0),
                [50.0; 3],
            )
            .unwrap(),
        );
    }
    if !specular {
        for o in &mut scene.objects {
            o.material.specular = [0.0; 3];
        }
    }
    scene
}

fn frame(scene: &Scene, area: AreaMethod, omit: Omissions) -> Frame {
    gpu_common::render_with(
        scene,
        None,
        &RenderSettings {
            width: 48,
            height: 36,
            area_method: Some(area),
            shadows: closedlight::render::Shadows::Off,
            omit,
            ..RenderSettings::default()
        },
    )
}

#[test]
fn every_omission_leaves_the_image_bit_identical() {
    // Bit-identical, not within a tolerance: what each omission skips adds
    // exactly +0 (a kernel of a light behind the pixel or below its
    // horizon, a lobe times a zero specular colour), so any difference is a
    // term that was not zero.
    type Off = fn(&mut Omissions);
    let cases: [(&str, bool, AreaMethod, Off); 6] = [
        ("specular", false, AreaMethod::PhongExact, |o| {
            o.specular = false
        }),
        ("punctual loop", true, AreaMethod::LambertExact, |o| {
            o.punctual_loop = false
        }),
        ("light culling", true, AreaMethod::PhongExact, |o| {
            o.light_culling = false
        }),
        ("horizon early out", true, AreaMethod::PhongExact, |o| {
            o.horizon_early_out = false
        }),
        // On the demo under its one light, whose plane no object comes
        // near (the ring's tilted planes meet the floor): the near-plane
        // forms would run on no pixel.
        ("near-plane forms", true, AreaMethod::PhongExact, |o| {
            o.planar_forms = false
        }),
        // phong-ltc keeps Lambert's near-plane form for its stretched light.
        ("near-plane forms, ltc", true, AreaMethod::PhongLtc, |o| {
            o.planar_forms = false
        }),
    ];
    for (what, specular, area, off) in cases {
        let scene = if what.starts_with("near-plane forms") {
            let mut demo = closedlight::scene::demo::scene().unwrap();
            demo.environment = None;
            demo
        } else {
            scene(specular)
        };
        let with = frame(&scene, area, Omissions::ALL);
        let mut o = Omissions::ALL;
        off(&mut o);
        let without = frame(&scene, area, o);
        if what != "light culling" {
            // Culling changes the light buffer, not the shader.
            assert_ne!(
                with.variant, without.variant,
                "{what}: a different variant ran"
            );
        }
        let lit = with
            .beauty
            .iter()
            .filter(|p| p[3] > 0.0 && p[0] > 0.05)
            .count();
        let covered = with.beauty.iter().filter(|p| p[3] > 0.0).count();
        assert!(
            lit * 2 > covered,
            "{what}: only {lit} of {covered} pixels lit"
        );
        for (i, (a, b)) in with.beauty.iter().zip(&without.beauty).enumerate() {
            assert!(
                a.iter().zip(b).all(|(x, y)| x.to_bits() == y.to_bits()),
                "{what}: pixel {i}: {a:?} with the omission, {b:?} without"
            );
        }
    }
}

#[test]
fn culling_removes_exactly_the_lights_that_face_away_from_every_object() {
    let scene = scene(true);
    let bounds: Vec<_> = scene
        .objects
        .iter()
        .filter_map(|o| closedlight::render::scene_gpu::mesh_bounds(&o.mesh))
        .collect();
    let kept = shaded_lights(&scene.lights, &bounds, true);
    assert_eq!(kept.len(), 8);
    assert!(kept.iter().all(|l| l.corner().y < 5.0), "the ring stays");
    assert_eq!(shaded_lights(&scene.lights, &bounds, false).len(), 16);
    // A two-sided light is never culled.
    let mut two = scene.lights.clone();
    two[1] = two[1].clone().two_sided(true);
    assert_eq!(shaded_lights(&two, &bounds, true).len(), 9);
}

#[test]
fn more_lights_than_the_limit_is_a_clear_error() {
    let mut scene = scene(true);
    let one = scene.lights[0].clone();
    scene.lights = vec![one; closedlight::render::layout::MAX_AREA_LIGHTS as usize + 1];
    let mut guard = gpu_common::renderer()
        .lock()
        .unwrap_or_else(|e| e.into_inner());
    let (_, r) = &mut *guard;
    let err = r
        .render(&scene, None, &RenderSettings::default())
        .unwrap_err()
        .to_string();
    assert!(err.contains("257 lights; at most 256"), "{err}");
    assert!(!err.contains('\n'), "{err}");
}

#[test]
fn fused_tonemap_writes_the_bytes_the_separate_pass_writes() {
    // A PNG-only frame runs the display transform inside the lighting pass;
    // a frame that also reads back HDR keeps the separate tonemap pass. Same
    // f32 input, same GLSL function, so the 8-bit images must agree; one
    // unit of the last place is allowed on at most 0.5% of pixels for a
    // compiler contracting a multiply-add differently in the two shaders.
    let mut scene = scene(true);
    scene.environment = closedlight::scene::demo::scene().unwrap().environment;
    let map = &closedlight::scene::demo::bundled_maps()[0];
    let env = closedlight::env::Environment::load(
        &closedlight::env::EnvSource::Equirect(map.clone()),
        16,
        Some(map_cache::cache()),
        &mut |_, _, _| {},
    )
    .ok();
    assert!(env.is_some());
    for (tonemap, ev) in [
        (closedlight::render::tonemap::Tonemap::PbrNeutral, 0.0),
        (closedlight::render::tonemap::Tonemap::Aces, 1.5),
    ] {
        let settings = |readback| RenderSettings {
            width: 48,
            height: 36,
            area_method: Some(AreaMethod::PhongExact),
            env_method: Some(closedlight::technique::EnvMethod::Sh(2)),
            shadows: closedlight::render::Shadows::Off,
            tonemap,
            exposure_ev: ev,
            readback,
            ..RenderSettings::default()
        };
        let fused = gpu_common::render_with(
            &scene,
            env.as_ref(),
            &settings(closedlight::render::Readback {
                ldr: true,
                hdr: false,
                gbuffer: false,
            }),
        );
        let separate = gpu_common::render_with(
            &scene,
            env.as_ref(),
            &settings(closedlight::render::Readback::ALL),
        );
        assert!(fused.variant.fused_tonemap && !separate.variant.fused_tonemap);
        let mut off_by_one = 0;
        for (i, (a, b)) in fused.ldr.iter().zip(&separate.ldr).enumerate() {
            for c in 0..4 {
                let d = (a[c] as i32 - b[c] as i32).abs();
                assert!(d <= 1, "{tonemap:?}: pixel {i}: {a:?} vs {b:?}");
                off_by_one += d as usize;
            }
        }
        assert!(
            off_by_one * 200 <= fused.ldr.len(),
            "{off_by_one} values off by one"
        );
        let lit = fused.ldr.iter().filter(|p| p[0] > 20).count();
        assert!(lit * 2 > fused.ldr.len(), "the frame is lit: {lit}");
    }
}

#[test]
fn near_planes_are_found_exactly_where_an_object_reaches_a_lights_plane() {
    use closedlight::render::near_light_planes;
    // A unit light at y = 2 emitting down (edge1 x edge2 along -y).
    let light = Emitter::new(
        DVec3::new(-0.5, 2.0, -0.5),
        DVec3::new(1.0, 0.0, 0.0),
        DVec3::new(0.0, 0.0, 1.0),
        [1.0; 3],
    )
    .unwrap();
    let bx = |lo: [f64; 3], hi: [f64; 3]| (DVec3::from(lo), DVec3::from(hi));
    let lights = [light.clone()];
    // A floor 2 below, 4 wide: its farthest corner is 3.5 from the light's
    // centre, so the wedge there is 0.05 (3.5 + 1.41) = 0.25 high: not near.
    assert!(!near_light_planes(
        &lights,
        &[bx([-2.0, 0.0, -2.0], [2.0, 0.0, 2.0])]
    ));
    // A wall reaching up to 1e-3 below the light's plane: near.
    assert!(near_light_planes(
        &lights,
        &[bx([-2.0, 0.0, -0.6], [2.0, 1.999, -0.6])]
    ));
    // A ceiling just above the light, behind it: not near for a one-sided
    // light, near for a two-sided one.
    let ceiling = [bx([-2.0, 2.01, -2.0], [2.0, 2.01, 2.0])];
    assert!(!near_light_planes(&lights, &ceiling));
    assert!(near_light_planes(
        &[light.clone().two_sided(true)],
        &ceiling
    ));
    // A ceiling in the light's own plane counts (depth-reconstructed
    // positions may land just in front of it).
    assert!(near_light_planes(
        &lights,
        &[bx([-2.0, 2.0, -2.0], [2.0, 2.0, 2.0])]
    ));
    // A far floor that the plane's 0.05 wedge reaches: 0.5 below the plane
    // but 12 away.
    assert!(near_light_planes(
        &lights,
        &[bx([10.0, 1.5, -1.0], [12.0, 1.5, 1.0])]
    ));
}
