//! [`Gpu`]: the instance, the validation messenger, one headless device
//! with one graphics queue, the command pool and the gpu-allocator
//! allocator. Creation is leak-free: each object made so far is owned by a
//! `Partial` that destroys it, in reverse order, if a later step fails.

use super::error::{GpuError, VkContext};
use ash::vk;
use gpu_allocator::MemoryLocation;
use gpu_allocator::vulkan::{
    Allocation, AllocationCreateDesc, AllocationScheme, Allocator, AllocatorCreateDesc,
};
use std::ffi::{CStr, CString, c_void};
use std::mem::ManuallyDrop;
use std::sync::{Arc, Mutex};

/// Validation messages (warnings and errors), shared between the messenger
/// and whoever reads them; a caller may hand in its own to read what is
/// reported while the device is destroyed.
pub type MessageLog = Arc<Mutex<Vec<String>>>;

/// The steps of [`Gpu::new`], in order; [`GpuOptions::fail_after`] names one.
pub const CREATION_STEPS: [&str; 5] = [
    "vkCreateInstance",
    "vkCreateDebugUtilsMessengerEXT",
    "vkCreateDevice",
    "allocator",
    "vkCreateCommandPool",
];

/// How to create the device.
#[derive(Clone, Debug, Default)]
pub struct GpuOptions {
    /// Enable `VK_LAYER_KHRONOS_validation` and record its messages.
    pub validation: bool,
    /// Extra instance extensions (the window-system surface ones, for the
    /// preview; `ash_window::enumerate_required_extensions`).
    pub instance_extensions: Vec<*const std::ffi::c_char>,
    /// Enable `VK_KHR_swapchain` on the device (the preview).
    pub swapchain: bool,
    /// Where validation messages go (default: a new log, see
    /// [`Gpu::validation_messages`]). It outlives the instance, so it also
    /// receives what the layer reports while the instance is destroyed.
    pub log: Option<MessageLog>,
    /// Tests only: fail right after this step of [`CREATION_STEPS`]
    /// succeeded, to check that everything made before is destroyed.
    pub fail_after: Option<&'static str>,
}

type Messenger = (ash::ext::debug_utils::Instance, vk::DebugUtilsMessengerEXT);

pub struct Gpu {
    pub entry: ash::Entry,
    pub instance: ash::Instance,
    debug: Option<Messenger>,
    debug_device: Option<ash::ext::debug_utils::Device>,
    pub physical: vk::PhysicalDevice,
    pub device: ash::Device,
    pub queue: vk::Queue,
    pub queue_family: u32,
    allocator: ManuallyDrop<Mutex<Allocator>>,
    pub(super) command_pool: vk::CommandPool,
    log: MessageLog,
    /// Tests only: the next creation step of this name fails (see [`Gpu::inject_fault`]).
    fault: Mutex<Option<&'static str>>,
    /// Nanoseconds per timestamp tick.
    pub timestamp_period_ns: f64,
    pub device_name: String,
    /// The device is the CPU (`VK_PHYSICAL_DEVICE_TYPE_CPU`: lavapipe), where
    /// compute passes share the cores a CPU precompute would use.
    pub cpu_device: bool,
    /// `maxStorageBufferRange`: the largest storage buffer a shader may
    /// bind, bytes.
    pub max_storage_buffer_range: u64,
    /// The driver's name and version string (`VkPhysicalDeviceDriverProperties`),
    /// e.g. "llvmpipe: Mesa 22.3.6 (LLVM 15.0.6)".
    pub driver: String,
    /// `independentBlend` is on (the device has it): attachments may blend
    /// differently, which accumulation needs (its HDR image blends, the
    /// AOVs do not).
    pub independent_blend: bool,
}

unsafe extern "system" fn debug_callback(
    severity: vk::DebugUtilsMessageSeverityFlagsEXT,
    _types: vk::DebugUtilsMessageTypeFlagsEXT,
    data: *const vk::DebugUtilsMessengerCallbackDataEXT<'_>,
    user: *mut c_void,
) -> vk::Bool32 {
    if severity.intersects(
        vk::DebugUtilsMessageSeverityFlagsEXT::WARNING
            | vk::DebugUtilsMessageSeverityFlagsEXT::ERROR,
    ) && !data.is_null()
        && !user.is_null()
    {
        // SAFETY: the layer passes valid callback data; `user` is the
        // `Mutex` inside the `MessageLog` given at messenger creation, which
        // the `Gpu` (or `Partial`) keeps alive until the instance is gone.
        let (msg, log) = unsafe {
            let d = &*data;
            let msg = if d.p_message.is_null() {
                "(no message)".into()
            } else {
                CStr::from_ptr(d.p_message).to_string_lossy().into_owned()
            };
            (msg, &*(user as *const Mutex<Vec<String>>))
        };
        if let Ok(mut l) = log.lock() {
            l.push(format!("{severity:?}: {msg}"));
        }
    }
    vk::FALSE
}

/// What [`Gpu::new`] has made so far; its `Drop` destroys it in reverse
/// order, so every early return is leak-free.
struct Partial {
    entry: ash::Entry,
    log: MessageLog,
    instance: Option<ash::Instance>,
    debug: Option<Messenger>,
    device: Option<ash::Device>,
    allocator: Option<Allocator>,
    command_pool: Option<vk::CommandPool>,
    fail_after: Option<&'static str>,
}

impl Partial {
    /// The injected failure, if `step` is the one to fail after.
    fn check(&self, step: &'static str) -> Result<(), GpuError> {
        if self.fail_after == Some(step) {
            return Err(GpuError::Injected(step));
        }
        Ok(())
    }
}

impl Drop for Partial {
    fn drop(&mut self) {
        // SAFETY: each object was created by this value and nothing else
        // uses it; children go before their parents.
        unsafe {
            if let Some(device) = &self.device {
                if let Some(pool) = self.command_pool.take() {
                    device.destroy_command_pool(pool, None);
                }
                drop(self.allocator.take());
                device.destroy_device(None);
            }
            if let Some(instance) = &self.instance {
                if let Some((du, m)) = self.debug.take() {
                    du.destroy_debug_utils_messenger(m, None);
                }
                instance.destroy_instance(None);
            }
        }
    }
}

/// Whether the instance can have the debug-utils extension (always, with
/// validation); refuses `options.validation` without the validation layer.
fn instance_support(entry: &ash::Entry, options: &GpuOptions) -> Result<bool, GpuError> {
    // SAFETY: plain enumeration calls on a loaded entry.
    let (layers, extensions) = unsafe {
        let layers = entry
            .enumerate_instance_layer_properties()
            .vk("vkEnumerateInstanceLayerProperties")?;
        let exts = entry
            .enumerate_instance_extension_properties(None)
            .vk("vkEnumerateInstanceExtensionProperties")?;
        (layers, exts)
    };
    let has_layer = layers
        .iter()
        .any(|l| l.layer_name_as_c_str().ok() == Some(VALIDATION_LAYER));
    if options.validation && !has_layer {
        return Err(GpuError::NoValidationLayer);
    }
    Ok(extensions
        .iter()
        .any(|e| e.extension_name_as_c_str().ok() == Some(ash::ext::debug_utils::NAME))
        || options.validation)
}

const VALIDATION_LAYER: &std::ffi::CStr = c"VK_LAYER_KHRONOS_validation";

/// The messenger that sends warnings and errors to `log`.
fn messenger_info(log: &MessageLog) -> vk::DebugUtilsMessengerCreateInfoEXT<'static> {
    vk::DebugUtilsMessengerCreateInfoEXT::default()
        .message_severity(
            vk::DebugUtilsMessageSeverityFlagsEXT::WARNING
                | vk::DebugUtilsMessageSeverityFlagsEXT::ERROR,
        )
        .message_type(
            vk::DebugUtilsMessageTypeFlagsEXT::GENERAL
                | vk::DebugUtilsMessageTypeFlagsEXT::VALIDATION
                | vk::DebugUtilsMessageTypeFlagsEXT::PERFORMANCE,
        )
        .pfn_user_callback(Some(debug_callback))
        .user_data(Arc::as_ptr(log) as *mut c_void)
}

/// The instance (Vulkan 1.3; the validation layer and its messenger if
/// asked), owned by `partial`.
fn create_instance(
    partial: &mut Partial,
    options: &GpuOptions,
    has_debug_utils: bool,
) -> Result<ash::Instance, GpuError> {
    let app = vk::ApplicationInfo::default()
        .application_name(c"closedlight")
        .api_version(vk::API_VERSION_1_3);
    let layer_ptrs: Vec<*const i8> = if options.validation {
        vec![VALIDATION_LAYER.as_ptr()]
    } else {
        vec![]
    };
    let mut ext_ptrs: Vec<*const i8> = if has_debug_utils {
        vec![ash::ext::debug_utils::NAME.as_ptr()]
    } else {
        vec![]
    };
    ext_ptrs.extend(options.instance_extensions.iter().copied());
    let mut creation_messenger = messenger_info(&partial.log);
    let mut info = vk::InstanceCreateInfo::default()
        .application_info(&app)
        .enabled_layer_names(&layer_ptrs)
        .enabled_extension_names(&ext_ptrs);
    if options.validation {
        // Also catch messages from instance creation and destruction
        // (among them: objects still alive when the instance goes).
        info = info.push_next(&mut creation_messenger);
    }
    // SAFETY: valid create info; `partial` or the Gpu destroys it.
    let instance = match unsafe { partial.entry.create_instance(&info, None) } {
        Ok(i) => i,
        Err(vk::Result::ERROR_INCOMPATIBLE_DRIVER) => {
            return Err(GpuError::NoDevice(
                "no Vulkan 1.3 driver is installed".into(),
            ));
        }
        Err(result) => {
            return Err(GpuError::Vk {
                what: "vkCreateInstance",
                result,
            });
        }
    };
    let instance = partial.instance.insert(instance).clone();
    partial.check("vkCreateInstance")?;
    if options.validation {
        let du = ash::ext::debug_utils::Instance::new(&partial.entry, &instance);
        // SAFETY: a live instance; destroyed before it.
        let m = unsafe { du.create_debug_utils_messenger(&messenger_info(&partial.log), None) }
            .vk("vkCreateDebugUtilsMessengerEXT")?;
        partial.debug = Some((du, m));
    }
    partial.check("vkCreateDebugUtilsMessengerEXT")?;
    Ok(instance)
}

/// The device (dynamic rendering, synchronization2; the swapchain
/// extension if asked) with one queue of `queue_family`, owned by `partial`.
fn create_device(
    partial: &mut Partial,
    physical: vk::PhysicalDevice,
    queue_family: u32,
    swapchain: bool,
    independent_blend: bool,
) -> Result<ash::Device, GpuError> {
    let instance = partial.instance.as_ref().expect("created first");
    let priorities = [1.0f32];
    let queue_info = [vk::DeviceQueueCreateInfo::default()
        .queue_family_index(queue_family)
        .queue_priorities(&priorities)];
    let mut f13 = vk::PhysicalDeviceVulkan13Features::default()
        .dynamic_rendering(true)
        .synchronization2(true);
    let device_exts: Vec<*const i8> = if swapchain {
        vec![ash::khr::swapchain::NAME.as_ptr()]
    } else {
        vec![]
    };
    let features = vk::PhysicalDeviceFeatures::default().independent_blend(independent_blend);
    let device_info = vk::DeviceCreateInfo::default()
        .queue_create_infos(&queue_info)
        .enabled_extension_names(&device_exts)
        .enabled_features(&features)
        .push_next(&mut f13);
    // SAFETY: a valid physical device and create info.
    let device = unsafe { instance.create_device(physical, &device_info, None) }
        .map_err(|e| GpuError::NoDevice(format!("vkCreateDevice: {e}")))?;
    let device = partial.device.insert(device).clone();
    partial.check("vkCreateDevice")?;
    Ok(device)
}

/// "driver name: driver info" of `physical` (VkPhysicalDeviceDriverProperties).
fn driver_text(instance: &ash::Instance, physical: vk::PhysicalDevice) -> String {
    let mut drv = vk::PhysicalDeviceDriverProperties::default();
    let mut p2 = vk::PhysicalDeviceProperties2::default().push_next(&mut drv);
    // SAFETY: a live physical device of a Vulkan 1.3 instance.
    unsafe { instance.get_physical_device_properties2(physical, &mut p2) };
    let text = |c: Result<&std::ffi::CStr, _>| {
        c.map(|c| c.to_string_lossy().into_owned())
            .unwrap_or_default()
    };
    format!(
        "{}: {}",
        text(drv.driver_name_as_c_str()),
        text(drv.driver_info_as_c_str())
    )
}

impl Gpu {
    /// Creates the instance and a headless device (prefers a discrete GPU,
    /// then any other; lavapipe on machines without one).
    pub fn new(options: &GpuOptions) -> Result<Arc<Gpu>, GpuError> {
        // SAFETY: loading the system Vulkan loader; failure is reported.
        let entry = unsafe { ash::Entry::load() }.map_err(|e| GpuError::NoLoader(e.to_string()))?;
        let has_debug_utils = instance_support(&entry, options)?;
        let mut partial = Partial {
            entry,
            log: options.log.clone().unwrap_or_default(),
            instance: None,
            debug: None,
            device: None,
            allocator: None,
            command_pool: None,
            fail_after: options.fail_after,
        };
        let instance = create_instance(&mut partial, options, has_debug_utils)?;
        let (physical, queue_family, props) = pick_physical_device(&instance)?;
        // SAFETY: a live physical device of this instance.
        let independent_blend = unsafe { instance.get_physical_device_features(physical) }
            .independent_blend
            == vk::TRUE;
        let device = create_device(
            &mut partial,
            physical,
            queue_family,
            options.swapchain,
            independent_blend,
        )?;
        let allocator = Allocator::new(&AllocatorCreateDesc {
            instance: instance.clone(),
            device: device.clone(),
            physical_device: physical,
            debug_settings: Default::default(),
            buffer_device_address: false,
            allocation_sizes: Default::default(),
        })
        .map_err(|e| GpuError::Alloc {
            name: "allocator".into(),
            reason: e.to_string(),
        })?;
        partial.allocator = Some(allocator);
        partial.check("allocator")?;
        let pool_info = vk::CommandPoolCreateInfo::default()
            .queue_family_index(queue_family)
            .flags(vk::CommandPoolCreateFlags::RESET_COMMAND_BUFFER);
        // SAFETY: a live device.
        let pool =
            unsafe { device.create_command_pool(&pool_info, None) }.vk("vkCreateCommandPool")?;
        partial.command_pool = Some(pool);
        partial.check("vkCreateCommandPool")?;

        // Every step succeeded: the Gpu takes ownership from `partial`.
        // SAFETY: a live device; queue 0 of the family was requested.
        let queue = unsafe { device.get_device_queue(queue_family, 0) };
        let debug_device =
            has_debug_utils.then(|| ash::ext::debug_utils::Device::new(&instance, &device));
        let device_name = props
            .device_name_as_c_str()
            .map(|c| c.to_string_lossy().into_owned())
            .unwrap_or_default();
        let gpu = Gpu {
            entry: partial.entry.clone(),
            instance: partial.instance.take().expect("created above"),
            debug: partial.debug.take(),
            debug_device,
            physical,
            device: partial.device.take().expect("created above"),
            queue,
            queue_family,
            allocator: ManuallyDrop::new(Mutex::new(
                partial.allocator.take().expect("created above"),
            )),
            command_pool: partial.command_pool.take().expect("created above"),
            log: partial.log.clone(),
            fault: Mutex::new(None),
            timestamp_period_ns: props.limits.timestamp_period as f64,
            max_storage_buffer_range: props.limits.max_storage_buffer_range as u64,
            device_name,
            cpu_device: props.device_type == vk::PhysicalDeviceType::CPU,
            driver: driver_text(&instance, physical),
            independent_blend,
        };
        Ok(Arc::new(gpu))
    }

    /// Warnings and errors the validation layer reported so far (drained).
    pub fn validation_messages(&self) -> Vec<String> {
        std::mem::take(&mut *self.log.lock().unwrap())
    }

    /// Tests only: the next creation step named `step` (e.g.
    /// `"vkCreatePipelineLayout"` in [`crate::gpu::Pipeline::new`]) fails
    /// with [`GpuError::Injected`].
    pub fn inject_fault(&self, step: &'static str) {
        *self.fault.lock().unwrap() = Some(step);
    }

    /// Fails (once) if a test injected a fault at `step`.
    pub(super) fn check_fault(&self, step: &'static str) -> Result<(), GpuError> {
        let mut f = self.fault.lock().unwrap();
        if *f == Some(step) {
            *f = None;
            return Err(GpuError::Injected(step));
        }
        Ok(())
    }

    /// Names a Vulkan object for debuggers and validation messages.
    pub fn name<H: vk::Handle>(&self, handle: H, name: &str) {
        if let Some(du) = &self.debug_device {
            let cname = CString::new(name.replace('\0', " ")).unwrap_or_default();
            let info = vk::DebugUtilsObjectNameInfoEXT::default()
                .object_handle(handle)
                .object_name(&cname);
            // SAFETY: a live handle of this device. A failure to name is not an error.
            let _ = unsafe { du.set_debug_utils_object_name(&info) };
        }
    }

    pub(super) fn allocate(
        &self,
        name: &str,
        requirements: vk::MemoryRequirements,
        location: MemoryLocation,
        linear: bool,
    ) -> Result<Allocation, GpuError> {
        self.allocator
            .lock()
            .unwrap()
            .allocate(&AllocationCreateDesc {
                name,
                requirements,
                location,
                linear,
                allocation_scheme: AllocationScheme::GpuAllocatorManaged,
            })
            .map_err(|e| GpuError::Alloc {
                name: name.into(),
                reason: e.to_string(),
            })
    }

    pub(super) fn free(&self, a: Allocation) {
        let _ = self.allocator.lock().unwrap().free(a);
    }
}

/// The best device with Vulkan 1.3 and a graphics queue: discrete, then
/// integrated, then any (lavapipe).
fn pick_physical_device(
    instance: &ash::Instance,
) -> Result<(vk::PhysicalDevice, u32, vk::PhysicalDeviceProperties), GpuError> {
    // SAFETY: enumeration and property queries on a live instance.
    let physicals = unsafe { instance.enumerate_physical_devices() }
        .map_err(|e| GpuError::NoDevice(format!("vkEnumeratePhysicalDevices: {e}")))?;
    let mut best: Option<(u32, vk::PhysicalDevice, u32, vk::PhysicalDeviceProperties)> = None;
    for pd in physicals {
        let props = unsafe { instance.get_physical_device_properties(pd) };
        if props.api_version < vk::API_VERSION_1_3 {
            continue;
        }
        let queues = unsafe { instance.get_physical_device_queue_family_properties(pd) };
        let Some(qf) = queues
            .iter()
            .position(|q| q.queue_flags.contains(vk::QueueFlags::GRAPHICS))
        else {
            continue;
        };
        let rank = match props.device_type {
            vk::PhysicalDeviceType::DISCRETE_GPU => 3,
            vk::PhysicalDeviceType::INTEGRATED_GPU => 2,
            _ => 1,
        };
        if best.as_ref().is_none_or(|b| rank > b.0) {
            best = Some((rank, pd, qf as u32, props));
        }
    }
    best.map(|(_, pd, qf, props)| (pd, qf, props))
        .ok_or_else(|| GpuError::NoDevice("no device with Vulkan 1.3 and a graphics queue".into()))
}

impl Drop for Gpu {
    fn drop(&mut self) {
        // SAFETY: every resource holds an Arc<Gpu>, so none is alive here.
        unsafe {
            let _ = self.device.device_wait_idle();
            self.device.destroy_command_pool(self.command_pool, None);
            // gpu-allocator's leak report, into the validation log so that
            // tests reading it fail on a leaked allocation.
            let report = self.allocator.lock().map(|a| a.generate_report()).ok();
            if let Some(report) = report
                && !report.allocations.is_empty()
                && let Ok(mut l) = self.log.lock()
            {
                let names: Vec<&str> = report.allocations.iter().map(|a| a.name.as_str()).collect();
                l.push(format!(
                    "gpu-allocator: {} allocation(s) still alive at device destruction: {}",
                    names.len(),
                    names.join(", ")
                ));
            }
            ManuallyDrop::drop(&mut self.allocator);
            self.device.destroy_device(None);
            if let Some((du, m)) = &self.debug {
                du.destroy_debug_utils_messenger(*m, None);
            }
            self.instance.destroy_instance(None);
        }
    }
}
