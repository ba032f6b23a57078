//! Every Vulkan object is destroyed, on success and on every error path:
//! device creation failing after each of its steps, pipeline creation
//! failing at each of its calls, and whole frames. With validation on, the
//! layer reports objects still alive when their device is destroyed (the
//! control test shows that it does), and gpu-allocator's report of live
//! allocations goes to the same log; the log is shared with the test so it
//! is read after the device is gone.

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
