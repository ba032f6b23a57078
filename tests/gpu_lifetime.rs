//! Every Vulkan object is destroyed, on success and on every error path:
//! device creation failing after each of its steps, pipeline creation
//! failing at each of its calls, and whole frames. With validation on, the
//! layer reports objects still alive when their device is destroyed (the
//! control test shows that it does), and gpu-allocator's report of live
//! allocations goes to the same log; the log is shared with the test so it
//! is read after the device is gone. And a frame remakes only what changed
//! (the renderer's counts of rebuilt state).

use closedlight::gpu::{CREATION_STEPS, Gpu, GpuError, GpuOptions, MessageLog};
use closedlight::render::{RenderSettings, Renderer};
use std::sync::Arc;

fn validated(log: &MessageLog, fail_after: Option<&'static str>) -> Result<Arc<Gpu>, GpuError> {
    Gpu::new(&GpuOptions {
        validation: true,
        log: Some(log.clone()),
        fail_after,
        ..Default::default()
    })
}

fn messages(log: &MessageLog) -> Vec<String> {
    std::mem::take(&mut *log.lock().unwrap())
}

#[test]
fn the_layer_reports_an_object_left_alive() {
    // Control: without it, an empty log below could mean the detector is off.
    let log = MessageLog::default();
    let gpu = validated(&log, None).expect("Vulkan with validation (see .ci/run)");
    // SAFETY: a plain sampler, deliberately never destroyed.
    let _leaked = unsafe {
        gpu.device
            .create_sampler(&ash::vk::SamplerCreateInfo::default(), None)
            .unwrap()
    };
    drop(gpu);
    let msgs = messages(&log);
    assert!(
        msgs.iter().any(|m| m.contains("VkSampler")),
        "expected a report of the leaked sampler, got {msgs:#?}"
    );
}

#[test]
fn device_creation_failing_after_any_step_leaks_nothing() {
    for step in CREATION_STEPS {
        let log = MessageLog::default();
        match validated(&log, Some(step)) {
            Err(GpuError::Injected(s)) => assert_eq!(s, step),
            Err(e) => panic!("{step}: unexpected error {e}"),
            Ok(_) => panic!("{step}: the injected failure did not happen"),
        }
        let msgs = messages(&log);
        assert!(msgs.is_empty(), "after a failure at {step}: {msgs:#?}");
    }
}

#[test]
fn pipeline_creation_failing_at_any_call_leaks_nothing() {
    for step in [
        "vkCreateDescriptorSetLayout",
        "vkCreatePipelineLayout",
        "vkCreateShaderModule",
        "vkCreateGraphicsPipelines",
    ] {
        let log = MessageLog::default();
        let gpu = validated(&log, None).unwrap();
        gpu.inject_fault(step);
        match Renderer::new(&gpu) {
            Err(e) => assert!(e.to_string().contains(step), "{step}: {e}"),
            Ok(_) => panic!("{step}: the injected failure did not happen"),
        }
        drop(gpu);
        let msgs = messages(&log);
        assert!(msgs.is_empty(), "after a failure at {step}: {msgs:#?}");
    }
}

#[test]
fn frames_leave_nothing_alive() {
    let log = MessageLog::default();
    let gpu = validated(&log, None).unwrap();
    let mut renderer = Renderer::new(&gpu).unwrap();
    // The demo without its map (no environment passed): geometry, lights, textures.
    let scene = closedlight::scene::demo::scene().unwrap();
    let settings = RenderSettings {
        width: 48,
        height: 32,
        ..RenderSettings::default()
    };
    for _ in 0..2 {
        renderer.render(&scene, None, &settings).unwrap();
    }
    // A resize recreates the targets; the old ones must go.
    let bigger = RenderSettings {
        width: 64,
        ..settings.clone()
    };
    renderer.render(&scene, None, &bigger).unwrap();
    assert!(messages(&log).is_empty());
    drop(renderer);
    drop(gpu);
    let msgs = messages(&log);
    assert!(msgs.is_empty(), "{msgs:#?}");
}

#[test]
fn a_frame_remakes_only_what_changed() {
    let log = MessageLog::default();
    let gpu = validated(&log, None).unwrap();
    let mut renderer = Renderer::new(&gpu).unwrap();
    let mut scene = closedlight::scene::demo::scene().unwrap();
    let settings = RenderSettings {
        width: 40,
        height: 30,
        area_method: Some(closedlight::technique::AreaMethod::LambertExact),
        ..RenderSettings::default()
    };
    let stats = |r: &Renderer| {
        let s = r.stats();
        (
            s.target_builds,
            s.scene_uploads,
            s.env_buffer_builds,
            s.descriptor_set_builds,
            s.lighting_variants,
        )
    };
    renderer.render(&scene, None, &settings).unwrap();
    assert_eq!(stats(&renderer), (1, 1, 1, 1, 1));
    // The camera and a light move, the materials change: nothing is remade.
    for i in 0..3 {
        scene.camera.position.x += 0.1 * i as f64;
        scene.objects[0].material.albedo = [0.1 * i as f64, 0.5, 0.5];
        let l = &scene.lights[0];
        scene.lights[0] = closedlight::shading::Emitter::new(
            l.corner() + glam::DVec3::X * 0.1,
            l.edge1(),
            l.edge2(),
            l.radiance().unwrap(),
        )
        .unwrap();
        renderer.render(&scene, None, &settings).unwrap();
    }
    assert_eq!(stats(&renderer), (1, 1, 1, 1, 1));
    // A resize remakes the targets and the sets that point at them.
    let bigger = RenderSettings {
        width: 48,
        ..settings.clone()
    };
    renderer.render(&scene, None, &bigger).unwrap();
    assert_eq!(stats(&renderer), (2, 1, 1, 2, 1));
    // New geometry is uploaded again; another method compiles one more variant.
    scene.objects.pop();
    let phong = RenderSettings {
        area_method: Some(closedlight::technique::AreaMethod::PhongExact),
        ..bigger.clone()
    };
    renderer.render(&scene, None, &phong).unwrap();
    assert_eq!(stats(&renderer), (2, 2, 1, 3, 2));
    // Warming the motion tier's frame makes its variant and nothing else;
    // its frame then compiles nothing (the preview warms it in its first
    // frame, so that the first moving one does not stall).
    let tier = closedlight::render::budget::motion_settings(&phong, 2);
    assert_ne!(tier.area_method, phong.area_method);
    renderer.warm(&scene, None, &tier).unwrap();
    assert_eq!(stats(&renderer), (2, 2, 1, 3, 3));
    renderer.render(&scene, None, &tier).unwrap();
    assert_eq!(stats(&renderer).4, 3);
    assert!(messages(&log).is_empty());
}

#[test]
fn frames_after_probes_in_one_renderer_pass_validation() {
    // The probe's variants live in the renderer's map of lighting
    // pipelines; a frame's descriptor set was once allocated from
    // whichever pipeline the map (in random order) gave first, so a probe
    // variant's layout crashed the validation layer in about half the
    // processes that probed before rendering (tests/budgets.rs). Seven
    // probe variants before each frame: the old code picked one of them
    // with probability 7/8 a set rebuild.
    use closedlight::render::probe::{ProbeInput, ProbeMethod};
    use closedlight::technique::AreaMethod;
    let log = MessageLog::default();
    let gpu = validated(&log, None).unwrap();
    let mut renderer = Renderer::new(&gpu).unwrap();
    let input = [ProbeInput {
        light: Some(closedlight::render::probe::ProbeRect {
            corner: glam::DVec3::new(-0.5, -0.5, 1.0),
            edge1: glam::DVec3::Y,
            edge2: glam::DVec3::X,
            radiance: [1.0; 3],
        }),
        ..ProbeInput::env(glam::DVec3::Z)
    }];
    for m in closedlight::technique::area::gpu_methods()
        .into_iter()
        .take(7)
    {
        let lobe = m.is_phong();
        let probe = ProbeMethod::Area { method: m, lobe };
        renderer.probe(probe, &input, 1).unwrap();
    }
    let scene = closedlight::scene::demo::scene().unwrap();
    for area in [AreaMethod::LambertExact, AreaMethod::PhongExact] {
        let settings = RenderSettings {
            width: 32,
            height: 24,
            area_method: Some(area),
            ..RenderSettings::default()
        };
        renderer.render(&scene, None, &settings).unwrap();
    }
    let msgs = messages(&log);
    assert!(msgs.is_empty(), "{msgs:#?}");
}
